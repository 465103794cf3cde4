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
      Estimate<Scalar> e;
      if (sm.estimate_at_lag(0, &e)) sink += e.state.beta_rad;
    }
  }
  g_counting = false;
  EXPECT_TRUE(std::isfinite(sink));
  return g_allocations.load();
}

TEST(OffsetNoHeap, CountingAllocatorSeesAllocations) {
  EXPECT_GE(vector_allocations_counted(), 2);
}

TEST(OffsetNoHeap, StepsASyntheticDriveWithoutAllocating) {
  const std::vector<Sample<double>> sd = sideslip::test::synthetic_drive(5000);
  const std::vector<Sample<float>> sf = sideslip::test::to_float(sd);
  EXPECT_EQ(count_allocations(sd), 0);
  EXPECT_EQ(count_allocations(sf), 0);
}

}  // namespace
