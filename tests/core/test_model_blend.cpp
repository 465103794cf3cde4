// The blend of the Kalman filter and the saturating smoother (core/model_blend.hpp): the
// combination rule against hand-computed values, and the estimator against its two components
// run on their own, step by step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <type_traits>
#include <vector>

#include "sideslip/core/kalman_filter.hpp"
#include "sideslip/core/model_blend.hpp"
#include "sideslip/core/nonlinear_smoother.hpp"
#include "test_support.hpp"

namespace {

using sideslip::core::blend_estimates;
using sideslip::core::blend_linear_weight;
using sideslip::core::BlendConfig;
using sideslip::core::BlendOutput;
using sideslip::core::Estimate;
using sideslip::core::is_valid;
using sideslip::core::KalmanConfig;
using sideslip::core::KalmanSaturatingBlend;
using sideslip::core::kStatusInvalidConfig;
using sideslip::core::kStatusModelMismatch;
using sideslip::core::kStatusNoEstimate;
using sideslip::core::kStatusNotPositiveDefinite;
using sideslip::core::kStatusOk;
using sideslip::core::kStatusRestarted;
using sideslip::core::kStatusWarmingUp;
using sideslip::core::LinearKalmanFilter;
using sideslip::core::PriorMode;
using sideslip::core::SaturatingConfig;
using sideslip::core::SaturatingFixedLagSmoother;
using sideslip::core::Status;

Estimate<double> est(double beta, double r, double sigma) {
  Estimate<double> e;
  e.state.beta_rad = beta;
  e.state.yaw_rate_radps = r;
  e.beta_sigma_rad = sigma;
  return e;
}

// w 0.8: beta 0.8 * 0.02 + 0.2 * 0.05 = 0.026; r 0.8 * 0.3 + 0.2 * 0.31 = 0.302;
// sigma^2 = 0.8 * 0.01^2 + 0.2 * 0.02^2 + 0.16 * 0.03^2 = 8e-5 + 8e-5 + 1.44e-4 = 3.04e-4.
TEST(ModelBlend, HandComputedMixture) {
  const BlendOutput<double> o =
      blend_estimates(0.8, est(0.02, 0.3, 0.01), kStatusOk, est(0.05, 0.31, 0.02), kStatusOk);
  EXPECT_NEAR(o.estimate.state.beta_rad, 0.026, 1e-16);
  EXPECT_NEAR(o.estimate.state.yaw_rate_radps, 0.302, 1e-16);
  EXPECT_NEAR(o.estimate.beta_sigma_rad, std::sqrt(3.04e-4), 1e-16);
  EXPECT_EQ(o.status, kStatusOk);
  // The disagreement alone widens sigma: equal sigmas 0, betas 0.1 apart, w 0.5 -> sigma 0.05.
  const BlendOutput<double> d =
      blend_estimates(0.5, est(0.0, 0.0, 0.0), kStatusOk, est(0.1, 0.0, 0.0), kStatusOk);
  EXPECT_NEAR(d.estimate.beta_sigma_rad, 0.05, 1e-16);
  // w = 1 and w = 0 give the components bit for bit.
  const Estimate<double> a = est(0.0123, 0.2, 0.004);
  const Estimate<double> b = est(-0.031, 0.25, 0.007);
  EXPECT_EQ(blend_estimates(1.0, a, kStatusOk, b, kStatusOk).estimate.state.beta_rad, 0.0123);
  EXPECT_EQ(blend_estimates(1.0, a, kStatusOk, b, kStatusOk).estimate.beta_sigma_rad, 0.004);
  EXPECT_EQ(blend_estimates(0.0, a, kStatusOk, b, kStatusOk).estimate.state.beta_rad, -0.031);
  EXPECT_EQ(blend_estimates(0.0, a, kStatusOk, b, kStatusOk).estimate.beta_sigma_rad, 0.007);
}

TEST(ModelBlend, StatusIsTheUnionAndAFailedComponentMakesItUnusable) {
  const Estimate<double> a = est(0.01, 0.2, 0.004);
  const Estimate<double> b = est(0.03, 0.2, 0.006);
  // Either component's mismatch is the blend's.
  EXPECT_EQ(blend_estimates(0.8, a, kStatusOk, b, kStatusModelMismatch).status,
            kStatusModelMismatch);
  EXPECT_EQ(blend_estimates(0.8, a, kStatusModelMismatch | kStatusWarmingUp, b, kStatusOk).status,
            kStatusModelMismatch | kStatusWarmingUp);
  // The saturating smoother failed: the Kalman filter's estimate, not usable.
  const Status failed = kStatusNotPositiveDefinite | kStatusRestarted | kStatusNoEstimate;
  const BlendOutput<double> o = blend_estimates(0.8, a, kStatusOk, Estimate<double>{}, failed);
  EXPECT_EQ(o.estimate.state.beta_rad, 0.01);
  EXPECT_EQ(o.estimate.beta_sigma_rad, 0.004);
  EXPECT_EQ(o.status, kStatusNotPositiveDefinite | kStatusRestarted | kStatusModelMismatch);
  EXPECT_FALSE(is_valid(o.status));
  // Whatever the failed one carried, the survivor's estimate is not usable.
  const BlendOutput<double> only =
      blend_estimates(0.8, Estimate<double>{}, kStatusNoEstimate, b, kStatusOk);
  EXPECT_EQ(only.estimate.state.beta_rad, 0.03);
  EXPECT_EQ(only.status, kStatusModelMismatch);
  EXPECT_FALSE(is_valid(only.status));
  // Neither: zeros and no estimate.
  const BlendOutput<double> n =
      blend_estimates(0.8, Estimate<double>{}, failed, Estimate<double>{}, failed);
  EXPECT_EQ(n.estimate.state.beta_rad, 0.0);
  EXPECT_EQ(n.estimate.beta_sigma_rad, 0.0);
  EXPECT_NE(n.status & kStatusNoEstimate, 0U);
}

TEST(ModelBlend, WeightIsValidated) {
  KalmanSaturatingBlend<double> b;
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  for (const double w : {-0.01, 1.01, std::nan("")}) {
    BlendConfig<double> bc;
    bc.linear_weight = w;
    EXPECT_EQ(b.configure(cfg, KalmanConfig<double>{}, SaturatingConfig<double>{}, bc),
              kStatusInvalidConfig);
    EXPECT_STREQ(b.check().bad_field, "linear_weight");
    const auto out = b.step(sideslip::test::synthetic_drive(1)[0]);
    EXPECT_NE(out.status & kStatusInvalidConfig, 0U);
    EXPECT_EQ(out.estimate.state.beta_rad, 0.0);
  }
  BlendConfig<double> margin;
  margin.friction_margin = 0.4;
  EXPECT_EQ(b.configure(cfg, KalmanConfig<double>{}, SaturatingConfig<double>{}, margin),
            kStatusInvalidConfig);
  EXPECT_STREQ(b.check().bad_field, "friction_margin");
  // A component's own refusal is reported with its field.
  SaturatingConfig<double> sc;
  sc.front_mu = -1.0;
  EXPECT_EQ(b.configure(cfg, KalmanConfig<double>{}, sc, BlendConfig<double>{}),
            kStatusInvalidConfig);
  EXPECT_STREQ(b.check().bad_field, "front_mu");
}

// The blend equals its components run on their own, combined by the rule, on every step: on the
// nominal car and with the rear stiffness x 0.3 (where the monitors flag steps), with a
// friction low enough for the saturating model to matter and the friction gate to fire. The
// drive has a low-speed stretch, an a_y glitch the input gate rejects (100 m/s^2 > 60) and a
// NaN a_y: the gate must not fire on any of them.
struct GateCase {
  double margin;
  double gain;
  double front_mu;
  double rear_mu;
};

template <typename Scalar>
void check_against_components(bool wrong_rear, GateCase g) {
  auto cfg = sideslip::test::ferrari_config<Scalar>(PriorMode::kMarginal);
  if (wrong_rear) cfg.vehicle.cornering_stiffness_rear_npr *= Scalar(0.3);
  auto sd = sideslip::test::synthetic_drive(3000);
  for (std::size_t k = 1000; k < 1100; ++k) sd[k].speed_mps = 1.0;  // below min_speed_mps
  sd[1500].lateral_accel_mps2 = 100.0;
  sd[1700].lateral_accel_mps2 = std::nan("");
  SaturatingConfig<Scalar> sc;
  sc.front_mu = static_cast<Scalar>(g.front_mu);
  sc.rear_mu = static_cast<Scalar>(g.rear_mu);
  sc.lateral_accel_gain = static_cast<Scalar>(g.gain);
  const KalmanConfig<Scalar> kc{};
  // The weight that follows the sigmas (w0 0.9, p 2), not the shipped fixed 0.8, so that every
  // step's weight is computed; the fixed weight is the case w0 of the same rule.
  BlendConfig<Scalar> bc{};
  bc.linear_weight = static_cast<Scalar>(0.9);
  bc.sigma_power = 2;
  bc.friction_margin = static_cast<Scalar>(g.margin);
  auto blend = std::make_unique<KalmanSaturatingBlend<Scalar, 5>>();
  auto sat = std::make_unique<SaturatingFixedLagSmoother<Scalar, 5>>();
  LinearKalmanFilter<Scalar> kf;
  ASSERT_EQ(blend->configure(cfg, kc, sc, bc, 5), kStatusOk);
  ASSERT_EQ(sat->configure(cfg, sc, 5), kStatusOk);
  ASSERT_EQ(kf.configure(cfg, kc), kStatusOk);
  // The gate's limit, written out: margin x gain x the larger mu x g.
  const double limit = g.margin * g.gain * std::max(g.front_mu, g.rear_mu) * 9.80665;
  EXPECT_NEAR(static_cast<double>(blend->lateral_accel_limit_mps2()), limit, 1e-5 * limit);
  std::size_t flagged = 0;
  std::size_t disagree = 0;
  std::size_t gated = 0;
  std::size_t low_speed = 0;
  std::size_t weight_moved = 0;
  for (std::size_t k = 0; k < sd.size(); ++k) {
    sideslip::core::Sample<Scalar> s;
    s.speed_mps = static_cast<Scalar>(sd[k].speed_mps);
    s.steering_angle_rad = static_cast<Scalar>(sd[k].steering_angle_rad);
    s.lateral_accel_mps2 = static_cast<Scalar>(sd[k].lateral_accel_mps2);
    s.yaw_rate_radps = static_cast<Scalar>(sd[k].yaw_rate_radps);
    const BlendOutput<Scalar> o = blend->step(s);
    const auto ko = kf.step(s);
    const auto so = sat->step(s);
    Estimate<Scalar> se;
    ASSERT_TRUE(sat->estimate_at_lag(0, &se)) << k;
    const BlendOutput<Scalar> want =
        blend_estimates(blend_linear_weight(bc, ko.estimate.beta_sigma_rad, se.beta_sigma_rad),
                        ko.estimate, ko.status, se, so.status);
    const Status both = ko.status | so.status;
    const bool judged = (both & (sideslip::core::kStatusLowSpeed | kStatusNoEstimate |
                                 sideslip::core::kStatusLateralAccelRejected)) == 0U;
    if ((both & sideslip::core::kStatusLowSpeed) != 0U) ++low_speed;
    const bool gate = judged && std::fabs(s.lateral_accel_mps2) > blend->lateral_accel_limit_mps2();
    if (k == 1500 || k == 1700 || (k >= 1000 && k < 1100)) {
      ASSERT_FALSE(gate) << k;
      ASSERT_EQ(o.status & kStatusModelMismatch, want.status & kStatusModelMismatch) << k;
    }
    gated += gate ? 1U : 0U;
    ASSERT_EQ(o.status, want.status | (gate ? kStatusModelMismatch : 0U)) << k;
    ASSERT_EQ(o.estimate.state.beta_rad, want.estimate.state.beta_rad) << k;
    ASSERT_EQ(o.estimate.state.yaw_rate_radps, want.estimate.state.yaw_rate_radps) << k;
    if (!gate) {
      ASSERT_EQ(o.estimate.beta_sigma_rad, want.estimate.beta_sigma_rad) << k;
    }
    ASSERT_TRUE(std::isfinite(o.estimate.beta_sigma_rad)) << k;
    ASSERT_TRUE(std::isfinite(o.estimate.state.beta_rad)) << k;
    // Independent of blend_estimates and blend_linear_weight: the weight rule (w0 0.9, p 2)
    // in double without the normalisation, the mixture's mean and variance, and
    // under the gate at least the monitor's floor 0.035 rad and 0.5 |beta|.
    const double bk = static_cast<double>(ko.estimate.state.beta_rad);
    const double bs = static_cast<double>(se.state.beta_rad);
    const double sk = static_cast<double>(ko.estimate.beta_sigma_rad);
    const double ss = static_cast<double>(se.beta_sigma_rad);
    // (both sigmas 0, as before the first fused sample: no sigma to go by, w0)
    const double den = 0.9 * std::pow(ss, 4) + 0.1 * std::pow(sk, 4);
    const double w = den > 0.0 ? 0.9 * std::pow(ss, 4) / den : 0.9;
    if (std::fabs(w - 0.9) > 1e-3) ++weight_moved;
    const double tol = std::is_same_v<Scalar, float> ? 1e-6 : 1e-14;
    const double beta = w * bk + (1 - w) * bs;
    ASSERT_NEAR(static_cast<double>(o.estimate.state.beta_rad), beta, tol) << k;
    double sigma = std::sqrt(w * sk * sk + (1 - w) * ss * ss + w * (1 - w) * (bk - bs) * (bk - bs));
    if (gate) sigma = std::max(sigma, std::max(0.035, 0.5 * std::fabs(beta)));
    ASSERT_NEAR(static_cast<double>(o.estimate.beta_sigma_rad), sigma, tol * (1 + sigma)) << k;
    if (!is_valid(o.status)) ++flagged;
    if (std::fabs(bk - bs) > 1e-4) ++disagree;
  }
  EXPECT_GT(disagree, 100U);      // the two models do differ on this drive
  EXPECT_GT(weight_moved, 100U);  // and their sigmas move the weight away from 0.9
  EXPECT_GT(gated, 10U);          // and the drive goes beyond the believed friction
  EXPECT_GE(low_speed, 100U);
  if (wrong_rear) {
    EXPECT_GT(flagged, 100U);
  }
}

// The default margin and gain with equal mu, and another margin, gain and unequal mu (the
// larger axle's counts): the gate follows every input of its limit.
constexpr GateCase kDefaultGate{1.1, 1.0, 0.6, 0.6};
constexpr GateCase kOtherGate{1.3, 1.2, 0.35, 0.45};

TEST(ModelBlend, EqualsItsComponentsStepByStepDouble) {
  check_against_components<double>(false, kDefaultGate);
  check_against_components<double>(true, kDefaultGate);
  check_against_components<double>(false, kOtherGate);
}

TEST(ModelBlend, EqualsItsComponentsStepByStepFloat) {
  check_against_components<float>(false, kDefaultGate);
  check_against_components<float>(true, kDefaultGate);
  check_against_components<float>(false, kOtherGate);
}

// The weight rule against hand-computed values: sigma_kf 0.01, sigma_sat 0.02 rad, w0 0.9
// (the shipped rule is the fixed 0.8: sigma_power 0).
//   p 0: 0.9; p 1: 0.9 * 4 / (0.9 * 4 + 0.1 * 1) = 3.6 / 3.7;
//   p 2: 0.9 * 16 / (0.9 * 16 + 0.1) = 14.4 / 14.5; p 3: 57.6 / 57.7.
// The sigmas swapped give the saturating smoother the say: p 2: 0.9 / (0.9 + 0.1 * 16) = 0.36.
TEST(ModelBlend, WeightFollowsTheSigmasAsHandComputed) {
  BlendConfig<double> b;
  EXPECT_EQ(b.linear_weight, 0.8);
  EXPECT_EQ(b.sigma_power, 0);
  EXPECT_EQ(blend_linear_weight(b, 0.01, 0.02), 0.8);
  b.linear_weight = 0.9;
  const double want[] = {0.9, 3.6 / 3.7, 14.4 / 14.5, 57.6 / 57.7};
  for (int p = 0; p <= 3; ++p) {
    b.sigma_power = p;
    EXPECT_NEAR(blend_linear_weight(b, 0.01, 0.02), want[p], 1e-15) << p;
  }
  b.sigma_power = 2;
  EXPECT_NEAR(blend_linear_weight(b, 0.02, 0.01), 0.36, 1e-15);
  EXPECT_EQ(blend_linear_weight(b, 0.015, 0.015), 0.9);  // equal sigmas: w0
  // w0 0 or 1 stays, also where one sigma is 0 (without the guard 0 / 0 would be NaN there);
  // no sigma to go by (both 0, a NaN, an infinity) leaves w0.
  b.linear_weight = 1.0;
  EXPECT_EQ(blend_linear_weight(b, 0.01, 0.5), 1.0);
  EXPECT_EQ(blend_linear_weight(b, 0.01, 0.0), 1.0);
  b.linear_weight = 0.0;
  EXPECT_EQ(blend_linear_weight(b, 0.5, 0.01), 0.0);
  EXPECT_EQ(blend_linear_weight(b, 0.0, 0.01), 0.0);
  b.linear_weight = 0.9;
  EXPECT_EQ(blend_linear_weight(b, 0.0, 0.0), 0.9);
  EXPECT_EQ(blend_linear_weight(b, std::nan(""), 0.01), 0.9);
  EXPECT_EQ(blend_linear_weight(b, 0.01, HUGE_VAL), 0.9);
  // Float at p 3: 1e-3 and 2e-3 rad, 0.9 / (0.9 + 0.1 / 64); and 1e-12, 2e-12 rad, whose
  // sigma^6 (~1e-72) would underflow unnormalised: the same weight.
  BlendConfig<float> f;
  f.linear_weight = 0.9F;
  f.sigma_power = 3;
  EXPECT_NEAR(blend_linear_weight(f, 1e-3F, 2e-3F), 0.9F / (0.9F + 0.1F / 64.0F), 1e-6F);
  EXPECT_NEAR(blend_linear_weight(f, 1e-12F, 2e-12F), 0.9F / (0.9F + 0.1F / 64.0F), 1e-6F);
  // Refused powers are named.
  b.sigma_power = 4;
  EXPECT_STREQ(sideslip::core::validate(b).bad_field, "sigma_power");
  b.sigma_power = -1;
  EXPECT_STREQ(sideslip::core::validate(b).bad_field, "sigma_power");
}

// A refusal of the Kalman filter's settings is named with its field, and so is a NaN margin.
TEST(ModelBlend, KalmanConfigRefusalIsNamed) {
  KalmanSaturatingBlend<double> b;
  KalmanConfig<double> kc;
  kc.lateral_accel_meas_mps2 = -1.0;
  EXPECT_EQ(b.configure(sideslip::test::ferrari_config<double>(PriorMode::kMarginal), kc,
                        SaturatingConfig<double>{}, BlendConfig<double>{}),
            kStatusInvalidConfig);
  EXPECT_STREQ(b.check().bad_field, "lateral_accel_meas_mps2");
  BlendConfig<double> nan_margin;
  nan_margin.friction_margin = std::nan("");
  EXPECT_EQ(b.configure(sideslip::test::ferrari_config<double>(PriorMode::kMarginal),
                        KalmanConfig<double>{}, SaturatingConfig<double>{}, nan_margin),
            kStatusInvalidConfig);
  EXPECT_STREQ(b.check().bad_field, "friction_margin");
}

}  // namespace
