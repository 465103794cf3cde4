// BatchSmoother::solve_streaming (input pulled from a functor, one backward pass): the same
// bits as solve(), which the dense reference below and in test_smoother.cpp checks; segments
// split by low speed and rejected inputs; capacity and configuration checks.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "batch_streaming_checks.hpp"
#include "sideslip/core/sideslip.hpp"
#include "test_support.hpp"

namespace {

using namespace sideslip::core;  // NOLINT(google-build-using-namespace)
using sideslip::test::DenseProblem;
using sideslip::test::expect_streaming_bit_identical;

TEST(BatchStreaming, MatchesDenseSolveAndCovarianceForN50) {
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  const auto s = sideslip::test::synthetic_drive(50);
  BatchSmoother<double> b;
  ASSERT_EQ(b.configure(cfg), kStatusOk);
  std::vector<BatchCell<double>> cells(50);
  std::vector<Estimate<double>> est(50);
  std::size_t k = 0;
  const auto r =
      b.solve_streaming([&]() { return s[k++]; }, 50, cells.data(), 50, est.data(), nullptr);
  EXPECT_EQ(r.status & kStatusNoEstimate, 0U);
  DenseProblem p(50);
  sideslip::test::add_prior(&p, 0, zero_vec2<double>(), cfg.noise.initial_prior);
  sideslip::test::add_chain(&p, cfg, s.data(), 50, false);
  const Eigen::VectorXd x = p.solve();
  const Eigen::MatrixXd cov = p.covariance();
  for (int j = 0; j < 50; ++j) {
    const auto& e = est[static_cast<std::size_t>(j)];
    EXPECT_NEAR(e.state.beta_rad, x(2 * j), 1e-10 * std::max(1.0, std::abs(x(2 * j)))) << j;
    EXPECT_NEAR(e.state.yaw_rate_radps, x(2 * j + 1), 1e-10) << j;
    EXPECT_NEAR(e.beta_sigma_rad, std::sqrt(cov(2 * j, 2 * j)), 1e-10) << j;
  }
}

TEST(BatchStreaming, BitIdenticalToSolveOnASyntheticDrive) {
  const auto s = sideslip::test::synthetic_drive(5000, 7);
  for (const bool sigma : {true, false}) {
    const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
    EXPECT_EQ(expect_streaming_bit_identical(cfg, s, sigma), sigma ? s.size() : 0U);
  }
  const std::vector<Sample<float>> sf = sideslip::test::to_float(s);
  EXPECT_EQ(expect_streaming_bit_identical(
                sideslip::test::ferrari_config<float>(PriorMode::kMarginal), sf, true),
            sf.size());
}

// Low speed splits the drive into segments (including one-sample segments and a drive that
// starts and ends below min_speed); rejected inputs are held or dropped by the gate.
TEST(BatchStreaming, BitIdenticalAcrossSegmentsAndRejectedInputs) {
  auto s = sideslip::test::synthetic_drive(3000, 11);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < 5; ++k) s[k].speed_mps = 1.0;  // starts slow
  for (std::size_t k = 400; k < 420; ++k) s[k].speed_mps = 2.0;
  s[421].speed_mps = 2.0;  // sample 420 alone: a one-sample segment
  s[700].speed_mps = nan;  // rejected: held
  s[701].steering_angle_rad = 5.0;
  s[702].yaw_rate_radps = nan;
  s[703].lateral_accel_mps2 = 1e9;
  s[704].yaw_rate_radps = nan;
  s[704].lateral_accel_mps2 = nan;
  for (std::size_t k = 2990; k < 3000; ++k) s[k].speed_mps = 0.5;  // ends slow
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  for (const bool sigma : {true, false}) {
    const std::size_t with_sigma = expect_streaming_bit_identical(cfg, s, sigma);
    EXPECT_EQ(with_sigma, sigma ? s.size() - 5 - 20 - 1 - 10 : 0U);
  }
}

TEST(BatchStreaming, EmptyCapacityAndConfigurationAreChecked) {
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  BatchSmoother<double> b;
  std::vector<BatchCell<double>> cells(9);
  std::vector<Estimate<double>> est(10);
  const auto s = sideslip::test::synthetic_drive(10);
  std::size_t pulls = 0;
  auto source = [&]() { return s[pulls++ % s.size()]; };
  auto r = b.solve_streaming(source, 10, cells.data(), cells.size(), est.data(), nullptr);
  EXPECT_NE(r.status & kStatusInvalidConfig, 0U);
  ASSERT_EQ(b.configure(cfg), kStatusOk);
  r = b.solve_streaming(source, 10, cells.data(), cells.size(), est.data(), nullptr);
  EXPECT_NE(r.status & kStatusCapacityExceeded, 0U);
  EXPECT_EQ(pulls, 0U);  // nothing pulled when the call is refused
  r = b.solve_streaming(source, 0, cells.data(), cells.size(), est.data(), nullptr);
  EXPECT_EQ(r.status, kStatusOk);
  EXPECT_EQ(pulls, 0U);
}

}  // namespace
