#include <gtest/gtest.h>

#include "sideslip/hal/bus_units.hpp"

namespace hal = sideslip::hal;

TEST(BusUnits, Conversions) {
  EXPECT_DOUBLE_EQ(hal::deg_to_rad(180.0), 3.141592653589793);
  EXPECT_DOUBLE_EQ(hal::degps_to_radps(-90.0), -1.5707963267948966);
  EXPECT_DOUBLE_EQ(hal::rad_to_deg(1.0), 57.29577951308232);
  EXPECT_DOUBLE_EQ(hal::kph_to_mps(36.0), 10.0);
  EXPECT_DOUBLE_EQ(hal::mps_to_kph(10.0), 36.0);
  EXPECT_FLOAT_EQ(hal::kph_to_mps(100.0F), 27.777779F);
  EXPECT_FLOAT_EQ(hal::radps_to_degps(0.5F), 28.647890F);
}
