// FixedLagWindow's capacity bounds its arrays only: a window of capacity C configured with
// length M gives the bits of a window whose capacity is M (the host tools run every length
// through one instantiation). Likewise for the saturating smoother's capacity.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <type_traits>
#include <vector>

#include <Eigen/Dense>

#include "sideslip/core/nonlinear_smoother.hpp"
#include "sideslip/core/offset_smoother.hpp"
#include "sideslip/core/sideslip.hpp"
#include "test_support.hpp"

namespace {

using namespace sideslip::core;  // NOLINT(google-build-using-namespace)

// A drive with low-speed stretches (synthetic_drive) and some rejected inputs.
std::vector<Sample<double>> drive() {
  auto s = sideslip::test::synthetic_drive(1200, 3);
  for (std::size_t k = 150; k < s.size(); k += 173) {
    s[k].lateral_accel_mps2 = std::numeric_limits<double>::quiet_NaN();
  }
  for (std::size_t k = 400; k < s.size(); k += 311) s[k].yaw_rate_radps = 10.0;
  return s;
}

// Every step's status and every readable lag of `a` equal those of `b` to the bit.
template <typename A, typename B, typename Scalar>
void expect_same_bits(A* a, B* b, const std::vector<Sample<Scalar>>& s, std::size_t m) {
  std::size_t compared = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto oa = a->step(s[k]);
    const auto ob = b->step(s[k]);
    ASSERT_EQ(oa.status, ob.status) << k;
    ASSERT_EQ(oa.window_samples, ob.window_samples) << k;
    if constexpr (std::is_same_v<std::decay_t<decltype(oa)>, SmootherOutput<Scalar>>) {
      ASSERT_EQ(oa.newest.state.beta_rad, ob.newest.state.beta_rad) << k;
      ASSERT_EQ(oa.window_start.state.beta_rad, ob.window_start.state.beta_rad) << k;
      ASSERT_EQ(oa.window_start.beta_sigma_rad, ob.window_start.beta_sigma_rad) << k;
      ASSERT_EQ(oa.predicted.state.beta_rad, ob.predicted.state.beta_rad) << k;
      ASSERT_EQ(oa.predicted.state.yaw_rate_radps, ob.predicted.state.yaw_rate_radps) << k;
    }
    for (std::size_t lag = 0; lag < m; ++lag) {
      Estimate<Scalar> ea;
      Estimate<Scalar> eb;
      const bool ha = a->estimate_at_lag(lag, &ea);
      ASSERT_EQ(ha, b->estimate_at_lag(lag, &eb)) << k << " lag " << lag;
      if (!ha) continue;
      ASSERT_EQ(ea.state.beta_rad, eb.state.beta_rad) << k << " lag " << lag;
      ASSERT_EQ(ea.state.yaw_rate_radps, eb.state.yaw_rate_radps) << k << " lag " << lag;
      ASSERT_EQ(ea.beta_sigma_rad, eb.beta_sigma_rad) << k << " lag " << lag;
      // The whole state, e.g. the offset model's b_ay or the stiffness scales.
      typename A::State xa;
      typename B::State xb;
      ASSERT_TRUE(a->state_at_lag(lag, &xa)) << k;
      ASSERT_TRUE(b->state_at_lag(lag, &xb)) << k;
      for (Eigen::Index i = 0; i < xa.size(); ++i) ASSERT_EQ(xa(i), xb(i)) << k << " state " << i;
      ++compared;
    }
  }
  // Lag 0 is readable at every step; deeper lags wherever the window holds them.
  EXPECT_GE(compared, s.size() + (m > 1 ? s.size() / 2 : 0));
}

template <std::size_t M, typename Scalar>
void fixed_lag_length_is_capacity_free(PriorMode mode) {
  const auto cfg = sideslip::test::ferrari_config<Scalar>(mode);
  const auto sd = drive();
  auto big = std::make_unique<FixedLagSmoother<Scalar, 20>>();
  auto own = std::make_unique<FixedLagSmoother<Scalar, M>>();
  ASSERT_EQ(big->configure(cfg, {}, M), kStatusOk);
  ASSERT_EQ(own->configure(cfg), kStatusOk);
  EXPECT_EQ(big->window_length(), M);
  if constexpr (std::is_same_v<Scalar, float>) {
    expect_same_bits(big.get(), own.get(), sideslip::test::to_float(sd), M);
  } else {
    expect_same_bits(big.get(), own.get(), sd, M);
  }
}

TEST(FixedLagWindow, LengthWithinALargerCapacityGivesTheSameBits) {
  for (PriorMode mode : {PriorMode::kMarginal, PriorMode::kPaper}) {
    fixed_lag_length_is_capacity_free<1, double>(mode);
    fixed_lag_length_is_capacity_free<2, double>(mode);
    fixed_lag_length_is_capacity_free<5, double>(mode);
    fixed_lag_length_is_capacity_free<5, float>(mode);
    fixed_lag_length_is_capacity_free<7, double>(mode);
    fixed_lag_length_is_capacity_free<20, double>(mode);
  }
}

TEST(FixedLagWindow, OffsetModelLengthWithinALargerCapacityGivesTheSameBits) {
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  OffsetNoise<double> on;
  on.offset_walk_mps2 = 0.01;
  auto big = std::make_unique<OffsetFixedLagSmoother<double, 20>>();
  auto own = std::make_unique<OffsetFixedLagSmoother<double, 4>>();
  ASSERT_EQ(big->configure(cfg, on, 4), kStatusOk);
  ASSERT_EQ(own->configure(cfg, on), kStatusOk);
  expect_same_bits(big.get(), own.get(), drive(), 4);
}

