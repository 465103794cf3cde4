// The 3-state [beta, r, b_ay] smoother against an independent dense
// least-squares solve of the same factor graph (Eigen LDLT on the full
// normal equations, covariance from the dense inverse), and against the
// 2-state smoother when the offset is pinned to zero.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <vector>

#include <Eigen/Dense>

#include "sideslip/core/fixed_lag_smoother.hpp"
#include "sideslip/core/offset_smoother.hpp"
#include "test_support.hpp"

namespace {

using sideslip::core::Sample;

// A deterministic drive: speed and steering sweeps, a_y with a slow offset.
std::vector<Sample<double>> drive(std::size_t n) {
  std::vector<Sample<double>> s(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = 0.01 * static_cast<double>(k);
    s[k].speed_mps = 20.0 + 5.0 * std::sin(0.3 * t);
    s[k].steering_angle_rad = 0.03 * std::sin(1.7 * t) + 0.01 * std::sin(5.3 * t);
    s[k].yaw_rate_radps = 0.2 * std::sin(1.7 * t - 0.2) + 0.002 * std::cos(37.0 * t);
    s[k].lateral_accel_mps2 = 4.0 * std::sin(1.7 * t - 0.25) + 0.3 + 0.05 * std::cos(23.0 * t);
  }
  return s;
}

struct Dense {
  Eigen::VectorXd x;
  Eigen::MatrixXd cov;
};

// Batch of samples 0..k (states 0..k), built row by row from the factor list.
Dense dense_solve(const sideslip::core::EstimatorConfig<double>& cfg,
                  const sideslip::core::OffsetNoise<double>& on,
                  const std::vector<Sample<double>>& s, std::size_t k) {
  const auto c = sideslip::core::ModelConstants<double>::make(cfg.vehicle, cfg.sample_period_s);
  const auto n = static_cast<Eigen::Index>(3 * (k + 1));
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  auto add = [&](const Eigen::VectorXd& row, double rhs) {  // row . x = rhs (whitened)
    h += row * row.transpose();
    g += row * rhs;
  };
  const auto& nz = cfg.noise;
  for (Eigen::Index i = 0; i < 3; ++i) {
    Eigen::VectorXd row = Eigen::VectorXd::Zero(n);
    const double sig = i == 2 ? on.offset_initial_mps2 : nz.initial_prior;
    row(i) = 1.0 / sig;
    add(row, 0.0);
  }
  for (std::size_t j = 0; j <= k; ++j) {
    const auto b = static_cast<Eigen::Index>(3 * j);
    Eigen::VectorXd row = Eigen::VectorXd::Zero(n);
    row(b + 1) = 1.0 / nz.yaw_rate_meas_radps;
    add(row, s[j].yaw_rate_radps / nz.yaw_rate_meas_radps);
    const auto hr = sideslip::core::lateral_accel_row(c, s[j].speed_mps);
    row.setZero();
    row(b) = hr(0) / nz.lateral_accel_mps2;
    row(b + 1) = hr(1) / nz.lateral_accel_mps2;
    row(b + 2) = 1.0 / nz.lateral_accel_mps2;
    add(row, (s[j].lateral_accel_mps2 - c.front_stiffness_over_mass * s[j].steering_angle_rad) /
                 nz.lateral_accel_mps2);
    if (j == 0) continue;
    const auto t = sideslip::core::discrete_transition(c, s[j - 1].speed_mps);
    const auto p = b - 3;
    for (int r = 0; r < 2; ++r) {
      const double sig = r == 0 ? nz.beta_dynamics_rad : nz.yaw_rate_dynamics_radps;
      row.setZero();
      row(b + r) = 1.0 / sig;
      row(p) = -t.f(r, 0) / sig;
      row(p + 1) = -t.f(r, 1) / sig;
      add(row, t.g(r) * s[j - 1].steering_angle_rad / sig);
    }
    row.setZero();
    row(b + 2) = 1.0 / on.offset_walk_mps2;
    row(p + 2) = -1.0 / on.offset_walk_mps2;
    add(row, 0.0);
  }
  Dense d;
  d.x = h.ldlt().solve(g);
  d.cov = h.inverse();
  return d;
}

TEST(OffsetSmoother, LagsEqualTheDenseBatchSolution) {
  auto cfg = sideslip::test::ferrari_config<double>(sideslip::core::PriorMode::kMarginal);
  cfg.noise.lateral_accel_mps2 = 0.5;  // make the offset observable
  sideslip::core::OffsetNoise<double> on;
  on.offset_walk_mps2 = 0.01;
  on.offset_initial_mps2 = 1.0;
  const auto s = drive(120);
  sideslip::core::OffsetFixedLagSmoother<double, 5> sm;
  // The dense solve knows no consistency monitor: compare the plain smoother's sigma.
  sideslip::core::OffsetSettings<double> plain(on);
  plain.monitor.enabled = false;
  ASSERT_EQ(sm.configure(cfg, plain), sideslip::core::kStatusOk);
  int checked = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto out = sm.step(s[k]);
    ASSERT_TRUE(sideslip::core::is_valid(out.status));
    if (k % 17 != 3 || k < 4) continue;
    const Dense d = dense_solve(cfg, on, s, k);
    for (std::size_t lag : {std::size_t{0}, std::size_t{4}}) {
      sideslip::core::Estimate<double> e;
      Eigen::Vector3d x;
      ASSERT_TRUE(sm.estimate_at_lag(lag, &e));
      ASSERT_TRUE(sm.state_at_lag(lag, &x));
      const auto b = static_cast<Eigen::Index>(3 * (k - lag));
      EXPECT_NEAR(e.state.beta_rad, d.x(b), 1e-9) << k << " lag " << lag;
      EXPECT_NEAR(e.state.yaw_rate_radps, d.x(b + 1), 1e-9) << k;
      EXPECT_EQ(x(0), e.state.beta_rad) << k;
      EXPECT_EQ(x(1), e.state.yaw_rate_radps) << k;
      EXPECT_NEAR(x(2), d.x(b + 2), 1e-8) << k;  // the a_y offset
      EXPECT_NEAR(e.beta_sigma_rad, std::sqrt(d.cov(b, b)), 1e-9) << k;
    }
    ++checked;
  }
  EXPECT_GE(checked, 6);
}

