// The consistency monitor's model band (core/consistency_monitor.hpp): on every monitored step
// sigma_beta^2 gains model_sigma_base_rad^2 + (model_sigma_rear_slip_fraction alpha_r)^2, with
// alpha_r = -beta + lr r / u of the step's lag-0 estimate; beta and r never move.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <memory>
#include <vector>

#include "sideslip/core/batch_smoother.hpp"
#include "sideslip/core/consistency_monitor.hpp"
#include "sideslip/core/fixed_lag_smoother.hpp"
#include "sideslip/core/kalman_filter.hpp"
#include "sideslip/core/nonlinear_smoother.hpp"
#include "sideslip/core/offset_smoother.hpp"
#include "test_support.hpp"

namespace {

using sideslip::core::BatchSmoother;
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
using sideslip::core::SaturatingConfig;
using sideslip::core::SaturatingFixedLagSmoother;

// Hand-computed: beta -0.01 rad, r 0.3 rad/s, u 20 m/s, lr 1.3 m: alpha_r = 0.01 + 0.0195 =
// 0.0295 rad; the band sqrt(0.002^2 + (0.3 * 0.0295)^2) = sqrt(8.23225e-5) rad. A consistent
// step (a_y = u r, alpha_r below 0.03 + 0.1 |a_y| / g), so only the band widens sigma.
template <typename Ring>
void check_first_step_band() {
  ConsistencyMonitorConfig<double> mc;
  EXPECT_EQ(mc.model_sigma_base_rad, 0.002);
  EXPECT_EQ(mc.model_sigma_rear_slip_fraction, 0.3);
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
  EXPECT_NEAR(v.model_sigma_rad, std::sqrt(8.23225e-5), 1e-15);
  // sigma 0.01 rad: sqrt(1e-4 + 8.23225e-5).
  EXPECT_NEAR(sideslip::core::monitored_sigma(0.01, v), std::sqrt(1.823225e-4), 1e-15);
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
// base^2 + (fraction alpha_r)^2 of that step's beta and r on every fused step, consistent or
// mismatched (the band does not change the verdict, so both runs inflate alike), and beta is
// unchanged: the Kalman filter, the fixed-lag smoother at lag 0 (the ECU's), batch (each
// sample's own estimate) and the saturating smoother at lag 0. Run on the nominal car and with
// the rear stiffness x 0.3, where the monitor flags steps.
double expected_band_sq(const Estimate<double>& e, double u, double lr) {
  const double alpha_r = -e.state.beta_rad + lr * e.state.yaw_rate_radps / u;
  return 0.002 * 0.002 + 0.09 * alpha_r * alpha_r;  // (0.3 alpha_r)^2
}

bool fused(sideslip::core::Status st) {
  return (st & (sideslip::core::kStatusLowSpeed | sideslip::core::kStatusNoEstimate)) == 0U;
}

struct BandCount {
  std::size_t checked{0};
  std::size_t mismatched{0};
};

void check_band(const Estimate<double>& on, const Estimate<double>& off, sideslip::core::Status st,
                double u, BandCount* c, std::size_t k) {
  ASSERT_EQ(on.state.beta_rad, off.state.beta_rad) << k;
  ASSERT_EQ(on.state.yaw_rate_radps, off.state.yaw_rate_radps) << k;
  if (!fused(st)) return;
  const double band_sq =
      on.beta_sigma_rad * on.beta_sigma_rad - off.beta_sigma_rad * off.beta_sigma_rad;
  const double want = expected_band_sq(on, u, 1.07);
  EXPECT_NEAR(band_sq, want, 1e-12 + 1e-9 * want) << k;
  ++c->checked;
  if ((st & sideslip::core::kStatusModelMismatch) != 0U) ++c->mismatched;
}

// Two windows (band on, band off) stepped side by side; each step's lag-0 readout compared.
template <typename Window>
void compare_windows(Window* a, Window* b, const std::vector<sideslip::core::Sample<double>>& s,
                     BandCount* c) {
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto x = a->step(s[k]);
    const auto y = b->step(s[k]);
    ASSERT_EQ(x.status, y.status) << k;
    Estimate<double> ea;
    Estimate<double> eb;
    ASSERT_EQ(a->estimate_at_lag(0, &ea), b->estimate_at_lag(0, &eb)) << k;
    if (x.window_samples == 0) continue;
    check_band(ea, eb, x.status, s[k].speed_mps, c, k);
  }
}

sideslip::core::EstimatorConfig<double> car(bool wrong_rear) {
  auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  if (wrong_rear) cfg.vehicle.cornering_stiffness_rear_npr *= 0.3;
  return cfg;
}

void expect_counts(const BandCount& c, bool wrong_rear) {
  EXPECT_GT(c.checked, 2900U);
  if (wrong_rear) {
    EXPECT_GT(c.mismatched, 100U);
  }
}

TEST(ModelBand, KalmanFilterSigmaCarriesIt) {
  const auto s = sideslip::test::synthetic_drive(3000);
  for (const bool wrong : {false, true}) {
    KalmanConfig<double> on;
    KalmanConfig<double> off;
    off.monitor.model_sigma_base_rad = 0.0;
    off.monitor.model_sigma_rear_slip_fraction = 0.0;
    LinearKalmanFilter<double> a;
    LinearKalmanFilter<double> b;
    ASSERT_EQ(a.configure(car(wrong), on), kStatusOk);
    ASSERT_EQ(b.configure(car(wrong), off), kStatusOk);
    BandCount c;
    for (std::size_t k = 0; k < s.size(); ++k) {
      const auto x = a.step(s[k]);
      const auto y = b.step(s[k]);
      ASSERT_EQ(x.status, y.status) << k;
      check_band(x.estimate, y.estimate, x.status, s[k].speed_mps, &c, k);
    }
    expect_counts(c, wrong);
  }
}

// A window with the band (the settings' defaults) against one with it off, on the nominal car
// and the wrong one.
template <typename Smoother, typename Settings>
void check_window_band() {
  const auto s = sideslip::test::synthetic_drive(3000);
  for (const bool wrong : {false, true}) {
    Settings on;
    Settings off;
    off.monitor.model_sigma_base_rad = 0.0;
    off.monitor.model_sigma_rear_slip_fraction = 0.0;
    auto a = std::make_unique<Smoother>();
    auto b = std::make_unique<Smoother>();
    ASSERT_EQ(a->configure(car(wrong), on, 5), kStatusOk);
    ASSERT_EQ(b->configure(car(wrong), off, 5), kStatusOk);
    BandCount c;
    compare_windows(a.get(), b.get(), s, &c);
    expect_counts(c, wrong);
  }
}

TEST(ModelBand, FixedLagSmootherSigmaCarriesIt) {
  check_window_band<FixedLagSmoother<double, 5>,
                    typename sideslip::core::BicycleWindowModel<double>::Settings>();
}

TEST(ModelBand, OffsetSmootherSigmaCarriesIt) {
  check_window_band<sideslip::core::OffsetFixedLagSmoother<double, 5>,
                    sideslip::core::OffsetSettings<double>>();
}

TEST(ModelBand, BatchSigmaCarriesItPerSample) {
  const auto s = sideslip::test::synthetic_drive(3000);
  for (const bool wrong : {false, true}) {
    BatchSmoother<double> batch;
    ASSERT_EQ(batch.configure(car(wrong)), kStatusOk);
    std::vector<sideslip::core::BatchCell<double>> cells(s.size());
    std::vector<Estimate<double>> on(s.size());
    std::vector<sideslip::core::Status> st_on(s.size());
    batch.solve(s.data(), s.size(), cells.data(), cells.size(), on.data(), st_on.data());
    std::vector<Estimate<double>> off = on;
    std::vector<sideslip::core::Status> st_off = st_on;
    ConsistencyMonitorConfig<double> mc_off;
    mc_off.model_sigma_base_rad = 0.0;
    mc_off.model_sigma_rear_slip_fraction = 0.0;
    std::size_t i = 0;
    ASSERT_EQ(batch.monitor([&]() { return s[i++]; }, s.size(), ConsistencyMonitorConfig<double>{},
                            on.data(), st_on.data()),
              kStatusOk);
    i = 0;
    ASSERT_EQ(batch.monitor([&]() { return s[i++]; }, s.size(), mc_off, off.data(), st_off.data()),
              kStatusOk);
    // An invalid band is refused and touches nothing.
    ConsistencyMonitorConfig<double> bad;
    bad.model_sigma_base_rad = -1.0;
    std::vector<Estimate<double>> untouched = off;
    std::vector<sideslip::core::Status> st_untouched = st_off;
    i = 0;
    EXPECT_EQ(batch.monitor([&]() { return s[i++]; }, s.size(), bad, untouched.data(),
                            st_untouched.data()),
              sideslip::core::kStatusInvalidConfig);
    EXPECT_EQ(i, 0U);
    EXPECT_EQ(st_untouched, st_off);
    BandCount c;
    for (std::size_t k = 0; k < s.size(); ++k) {
      ASSERT_EQ(st_on[k], st_off[k]) << k;
      check_band(on[k], off[k], st_on[k], s[k].speed_mps, &c, k);
    }
    expect_counts(c, wrong);
  }
}

TEST(ModelBand, SaturatingSmootherSigmaCarriesIt) {
  const auto s = sideslip::test::synthetic_drive(3000);
  SaturatingConfig<double> on;
  on.front_mu = 1.2;
  on.rear_mu = 1.2;
  SaturatingConfig<double> off = on;
  off.monitor.model_sigma_base_rad = 0.0;
  off.monitor.model_sigma_rear_slip_fraction = 0.0;
  using Smoother = SaturatingFixedLagSmoother<double, 5>;
  auto a = std::make_unique<Smoother>();
  auto b = std::make_unique<Smoother>();
  ASSERT_EQ(a->configure(car(false), on), kStatusOk);
  ASSERT_EQ(b->configure(car(false), off), kStatusOk);
  BandCount c;
  compare_windows(a.get(), b.get(), s, &c);
  expect_counts(c, false);
}

// With the monitor off the band is off too: the model's own sigma.
TEST(ModelBand, DisabledMonitorGivesThePlainSigma) {
  const auto s = sideslip::test::synthetic_drive(500);
  typename sideslip::core::BicycleWindowModel<double>::Settings off;
  off.monitor.enabled = false;
  auto a = std::make_unique<FixedLagSmoother<double, 5>>();
  auto b = std::make_unique<sideslip::core::FixedLagSmootherWithoutMonitor<double, 5>>();
  ASSERT_EQ(a->configure(car(false), off, 5), kStatusOk);
  ASSERT_EQ(b->configure(car(false)), kStatusOk);
  for (std::size_t k = 0; k < s.size(); ++k) {
    a->step(s[k]);
    b->step(s[k]);
    Estimate<double> ea;
    Estimate<double> eb;
    ASSERT_EQ(a->estimate_at_lag(0, &ea), b->estimate_at_lag(0, &eb));
    EXPECT_EQ(ea.beta_sigma_rad, eb.beta_sigma_rad) << k;
  }
}

}  // namespace
