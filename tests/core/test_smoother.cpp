// Fixed-lag smoother, batch and Kalman filter against independent references.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "reference_checks.hpp"
#include "sideslip/core/sideslip.hpp"
#include "test_support.hpp"

namespace {

using namespace sideslip::core;  // NOLINT(google-build-using-namespace)
using sideslip::test::DenseProblem;

TEST(Batch, MatchesDenseSolveAndCovarianceForN50) {
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  const auto s = sideslip::test::synthetic_drive(50);
  const auto est = sideslip::test::batch_solve(cfg, s, 50);
  DenseProblem p(50);
  sideslip::test::add_prior(&p, 0, zero_vec2<double>(), cfg.noise.initial_prior);
  sideslip::test::add_chain(&p, cfg, s.data(), 50, false);
  const Eigen::VectorXd x = p.solve();
  const Eigen::MatrixXd cov = p.covariance();
  for (int k = 0; k < 50; ++k) {
    const auto& e = est[static_cast<std::size_t>(k)];
    EXPECT_NEAR(e.state.beta_rad, x(2 * k), 1e-10 * std::max(1.0, std::abs(x(2 * k)))) << k;
    EXPECT_NEAR(e.state.yaw_rate_radps, x(2 * k + 1), 1e-10) << k;
    EXPECT_NEAR(e.beta_sigma_rad, std::sqrt(cov(2 * k, 2 * k)), 1e-10) << k;
  }
}

TEST(FixedLagMarginal, EqualsBatchOfSamplesSoFarOnSyntheticDrive) {
  sideslip::test::check_marginal_exact(sideslip::test::synthetic_drive(400), 400);
}

// The Kalman filter with the smoother's noise model (marginal lag 0 is then the same estimate).
KalmanConfig<double> kalman_like(const EstimatorConfig<double>& cfg) {
  KalmanConfig<double> kc;
  kc.process_noise = ProcessNoiseModel::kDiagonal;
  kc.beta_process_rad = cfg.noise.beta_dynamics_rad;
  kc.yaw_rate_process_radps = cfg.noise.yaw_rate_dynamics_radps;
  kc.lateral_accel_meas_mps2 = cfg.noise.lateral_accel_mps2;
  kc.yaw_rate_meas_radps = cfg.noise.yaw_rate_meas_radps;
  kc.initial_sigma = cfg.noise.initial_prior;
  return kc;
}

TEST(FixedLagMarginal, EqualsKalmanFilterWithTheSameNoiseModel) {
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  KalmanConfig<double> kc = kalman_like(cfg);
  kc.monitor.enabled = false;  // the model's own sigma (the monitor may widen it)
  LinearKalmanFilter<double> kf;
  ASSERT_EQ(kf.configure(cfg, kc), kStatusOk);
  KalmanConfig<double> monitored = kc;
  monitored.monitor.enabled = true;
  LinearKalmanFilter<double> kfm;
  ASSERT_EQ(kfm.configure(cfg, monitored), kStatusOk);
  FixedLagSmootherWithoutMonitor<double, 5> fl;
  ASSERT_EQ(fl.configure(cfg), kStatusOk);
  const auto s = sideslip::test::synthetic_drive(3000, 3);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto a = fl.step(s[k]);
    const auto b = kf.step(s[k]);
    const auto c = kfm.step(s[k]);
    ASSERT_NEAR(a.newest.state.beta_rad, b.estimate.state.beta_rad, 1e-9) << k;
    ASSERT_NEAR(a.newest.state.yaw_rate_radps, b.estimate.state.yaw_rate_radps, 1e-9) << k;
    ASSERT_NEAR(a.newest.beta_sigma_rad, b.estimate.beta_sigma_rad, 1e-9) << k;
    // The monitor judges; it never moves the state, and never narrows sigma.
    ASSERT_EQ(c.estimate.state.beta_rad, b.estimate.state.beta_rad) << k;
    ASSERT_GE(c.estimate.beta_sigma_rad, b.estimate.beta_sigma_rad) << k;
  }
}