TEST(OffsetSmoother, PinnedOffsetEqualsTwoStateSmoother) {
  const auto cfg = sideslip::test::ferrari_config<double>(sideslip::core::PriorMode::kMarginal);
  sideslip::core::OffsetNoise<double> on;
  on.offset_walk_mps2 = 1e-9;
  on.offset_initial_mps2 = 1e-9;
  const auto s = drive(400);
  // Both carry the consistency monitor with its defaults; with the offset pinned, the same
  // verdicts and sigma (the two-state monitor's rules on the same innovations).
  sideslip::core::OffsetFixedLagSmoother<double, 5> a;
  sideslip::core::FixedLagSmoother<double, 5> b;
  ASSERT_EQ(a.configure(cfg, on), sideslip::core::kStatusOk);
  ASSERT_EQ(b.configure(cfg), sideslip::core::kStatusOk);
  // And without it, the plain two-state smoother.
  sideslip::core::OffsetSettings<double> plain(on);
  plain.monitor.enabled = false;
  sideslip::core::OffsetFixedLagSmoother<double, 5> c;
  sideslip::core::FixedLagSmootherWithoutMonitor<double, 5> d;
  ASSERT_EQ(c.configure(cfg, plain), sideslip::core::kStatusOk);
  ASSERT_EQ(d.configure(cfg), sideslip::core::kStatusOk);
  for (const auto& x : s) {
    const auto oa = a.step(x);
    const auto ob = b.step(x);
    c.step(x);
    d.step(x);
    EXPECT_EQ(oa.status, ob.status);
    sideslip::core::Estimate<double> ea;
    sideslip::core::Estimate<double> eb;
    ASSERT_TRUE(a.estimate_at_lag(0, &ea));
    ASSERT_TRUE(b.estimate_at_lag(0, &eb));
    EXPECT_NEAR(ea.state.beta_rad, eb.state.beta_rad, 1e-9);
    EXPECT_NEAR(ea.beta_sigma_rad, eb.beta_sigma_rad, 1e-9);
    ASSERT_TRUE(c.estimate_at_lag(0, &ea));
    ASSERT_TRUE(d.estimate_at_lag(0, &eb));
    EXPECT_NEAR(ea.state.beta_rad, eb.state.beta_rad, 1e-9);
    EXPECT_NEAR(ea.beta_sigma_rad, eb.beta_sigma_rad, 1e-9);
  }
}

