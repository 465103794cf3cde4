// Shared helpers of the simulated-drive tests.
#pragma once

#include <filesystem>

#include "host/vehicle_file.hpp"

namespace sideslip::test {

inline std::filesystem::path source_path(const char* rel) {
  return std::filesystem::path(SIDESLIP_SOURCE_DIR) / rel;
}

// The demo sedan with tyres kept in their linear range: mu x3 and B / 3 keep
// the slope B C mu Fz (the [vehicle] stiffness) but move saturation far away.
inline host::VehicleFile linear_sedan() {
  auto v = host::load_vehicle_file(source_path("vehicles/demo_sedan.toml"));
  for (auto* a : {&v.tyre.front, &v.tyre.rear}) {
    a->mu = 3.0;
    a->b /= 3.0;
    a->e = 0.0;
  }
  v.simulation.roll_gradient_radpmps2 = 0.0;
  return v;
}

}  // namespace sideslip::test