// The two files that make the monitor fire on synthetic_drive(3000, 3): the stiffness halved
// (the kinematic gates flag part of the drive), and in addition the sigmas understated (a_y
// 0.05 m/s^2 against the drive's 0.17, dynamics 1e-4: the NIS test fails and sets the sigma
// inflation).
EstimatorConfig<double> wrong_file(bool understated) {
  auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  cfg.vehicle.cornering_stiffness_front_npr *= 0.5;
  cfg.vehicle.cornering_stiffness_rear_npr *= 0.5;
  if (understated) {
    cfg.noise.lateral_accel_mps2 = 0.05;
    cfg.noise.beta_dynamics_rad = 1e-4;
    cfg.noise.yaw_rate_dynamics_radps = 1e-4;
  }
  return cfg;
}

// The window's monitor wiring: marginal lag 0 is the KF's estimate and the window's prediction
// block the KF's prediction, so the monitored smoother (NIS of the joint innovation against the
// kept prediction covariance) and the monitored KF (sequential innovations) give the same
// verdicts and sigma, on the two files of wrong_file().
TEST(FixedLagMarginal, MonitorVerdictsEqualTheMonitoredKalmanFilters) {
  const auto s = sideslip::test::synthetic_drive(3000, 3);
  for (const bool understated : {false, true}) {
    const auto cfg = wrong_file(understated);
    // Both with the shipped running sums, and both with the re-summing ring, so that in each
    // pair the sums are the same and only the wiring differs. (The two estimators' step NIS
    // agree to rounding, so their running cells quantise to the same unit unless one lands
    // within rounding of a half unit: sigma would then differ by ~1e-5 relative and this test
    // would fail on that step. It does not on this drive.)
    LinearKalmanFilter<double> kf;
    ASSERT_EQ(kf.configure(cfg, kalman_like(cfg)), kStatusOk);
    FixedLagSmoother<double, 5> fl;
    ASSERT_EQ(fl.configure(cfg), kStatusOk);
    LinearKalmanFilter<double, ConsistencyMonitor<double>> kf_resum;
    ASSERT_EQ(kf_resum.configure(cfg, kalman_like(cfg)), kStatusOk);
    FixedLagWindow<BicycleWindowModel<double, true, ConsistencyMonitor<double, 100>>, 5> fl_resum;
    ASSERT_EQ(fl_resum.configure(cfg), kStatusOk);
    std::size_t flagged = 0;
    std::size_t inflated = 0;  // steps whose NIS test failed (sigma inflated by sqrt(NIS / dof))
    for (std::size_t k = 0; k < s.size(); ++k) {
      const auto a = fl.step(s[k]);
      const auto b = kf.step(s[k]);
      const auto ar = fl_resum.step(s[k]);
      const auto br = kf_resum.step(s[k]);
      ASSERT_EQ(a.status & kStatusModelMismatch, b.status & kStatusModelMismatch) << k;
      ASSERT_EQ(ar.status & kStatusModelMismatch, br.status & kStatusModelMismatch) << k;
      if ((a.status & kStatusModelMismatch) != 0U) ++flagged;
      if (b.monitor.sigma_inflation > 1.0) ++inflated;
      ASSERT_NEAR(a.newest.beta_sigma_rad, b.estimate.beta_sigma_rad,
                  1e-9 * b.estimate.beta_sigma_rad + 1e-12)
          << k;
      ASSERT_NEAR(ar.newest.beta_sigma_rad, br.estimate.beta_sigma_rad,
                  1e-9 * br.estimate.beta_sigma_rad + 1e-12)
          << k;
    }
    std::printf("monitored fgls = monitored KF (%s): %zu of %zu samples flagged, %zu by NIS\n",
                understated ? "sigmas understated" : "stiffness x 0.5", flagged, s.size(),
                inflated);
    if (understated) {
      EXPECT_GT(inflated, 100U);  // NIS failures, whose sigma inflation is compared
    } else {
      EXPECT_GT(flagged, 100U);  // a mix of flagged and unflagged verdicts
      EXPECT_LT(flagged + 100U, s.size());
    }
  }
}