// The monitor never moves beta or r; it only adds kStatusModelMismatch and widens sigma. With
// the rear stiffness x 0.3 (a file far off) it flags many steps, on the nominal file few.
TEST(OffsetSmoother, MonitorFlagsWrongStiffnessWithoutMovingBeta) {
  const auto s = sideslip::test::synthetic_drive(3000);
  std::size_t flagged[2] = {0, 0};
  for (const bool wrong : {false, true}) {
    auto cfg = sideslip::test::ferrari_config<double>(sideslip::core::PriorMode::kMarginal);
    if (wrong) cfg.vehicle.cornering_stiffness_rear_npr *= 0.3;
    sideslip::core::OffsetSettings<double> plain;
    plain.monitor.enabled = false;
    sideslip::core::OffsetFixedLagSmoother<double, 5> a;
    sideslip::core::OffsetFixedLagSmoother<double, 5> b;
    ASSERT_EQ(a.configure(cfg), sideslip::core::kStatusOk);
    ASSERT_EQ(b.configure(cfg, plain), sideslip::core::kStatusOk);
    for (std::size_t k = 0; k < s.size(); ++k) {
      const auto x = a.step(s[k]);
      const auto y = b.step(s[k]);
      ASSERT_EQ(x.status & ~sideslip::core::kStatusModelMismatch, y.status) << k;
      sideslip::core::Estimate<double> ea;
      sideslip::core::Estimate<double> eb;
      ASSERT_EQ(a.estimate_at_lag(0, &ea), b.estimate_at_lag(0, &eb)) << k;
      ASSERT_EQ(ea.state.beta_rad, eb.state.beta_rad) << k;
      ASSERT_EQ(ea.state.yaw_rate_radps, eb.state.yaw_rate_radps) << k;
      EXPECT_GE(ea.beta_sigma_rad, eb.beta_sigma_rad) << k;
      if ((x.status & sideslip::core::kStatusModelMismatch) != 0U) ++flagged[wrong ? 1 : 0];
    }
  }
  std::printf("offset smoother, 3000 steps: model_mismatch on %zu (nominal), %zu (C_r x 0.3)\n",
              flagged[0], flagged[1]);
  EXPECT_GT(flagged[1], 100U);
  EXPECT_LT(flagged[0] * 10, flagged[1]);
}

TEST(OffsetSmoother, LowSpeedAndInvalidConfig) {
  const auto cfg = sideslip::test::ferrari_config<double>(sideslip::core::PriorMode::kMarginal);
  sideslip::core::OffsetNoise<double> bad;
  bad.offset_walk_mps2 = -1.0;
  sideslip::core::OffsetFixedLagSmoother<double, 5> sm;
  EXPECT_EQ(sm.configure(cfg, bad), sideslip::core::kStatusInvalidConfig);
  EXPECT_STREQ(sm.check().bad_field, "offset_walk_mps2");
  ASSERT_EQ(sm.configure(cfg, sideslip::core::OffsetNoise<double>{}), sideslip::core::kStatusOk);
  Sample<double> slow;
  slow.speed_mps = 1.0;
  slow.steering_angle_rad = 0.1;
  const auto out = sm.step(slow);
  EXPECT_TRUE(out.status & sideslip::core::kStatusLowSpeed);
  sideslip::core::Estimate<double> e;
  ASSERT_TRUE(sm.estimate_at_lag(0, &e));
  EXPECT_NEAR(e.state.beta_rad, std::atan(1.07 / 2.4 * std::tan(0.1)), 1e-6);
  Eigen::Vector3d x;
  ASSERT_TRUE(sm.state_at_lag(0, &x));
  EXPECT_EQ(x(0), e.state.beta_rad);
  EXPECT_EQ(x(2), 0.0);  // no offset estimate while not fusing
  EXPECT_FALSE(sm.state_at_lag(1, &x));
}

}  // namespace