TEST(FixedLagWindow, SaturatingLengthWithinALargerCapacityGivesTheSameBits) {
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  SaturatingConfig<double> sc;
  sc.front_mu = 0.9;  // saturating: the Gauss-Newton path, not the linear limit
  sc.rear_mu = 0.8;
  auto big = std::make_unique<SaturatingFixedLagSmoother<double, 10>>();
  auto own = std::make_unique<SaturatingFixedLagSmoother<double, 3>>();
  ASSERT_EQ(big->configure(cfg, sc, 3), kStatusOk);
  ASSERT_EQ(own->configure(cfg, sc), kStatusOk);
  EXPECT_EQ(big->window_length(), 3U);
  expect_same_bits(big.get(), own.get(), drive(), 3);
}

TEST(FixedLagWindow, LengthOutsideTheCapacityIsRefusedByName) {
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  FixedLagSmoother<double, 5> fl;
  for (std::size_t m : {std::size_t{0}, std::size_t{6}}) {
    EXPECT_EQ(fl.configure(cfg, {}, m), kStatusInvalidConfig) << m;
    EXPECT_STREQ(fl.check().bad_field, "window_length");
    Sample<double> in;
    in.speed_mps = 20.0;
    EXPECT_EQ(fl.step(in).status, kStatusInvalidConfig | kStatusNoEstimate);
  }
  EXPECT_EQ(fl.configure(cfg, {}, 5), kStatusOk);
  auto sat = std::make_unique<SaturatingFixedLagSmoother<double, 5>>();
  EXPECT_EQ(sat->configure(cfg, SaturatingConfig<double>{}, 6), kStatusInvalidConfig);
  EXPECT_STREQ(sat->check().bad_field, "window_length");
}

}  // namespace

// The linear smoother's monitor input: the NIS of a sample's innovations against a predicted
// state and covariance, against the textbook form written out here with Eigen (unwhitened:
// S = H P H^T + R, v = z - H x - [0, Cf/m delta]).
TEST(FixedLagWindowMonitor, InnovationNisEqualsTheDenseTextbookForm) {
  using sideslip::core::BicycleWindowModel;
  sideslip::core::EstimatorConfig<double> cfg;
  cfg.vehicle.mass_kg = 1500.0;
  cfg.vehicle.yaw_inertia_kgm2 = 2500.0;
  cfg.vehicle.cog_to_front_axle_m = 1.2;
  cfg.vehicle.cog_to_rear_axle_m = 1.5;
  cfg.vehicle.cornering_stiffness_front_npr = 80000.0;
  cfg.vehicle.cornering_stiffness_rear_npr = 95000.0;
  cfg.noise.yaw_rate_meas_radps = 0.004;
  cfg.noise.lateral_accel_mps2 = 0.12;
  BicycleWindowModel<double> model;
  model.configure(cfg, {});
  sideslip::core::GatedSample<double> gs;
  gs.sample.speed_mps = 17.0;
  gs.sample.steering_angle_rad = 0.03;
  gs.sample.yaw_rate_radps = 0.21;
  gs.sample.lateral_accel_mps2 = 3.4;
  Eigen::Vector2d x(-0.004, 0.2);
  Eigen::Matrix2d p;
  p << 4e-5, -1e-6, -1e-6, 9e-6;
  const double m = cfg.vehicle.mass_kg;
  const double cf = cfg.vehicle.cornering_stiffness_front_npr;
  const double cr = cfg.vehicle.cornering_stiffness_rear_npr;
  const double lf = cfg.vehicle.cog_to_front_axle_m;
  const double lr = cfg.vehicle.cog_to_rear_axle_m;
  const double u = gs.sample.speed_mps;
  Eigen::Matrix2d h;
  h << 0.0, 1.0, -(cf + cr) / m, -(cf * lf - cr * lr) / (m * u);
  Eigen::Vector2d z(gs.sample.yaw_rate_radps, gs.sample.lateral_accel_mps2);
  Eigen::Vector2d v = z - h * x - Eigen::Vector2d(0.0, cf / m * gs.sample.steering_angle_rad);
  Eigen::Matrix2d r = Eigen::Vector2d(cfg.noise.yaw_rate_meas_radps * cfg.noise.yaw_rate_meas_radps,
                                      cfg.noise.lateral_accel_mps2 * cfg.noise.lateral_accel_mps2)
                          .asDiagonal();
  const double both = v.dot((h * p * h.transpose() + r).inverse() * v);
  int dof = -1;
  gs.use_yaw_rate = true;
  gs.use_lateral_accel = true;
  EXPECT_NEAR(model.innovation_nis(cfg, gs, x, p, &dof), both, 1e-10 * both);
  EXPECT_EQ(dof, 2);
  gs.use_lateral_accel = false;  // yaw rate alone
  const double s_r = p(1, 1) + r(0, 0);
  EXPECT_NEAR(model.innovation_nis(cfg, gs, x, p, &dof), v(0) * v(0) / s_r,
              1e-10 * v(0) * v(0) / s_r);
  EXPECT_EQ(dof, 1);
  gs.use_yaw_rate = false;  // nothing to innovate
  EXPECT_EQ(model.innovation_nis(cfg, gs, x, p, &dof), 0.0);
  EXPECT_EQ(dof, 0);
}