// The Kalman filter's running fixed-point sums (its default monitor ring) against the
// re-summing ring: the monitor never moves the state, so beta and r are bit for bit the same,
// the verdicts are the same on this drive, and sigma_beta moves by no more than the sums'
// stated quantisation (consistency_monitor.hpp), at the default NIS window of 100 samples and
// at the largest, 400: the NIS sum is off by at most window/2 units of 2^-8, and the inflation
// sqrt(NIS/dof) is applied only when NIS exceeds its chi-square bound (> dof >= the window's
// fused samples), so it is off by < (window/512) / (2 window) < 1e-3 relative; the drift gate's
// floor is off by at most (window - 1)/2 units of 2^-24 rad (< window 2^-25 rad).
TEST(KalmanFilter, RunningMonitorSumsMoveOnlySigmaWithinTheirQuantisation) {
  const auto s = sideslip::test::synthetic_drive(3000, 3);
  // The two files of wrong_file().
  for (const int window : {100, 400}) {
    for (const bool understated : {false, true}) {
      const auto cfg = wrong_file(understated);
      KalmanConfig<double> kc = kalman_like(cfg);
      kc.monitor.nis_window_samples = window;
      LinearKalmanFilter<double> running;
      LinearKalmanFilter<double, ConsistencyMonitor<double>> resum;
      ASSERT_EQ(running.configure(cfg, kc), kStatusOk);
      ASSERT_EQ(resum.configure(cfg, kc), kStatusOk);
      const double drift_bound_rad = window * std::ldexp(1.0, -25);
      std::size_t flagged = 0;
      std::size_t inflated = 0;
      double worst = 0.0;
      for (std::size_t k = 0; k < s.size(); ++k) {
        const auto a = running.step(s[k]);
        const auto b = resum.step(s[k]);
        ASSERT_EQ(a.estimate.state.beta_rad, b.estimate.state.beta_rad) << k;
        ASSERT_EQ(a.estimate.state.yaw_rate_radps, b.estimate.state.yaw_rate_radps) << k;
        ASSERT_EQ(a.status, b.status) << k;
        if ((a.status & kStatusModelMismatch) != 0U) ++flagged;
        if (b.monitor.sigma_inflation > 1.0) ++inflated;
        const double d = std::fabs(a.estimate.beta_sigma_rad - b.estimate.beta_sigma_rad);
        worst = std::max(worst, d);
        ASSERT_LE(d, 1e-3 * b.estimate.beta_sigma_rad + drift_bound_rad) << k;
      }
      std::printf(
          "KF running vs re-summed monitor (window %d, %s): %zu of %zu flagged, %zu by "
          "NIS, max |dsigma| %.3g rad\n",
          window, understated ? "sigmas understated" : "stiffness x 0.5", flagged, s.size(),
          inflated, worst);
      EXPECT_GT(worst, 0.0);  // the two rings are different sums (not one type twice)
      if (understated) {
        EXPECT_GT(inflated, 100U);  // the NIS rule fires, so its sums are compared
      } else if (window == 100) {
        // A mix of flagged and unflagged verdicts. (At 400 the drift gate's allowance, which
        // grows with the window's kinematic sums, flags only a few steps of this drive.)
        EXPECT_GT(flagged, 100U);
        EXPECT_LT(flagged + 100U, s.size());
      }
    }
  }
}

// Paper mode: each window is the authors' least-squares problem; compare the
// whole window with a dense solve of it built from the factor functions.
TEST(FixedLagPaper, EveryWindowMatchesDenseSolve) {
  sideslip::test::check_paper_windows_against_dense(sideslip::test::synthetic_drive(200, 5));
}

TEST(FixedLag, LowSpeedGivesKinematicBetaAndFusionResumesCleanly) {
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  auto s = sideslip::test::synthetic_drive(600, 9);
  for (std::size_t k = 200; k < 300; ++k) s[k].speed_mps = 0.5 + 0.01 * static_cast<double>(k % 7);
  FixedLagSmootherWithoutMonitor<double, 5> fl;
  ASSERT_EQ(fl.configure(cfg), kStatusOk);
  FixedLagSmootherWithoutMonitor<double, 5>
      fresh;  // reference: a new estimator started at sample 300
  ASSERT_EQ(fresh.configure(cfg), kStatusOk);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto out = fl.step(s[k]);
    if (k >= 200 && k < 300) {
      EXPECT_NE(out.status & kStatusLowSpeed, 0U) << k;
      EXPECT_EQ(out.window_samples, 0U);
      EXPECT_NEAR(out.newest.state.beta_rad,
                  std::atan(1.07 * std::tan(s[k].steering_angle_rad) / 2.4), 1e-14);
      EXPECT_DOUBLE_EQ(out.newest.state.yaw_rate_radps, s[k].yaw_rate_radps);
    } else {
      EXPECT_EQ(out.status & kStatusLowSpeed, 0U) << k;
    }
    if (k >= 300) {
      const auto ref = fresh.step(s[k]);
      EXPECT_EQ(out.newest.state.beta_rad, ref.newest.state.beta_rad) << k;
      EXPECT_EQ(out.window_start.state.beta_rad, ref.window_start.state.beta_rad) << k;
    }
  }
}

