// The consistency monitor's model band (core/consistency_monitor.hpp): on every monitored step
// sigma_beta^2 gains model_sigma_base_rad^2 + (model_sigma_rear_slip_fraction alpha_r)^2, with
// alpha_r = -beta + lr r / u of the step's lag-0 estimate; beta and r never move.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <memory>
#include <vector>

#include "sideslip/core/consistency_monitor.hpp"
#include "sideslip/core/fixed_lag_smoother.hpp"
#include "sideslip/core/kalman_filter.hpp"
#include "test_support.hpp"

namespace {

using sideslip::core::ConsistencyMonitor;
using sideslip::core::ConsistencyMonitorConfig;
using sideslip::core::Estimate;
using sideslip::core::FixedLagSmoother;
using sideslip::core::KalmanConfig;
using sideslip::core::kStatusOk;
using sideslip::core::LinearKalmanFilter;
using sideslip::core::MonitorInput;
using sideslip::core::MonitorVerdict;
using sideslip::core::PriorMode;
using sideslip::core::RunningConsistencyMonitor;

// Hand-computed: beta -0.01 rad, r 0.3 rad/s, u 20 m/s, lr 1.3 m: alpha_r = 0.01 + 0.0195 =
// 0.0295 rad; the band sqrt(0.001^2 + (0.5 * 0.0295)^2) = sqrt(2.185625e-4) rad. A consistent
// step (a_y = u r, alpha_r below 0.03 + 0.1 |a_y| / g), so only the band widens sigma.
template <typename Ring>
void check_first_step_band() {
  ConsistencyMonitorConfig<double> mc;
  EXPECT_EQ(mc.model_sigma_base_rad, 0.001);
  EXPECT_EQ(mc.model_sigma_rear_slip_fraction, 0.5);
  MonitorInput<double> in;
  in.nis = 1.0;
  in.dof = 2;
  in.beta_rad = -0.01;
  in.estimated_yaw_rate_radps = 0.3;
  in.yaw_rate_radps = 0.3;
  in.lateral_accel_mps2 = 6.0;
  in.speed_mps = 20.0;
  Ring ring;
  const MonitorVerdict<double> v = ring.step(mc, in, 0.01, 1.3);
  EXPECT_FALSE(v.mismatch);
  EXPECT_EQ(v.sigma_inflation, 1.0);
  EXPECT_EQ(v.sigma_floor_rad, 0.0);
  EXPECT_NEAR(v.model_sigma_rad, std::sqrt(2.185625e-4), 1e-15);
  // sigma 0.01 rad: sqrt(1e-4 + 2.185625e-4).
  EXPECT_NEAR(sideslip::core::monitored_sigma(0.01, v), std::sqrt(3.185625e-4), 1e-15);
  // Band off: the model's sigma bit for bit.
  mc.model_sigma_base_rad = 0.0;
  mc.model_sigma_rear_slip_fraction = 0.0;
  Ring off;
  const MonitorVerdict<double> w = off.step(mc, in, 0.01, 1.3);
  EXPECT_EQ(w.model_sigma_rad, 0.0);
  EXPECT_EQ(sideslip::core::monitored_sigma(0.0123456789, w), 0.0123456789);
}

TEST(ModelBand, HandComputedOnBothRings) {
  check_first_step_band<ConsistencyMonitor<double, 100>>();
  check_first_step_band<RunningConsistencyMonitor<double, 100>>();
}

TEST(ModelBand, ValidatedRanges) {
  ConsistencyMonitorConfig<double> mc;
  mc.model_sigma_base_rad = -1e-3;
  EXPECT_STREQ(validate(mc).bad_field, "model_sigma_base_rad");
  mc = ConsistencyMonitorConfig<double>{};
  mc.model_sigma_rear_slip_fraction = std::nan("");
  EXPECT_STREQ(validate(mc).bad_field, "model_sigma_rear_slip_fraction");
}

// The band of each estimator from its written estimate: sigma^2 - sigma_off^2 equals
// base^2 + (fraction alpha_r)^2 of that step's beta and r, and beta is unchanged (the Kalman
// filter; the fixed-lag smoother at lag 0, the ECU's).
double expected_band_sq(const Estimate<double>& e, double u, double lr) {
  const double alpha_r = -e.state.beta_rad + lr * e.state.yaw_rate_radps / u;
  return 0.001 * 0.001 + 0.25 * alpha_r * alpha_r;
}

TEST(ModelBand, KalmanFilterSigmaCarriesIt) {
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  const auto s = sideslip::test::synthetic_drive(3000);
  KalmanConfig<double> on;
  KalmanConfig<double> off;
  off.monitor.model_sigma_base_rad = 0.0;
  off.monitor.model_sigma_rear_slip_fraction = 0.0;
  LinearKalmanFilter<double> a;
  LinearKalmanFilter<double> b;
  ASSERT_EQ(a.configure(cfg, on), kStatusOk);
  ASSERT_EQ(b.configure(cfg, off), kStatusOk);
  std::size_t checked = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto x = a.step(s[k]);
    const auto y = b.step(s[k]);
    ASSERT_EQ(x.status, y.status) << k;
    ASSERT_EQ(x.estimate.state.beta_rad, y.estimate.state.beta_rad) << k;
    if (!sideslip::core::is_valid(x.status)) continue;
    const double band_sq = x.estimate.beta_sigma_rad * x.estimate.beta_sigma_rad -
                           y.estimate.beta_sigma_rad * y.estimate.beta_sigma_rad;
    const double want = expected_band_sq(x.estimate, s[k].speed_mps, 1.07);
    EXPECT_NEAR(band_sq, want, 1e-12 + 1e-9 * want) << k;
    ++checked;
  }
  EXPECT_GT(checked, 2900U);
}

TEST(ModelBand, FixedLagSmootherSigmaCarriesIt) {
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  const auto s = sideslip::test::synthetic_drive(3000);
  using Smoother = FixedLagSmoother<double, 5>;
  typename sideslip::core::BicycleWindowModel<double>::Settings on;
  typename sideslip::core::BicycleWindowModel<double>::Settings off;
  off.monitor.model_sigma_base_rad = 0.0;
  off.monitor.model_sigma_rear_slip_fraction = 0.0;
  auto a = std::make_unique<Smoother>();
  auto b = std::make_unique<Smoother>();
  ASSERT_EQ(a->configure(cfg, on, 5), kStatusOk);
  ASSERT_EQ(b->configure(cfg, off, 5), kStatusOk);
  std::size_t checked = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto x = a->step(s[k]);
    const auto y = b->step(s[k]);
    ASSERT_EQ(x.status, y.status) << k;
    Estimate<double> ea;
    Estimate<double> eb;
    if (!a->estimate_at_lag(0, &ea) || !b->estimate_at_lag(0, &eb)) continue;
    ASSERT_EQ(ea.state.beta_rad, eb.state.beta_rad) << k;
    if (!sideslip::core::is_valid(x.status)) continue;
    const double band_sq =
        ea.beta_sigma_rad * ea.beta_sigma_rad - eb.beta_sigma_rad * eb.beta_sigma_rad;
    const double want = expected_band_sq(ea, s[k].speed_mps, 1.07);
    EXPECT_NEAR(band_sq, want, 1e-12 + 1e-9 * want) << k;
    ++checked;
  }
  EXPECT_GT(checked, 2900U);
}

}  // namespace
