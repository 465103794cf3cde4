// The saturating-tyre smoother (plain in float and double, adaptive in double: float adaptive is
// refused) steps a whole drive without one heap allocation: counting malloc/new replacements
// (counting_allocator.hpp) and EIGEN_NO_MALLOC (sideslip_core_strict).
// Not built under the sanitizers, which own these symbols themselves.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "counting_allocator.hpp"
#include "sideslip/core/nonlinear_smoother.hpp"
#include "test_support.hpp"

namespace {

using namespace sideslip::core;  // NOLINT(google-build-using-namespace)

template <typename Scalar, bool Adapt>
long count_allocations(const std::vector<Sample<Scalar>>& s) {
  EstimatorConfig<Scalar> cfg = sideslip::test::ferrari_config<Scalar>(PriorMode::kMarginal);
  SaturatingConfig<Scalar> sc;
  sc.front_mu = Scalar(0.4);  // low friction: the drive reaches saturation
  sc.rear_mu = Scalar(0.4);
  sc.gauss_newton_iterations = 4;
  g_allocations = 0;
  g_counting = true;
  Scalar sink = 0;
  {
    SaturatingFixedLagSmoother<Scalar, 5, Adapt> sm;
    if (sm.configure(cfg, sc) != kStatusOk) {
      g_counting = false;
      ADD_FAILURE() << "configure failed";
      return -1;
    }
    for (const Sample<Scalar>& x : s) {
      sm.step(x);
      Estimate<Scalar> e;
      if (sm.estimate_at_lag(4, &e)) sink += e.state.beta_rad;
    }
  }
  g_counting = false;
  EXPECT_TRUE(std::isfinite(sink));
  return g_allocations.load();
}

TEST(SaturatingNoHeap, CountingAllocatorSeesAllocations) {
  EXPECT_GE(vector_allocations_counted(), 2);
}

TEST(SaturatingNoHeap, StepsASyntheticDriveWithoutAllocating) {
  std::vector<Sample<double>> sd = sideslip::test::synthetic_drive(5000);
  for (std::size_t k = 0; k < sd.size(); k += 97) sd[k].speed_mps = 1.0;  // low-speed restarts
  const std::vector<Sample<float>> sf = sideslip::test::to_float(sd);
  EXPECT_EQ((count_allocations<double, false>(sd)), 0);
  EXPECT_EQ((count_allocations<float, false>(sf)), 0);
  EXPECT_EQ((count_allocations<double, true>(sd)), 0);
}

}  // namespace