TEST(FixedLag, NonFiniteAndOutOfRangeInputsAreRejectedWithStatusBits) {
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  const auto clean = sideslip::test::synthetic_drive(100, 11);
  auto s = clean;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  s[20].yaw_rate_radps = nan;
  s[30].lateral_accel_mps2 = inf;
  s[40].speed_mps = nan;
  s[50].steering_angle_rad = 3.0;  // out of range (road wheel)
  s[60].lateral_accel_mps2 = 500.0;
  FixedLagSmootherWithoutMonitor<double, 5> fl;
  ASSERT_EQ(fl.configure(cfg), kStatusOk);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto out = fl.step(s[k]);
    EXPECT_TRUE(std::isfinite(out.newest.state.beta_rad)) << k;
    EXPECT_TRUE(std::isfinite(out.newest.state.yaw_rate_radps)) << k;
    EXPECT_TRUE(std::isfinite(out.newest.beta_sigma_rad)) << k;
    EXPECT_TRUE(is_valid(out.status)) << k;
    const bool yaw_bad = k == 20;
    const bool ay_bad = k == 30 || k == 60;
    EXPECT_EQ((out.status & kStatusYawRateRejected) != 0U, yaw_bad) << k;
    EXPECT_EQ((out.status & kStatusLateralAccelRejected) != 0U, ay_bad) << k;
    EXPECT_EQ((out.status & kStatusSpeedRejected) != 0U, k == 40) << k;
    EXPECT_EQ((out.status & kStatusSteeringRejected) != 0U, k == 50) << k;
  }
  // A rejected measurement means that factor is dropped: the same as a batch
  // over data without that factor. Check sample 20 via a variance increase.
  FixedLagSmootherWithoutMonitor<double, 5> a;
  FixedLagSmootherWithoutMonitor<double, 5> b;
  ASSERT_EQ(a.configure(cfg), kStatusOk);
  ASSERT_EQ(b.configure(cfg), kStatusOk);
  SmootherOutput<double> oa;
  SmootherOutput<double> ob;
  for (std::size_t k = 0; k <= 20; ++k) {
    oa = a.step(clean[k]);
    ob = b.step(s[k]);
  }
  EXPECT_GT(ob.newest.beta_sigma_rad, oa.newest.beta_sigma_rad);
}

TEST(FixedLag, InvalidConfigurationNamesTheField) {
  auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  cfg.vehicle.cornering_stiffness_rear_npr = -1.0;
  FixedLagSmootherWithoutMonitor<double, 5> fl;
  EXPECT_EQ(fl.configure(cfg), kStatusInvalidConfig);
  EXPECT_STREQ(fl.check().bad_field, "cornering_stiffness_rear_npr");
  const auto out = fl.step(sideslip::test::synthetic_drive(1)[0]);
  EXPECT_NE(out.status & kStatusInvalidConfig, 0U);
  EXPECT_EQ(out.newest.state.beta_rad, 0.0);
  cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  cfg.noise.lateral_accel_mps2 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(fl.configure(cfg), kStatusInvalidConfig);
  EXPECT_STREQ(fl.check().bad_field, "lateral_accel_mps2");
  cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  cfg.limits.min_speed_mps = 0.0;
  EXPECT_EQ(fl.configure(cfg), kStatusInvalidConfig);
  EXPECT_STREQ(fl.check().bad_field, "min_speed_mps");
}

TEST(Batch, CapacityIsChecked) {
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  BatchSmoother<double> b;
  ASSERT_EQ(b.configure(cfg), kStatusOk);
  const auto s = sideslip::test::synthetic_drive(10);
  std::vector<BatchCell<double>> cells(9);
  std::vector<Estimate<double>> est(10);
  const auto r = b.solve(s.data(), 10, cells.data(), cells.size(), est.data(), nullptr);
  EXPECT_NE(r.status & kStatusCapacityExceeded, 0U);
}

}  // namespace
