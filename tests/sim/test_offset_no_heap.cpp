// Proves the 3-state offset smoother never touches the heap (the same
// counting replacements as tests/core/test_no_heap.cpp), float and double.
//
// Not built under the sanitizers, which own these symbols themselves.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "counting_allocator.hpp"
#include "sideslip/core/offset_smoother.hpp"
#include "test_support.hpp"

namespace {

using namespace sideslip::core;  // NOLINT(google-build-using-namespace)

template <typename Scalar>
long count_allocations(const std::vector<Sample<Scalar>>& s) {
  g_allocations = 0;
  g_counting = true;
  Scalar sink = 0;
  {
    OffsetFixedLagSmoother<Scalar, 5> sm;
    if (sm.configure(sideslip::test::ferrari_config<Scalar>(PriorMode::kMarginal),
                     OffsetNoise<Scalar>{}) != kStatusOk) {
      g_counting = false;
      ADD_FAILURE() << "configure failed";
      return -1;
    }
    for (const Sample<Scalar>& x : s) {
      sm.step(x);
      OffsetEstimate<Scalar> e;
      if (sm.estimate_at_lag(0, &e)) sink += e.estimate.state.beta_rad;
    }
  }
  g_counting = false;
  EXPECT_TRUE(std::isfinite(sink));
  return g_allocations.load();
}

TEST(OffsetNoHeap, CountingAllocatorSeesAllocations) {
  g_allocations = 0;
  g_counting = true;
  auto* p = new std::vector<int>(100);
  delete p;
  g_counting = false;
  EXPECT_GE(g_allocations.load(), 2);
}

TEST(OffsetNoHeap, StepsASyntheticDriveWithoutAllocating) {
  const std::vector<Sample<double>> sd = sideslip::test::synthetic_drive(5000);
  std::vector<Sample<float>> sf(sd.size());
  for (std::size_t k = 0; k < sd.size(); ++k) {
    sf[k].speed_mps = static_cast<float>(sd[k].speed_mps);
    sf[k].steering_angle_rad = static_cast<float>(sd[k].steering_angle_rad);
    sf[k].lateral_accel_mps2 = static_cast<float>(sd[k].lateral_accel_mps2);
    sf[k].yaw_rate_radps = static_cast<float>(sd[k].yaw_rate_radps);
  }
  EXPECT_EQ(count_allocations(sd), 0);
  EXPECT_EQ(count_allocations(sf), 0);
}

}  // namespace
