// Safe calibration (docs/calibration.md): every refusal reason on a constructed
// drive, the physical bounds, the prior, the standard errors against a
// finite-difference Hessian of the MAP cost, and the issue-12 hatchback case.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Dense>

#include "host/calibration.hpp"
#include "host/dataset.hpp"
#include "host/simulator.hpp"
#include "host/vehicle_file.hpp"
#include "sim_test_support.hpp"

namespace {

namespace h = sideslip::host;

using sideslip::test::linear_sedan;

std::filesystem::path source(const char* rel) {
  return sideslip::test::source_path(rel);
}

h::Dataset drive(const h::VehicleFile& car, h::ManoeuvreKind kind, double speed, double amp,
                 double ramp, double duration, double lap_ay = 0) {
  h::ManoeuvreSpec m;
  m.kind = kind;
  m.speed_mps = speed;
  m.steer_amplitude_rad = amp;
  m.steer_ramp_radps = ramp;
  m.duration_s = duration;
  m.lap_lateral_accel_mps2 = lap_ay;
  return h::simulate(car, m).measured;
}

// A gentle lap of the linear sedan: informative, in the linear range.
h::Dataset gentle_lap(const h::VehicleFile& car) {
  return drive(car, h::ManoeuvreKind::kLap, 25.0, 0, -1, 0, 3.5);
}

h::VehicleFile scaled_start(const h::VehicleFile& truth, double kf, double kr, double kj) {
  h::VehicleFile s = truth;
  s.has_tyre = false;
  s.estimator.vehicle.cornering_stiffness_front_npr *= kf;
  s.estimator.vehicle.cornering_stiffness_rear_npr *= kr;
  s.estimator.vehicle.yaw_inertia_kgm2 *= kj;
  return s;
}

std::string reason(const h::VehicleFile& start, const h::Dataset& d, h::CalibrationOptions o) {
  const h::CalibrationResult r = h::calibrate(start, d, o);
  EXPECT_TRUE(r.refused) << "expected a refusal";
  return r.reason;
}

TEST(SafeCalibration, AcceptsAGentleLapAndImprovesTheHeldOutTail) {
  const auto truth = linear_sedan();
  const auto d = gentle_lap(truth);
  h::CalibrationOptions o;
  o.fit_inertia = true;
  const auto r = h::calibrate(scaled_start(truth, 0.75, 1.25, 1.15), d, o);
  ASSERT_FALSE(r.refused) << r.reason;
  EXPECT_LT(r.heldout_yaw_rms_fit, r.heldout_yaw_rms_start);
  const auto& vp = r.vehicle.estimator.vehicle;
  const auto& tp = truth.estimator.vehicle;
  // Closer to the truth than the start on both axles (the prior pulls
  // towards the start; the lap's load transfer is outside the linear model).
  const auto& sp = scaled_start(truth, 0.75, 1.25, 1.15).estimator.vehicle;
  EXPECT_LT(
      std::fabs(std::log(vp.cornering_stiffness_front_npr / tp.cornering_stiffness_front_npr)),
      std::fabs(std::log(sp.cornering_stiffness_front_npr / tp.cornering_stiffness_front_npr)));
  EXPECT_LT(std::fabs(std::log(vp.cornering_stiffness_rear_npr / tp.cornering_stiffness_rear_npr)),
            std::fabs(std::log(sp.cornering_stiffness_rear_npr / tp.cornering_stiffness_rear_npr)));
  EXPECT_GT(r.fisher_condition, 1.0);
  EXPECT_EQ(r.values.size(), 3U);
}

TEST(SafeCalibration, RefusesTooShort) {
  const auto truth = linear_sedan();
  const auto d = drive(truth, h::ManoeuvreKind::kSineWithDwell, 22.0, 0.02, -1, 6.0);
  EXPECT_EQ(reason(truth, d, {}).rfind("too short", 0), 0U);
}

TEST(SafeCalibration, RefusesTooSlow) {
  const auto truth = linear_sedan();
  const auto d = drive(truth, h::ManoeuvreKind::kCircle, 6.0, 0.05, 0.0005, 40.0);
  EXPECT_EQ(reason(truth, d, {}).rfind("too slow", 0), 0U);
}

TEST(SafeCalibration, RefusesTooStraight) {
  const auto truth = linear_sedan();
  const auto d = drive(truth, h::ManoeuvreKind::kCircle, 20.0, 0.0005, 0.0, 40.0);
  EXPECT_EQ(reason(truth, d, {}).rfind("too straight", 0), 0U);
}

TEST(SafeCalibration, RefusesSaturationAgainstMuG) {
  // The demo sedan's default circle ramps towards the limit: |a_y| > 0.6 g.
  const auto car = h::load_vehicle_file(source("vehicles/demo_sedan.toml"));
  const auto d = drive(car, h::ManoeuvreKind::kCircle, 0, 0, -1, 0);
  h::CalibrationOptions o;
  o.road_mu = 1.0;
  EXPECT_NE(reason(car, d, o).find("(saturation)"), std::string::npos);
  // The same drive with a high-friction road is not refused for saturation.
  o.road_mu = 2.0;
  const auto r = h::calibrate(car, d, o);
  EXPECT_EQ(r.reason.find("(saturation)"), std::string::npos) << r.reason;
}

TEST(SafeCalibration, RefusesASpin) {
  // A gentle lap with one second in which the yaw rate departs from a_y / u by
  // 0.2 rad/s: the kinematic sideslip rate of a car that is rotating away.
  const auto truth = linear_sedan();
  auto d = gentle_lap(truth);
  for (std::size_t k = 3000; k < 3100; ++k) d.yaw_rate_radps[k] += 0.2;
  EXPECT_NE(reason(truth, d, {}).find("(spin or slide)"), std::string::npos);
}

TEST(SafeCalibration, RefusesWhenTheDriveIsNotInformative) {
  // A steady circle at constant speed and steering, the settling transient cut
  // off: J_z is invisible and C_f, C_r appear only through the understeer gradient.
  const auto truth = linear_sedan();
  const auto full = drive(truth, h::ManoeuvreKind::kCircle, 20.0, 0.01, 0.0, 70.0);
  h::Dataset d;
  for (std::size_t k = 1000; k < full.size(); ++k) {
    d.t_s.push_back(full.t_s[k] - full.t_s[1000]);
    d.speed_mps.push_back(full.speed_mps[k]);
    d.lateral_accel_mps2.push_back(full.lateral_accel_mps2[k]);
    d.yaw_rate_radps.push_back(full.yaw_rate_radps[k]);
    d.steering_angle_rad.push_back(full.steering_angle_rad[k]);
  }
  h::CalibrationOptions o;
  o.fit_inertia = true;
  const std::string why = reason(scaled_start(truth, 1.0, 1.0, 1.1), d, o);
  EXPECT_EQ(why.rfind("not informative", 0), 0U) << why;
}

TEST(SafeCalibration, RefusesWhenTheHeldOutTailGetsWorse) {
  // The first 75 % from a car with 0.6 x the stiffness, the tail from the
  // true car, starting at the truth: the fit moves away from what the tail needs.
  const auto truth = linear_sedan();
  const auto tail = gentle_lap(truth);
  auto soft = truth;
  soft.tyre.front.b *= 0.6;
  soft.tyre.rear.b *= 0.6;
  soft.estimator.vehicle.cornering_stiffness_front_npr *= 0.6;
  soft.estimator.vehicle.cornering_stiffness_rear_npr *= 0.6;
  const auto head = gentle_lap(soft);
  h::Dataset d;
  const std::size_t n = tail.size();
  const std::size_t cut = n - n / 4;
  for (std::size_t k = 0; k < n; ++k) {
    const h::Dataset& s = k < cut ? head : tail;
    d.t_s.push_back(tail.t_s[k]);
    d.speed_mps.push_back(s.speed_mps[k]);
    d.lateral_accel_mps2.push_back(s.lateral_accel_mps2[k]);
    d.yaw_rate_radps.push_back(s.yaw_rate_radps[k]);
    d.steering_angle_rad.push_back(s.steering_angle_rad[k]);
  }
  const std::string why = reason(scaled_start(truth, 1.0, 1.0, 1.0), d, {});
  EXPECT_EQ(why.rfind("the fit does not improve the held-out", 0), 0U) << why;
}

TEST(SafeCalibration, RefusesRaisingTheRearStiffnessAboveItsLimit) {
  // Start with C_r at 0.8 x the truth: the gentle lap asks for a stiffer rear axle.
  const auto truth = linear_sedan();
  const auto d = gentle_lap(truth);
  const auto start = scaled_start(truth, 1.0, 0.8, 1.0);
  const double cr_start = start.estimator.vehicle.cornering_stiffness_rear_npr;
  h::CalibrationOptions free;
  free.limits.max_rear_stiffness_raise = 3.0;  // no limit beyond the physical bound
  const auto r = h::calibrate(start, d, free);
  ASSERT_FALSE(r.refused) << r.reason;
  const double raise = r.vehicle.estimator.vehicle.cornering_stiffness_rear_npr / cr_start;
  ASSERT_GT(raise, 1.02);
  // The same fit, limited just under and just over the raise it makes.
  h::CalibrationOptions under = free;
  under.limits.max_rear_stiffness_raise = raise * (1.0 - 1e-6);
  const std::string why = reason(start, d, under);
  EXPECT_EQ(why.rfind("raises cornering_stiffness_rear_npr", 0), 0U) << why;
  EXPECT_NE(why.find(fmt::format("x{:.4f}", raise)), std::string::npos) << why;
  h::CalibrationOptions over = free;
  over.limits.max_rear_stiffness_raise = raise * (1.0 + 1e-6);
  EXPECT_FALSE(h::calibrate(start, d, over).refused);
  // A fit that lowers C_r passes any limit, 1.0 included.
  h::CalibrationOptions strict = free;
  strict.limits.max_rear_stiffness_raise = 1.0;
  const auto lowered = h::calibrate(scaled_start(truth, 1.0, 1.25, 1.0), d, strict);
  ASSERT_FALSE(lowered.refused) << lowered.reason;
  EXPECT_LT(lowered.vehicle.estimator.vehicle.cornering_stiffness_rear_npr,
            1.25 * truth.estimator.vehicle.cornering_stiffness_rear_npr);
}

TEST(SafeCalibration, StiffnessStaysWithinItsBoundsAndABoundIsARefusal) {
  // Start at 0.2 x the truth: the data want 5 x, the bound allows 3 x. A vague prior, so that
  // the data, not the prior, push the fit to the bound (the default prior, 0.1 in log C, holds
  // it well inside: the bound is the safeguard under a prior a user may loosen).
  const auto truth = linear_sedan();
  const auto d = gentle_lap(truth);
  const auto start = scaled_start(truth, 0.2, 0.2, 1.0);
  h::CalibrationOptions vague;
  vague.prior.log_stiffness_sigma = 1.0;
  const auto f = h::fit_regularised(start, d, 0, d.size(), vague);
  ASSERT_EQ(f.values.size(), 2U);
  for (const auto& v : f.values) {
    EXPECT_LE(v.value, 3.0 * v.start * (1.0 + 1e-9)) << v.name;
    EXPECT_GE(v.value, 0.3 * v.start * (1.0 - 1e-9)) << v.name;
  }
  EXPECT_TRUE(f.values[0].at_bound || f.values[1].at_bound);
  EXPECT_NE(reason(start, d, vague).find("reached its physical bound"), std::string::npos);
  // With the default prior the same start stays inside the bounds (and is no bound refusal).
  const auto fd = h::fit_regularised(start, d, 0, d.size(), {});
  for (const auto& v : fd.values) EXPECT_FALSE(v.at_bound) << v.name;
}

TEST(SafeCalibration, InertiaStaysWithinTheDynamicIndexRange) {
  // The issue-12 hatchback: nominal J_z 1,800 kg m^2; the fit must never write
  // a radius of gyration of 0.3 m. Either refused or J_z/(m lf lr) in [0.6, 1.5].
  auto car = linear_sedan();
  auto& vp = car.estimator.vehicle;
  vp.mass_kg = 1200.0;
  vp.cog_to_front_axle_m = 1.0;
  vp.cog_to_rear_axle_m = 1.5;
  vp.yaw_inertia_kgm2 = 1800.0;
  // Truth: the tyres of the sedan's slope at this car's loads.
  car.tyre.front.b *= (1200.0 * 1.5 / 2.5) / (1500.0 * 1.5 / 2.7);
  car.tyre.rear.b *= (1200.0 * 1.0 / 2.5) / (1500.0 * 1.2 / 2.7);
  const auto d = drive(car, h::ManoeuvreKind::kLap, 30.0, 0, -1, 0, 5.0);
  // A start far off in inertia (index 0.6 / 1.5 ends) is pulled, but bounded.
  for (double kj : {0.4, 2.5}) {
    auto start = scaled_start(car, 1.2, 0.8, kj);
    h::CalibrationOptions o;
    o.fit_inertia = true;
    const auto f = h::fit_regularised(start, d, 0, d.size(), o);
    const double index = f.fit.yaw_inertia_kgm2 / (1200.0 * 1.0 * 1.5);
    EXPECT_GE(index, 0.6 * (1.0 - 1e-9)) << kj;
    EXPECT_LE(index, 1.5 * (1.0 + 1e-9)) << kj;
    const auto r = h::calibrate(start, d, o);
    if (!r.refused) {
      const double wi = r.vehicle.estimator.vehicle.yaw_inertia_kgm2 / (1200.0 * 1.0 * 1.5);
      EXPECT_GE(wi, 0.6);
      EXPECT_LE(wi, 1.5);
    }
  }
}

TEST(SafeCalibration, PriorPullsTowardsTheStartValues) {
  const auto truth = linear_sedan();
  const auto d = gentle_lap(truth);
  const auto start = scaled_start(truth, 0.8, 1.2, 1.0);
  h::CalibrationOptions tight;
  tight.prior.log_stiffness_sigma = 1e-4;
  const auto ft = h::fit_regularised(start, d, 0, d.size(), tight);
  EXPECT_NEAR(ft.fit.cf_npr / start.estimator.vehicle.cornering_stiffness_front_npr, 1.0, 1e-3);
  EXPECT_NEAR(ft.fit.cr_npr / start.estimator.vehicle.cornering_stiffness_rear_npr, 1.0, 1e-3);
  // The default prior shrinks the step the data ask for (a vague prior's fit).
  h::CalibrationOptions vague;
  vague.prior.log_stiffness_sigma = 1e3;
  const auto fv = h::fit_regularised(start, d, 0, d.size(), vague);
  const auto fd = h::fit_regularised(start, d, 0, d.size(), {});
  for (int axle = 0; axle < 2; ++axle) {
    const double c0 = axle == 0 ? start.estimator.vehicle.cornering_stiffness_front_npr
                                : start.estimator.vehicle.cornering_stiffness_rear_npr;
    const double cd = axle == 0 ? fd.fit.cf_npr : fd.fit.cr_npr;
    const double cv = axle == 0 ? fv.fit.cf_npr : fv.fit.cr_npr;
    EXPECT_GT(std::fabs(std::log(cd / c0)), 0.0) << axle;
    EXPECT_LT(std::fabs(std::log(cd / c0)), std::fabs(std::log(cv / c0))) << axle;
  }
}

// The fit's standard errors (Gauss-Newton information at the optimum) against the inverse of a
// finite-difference Hessian of the MAP cost, relative tolerance tol, with the stiffness prior
// sigma given (J_z's prior is the default 0.2).
void expect_standard_errors_match_hessian(double log_stiffness_sigma, double tol) {
  const auto truth = linear_sedan();
  const auto d = gentle_lap(truth);
  h::CalibrationOptions o;
  o.fit_inertia = true;
  o.prior.log_stiffness_sigma = log_stiffness_sigma;
  const auto start = scaled_start(truth, 0.9, 1.1, 1.1);
  const auto f = h::fit_regularised(start, d, 0, d.size(), o);
  const std::size_t n = f.theta.size();
  ASSERT_EQ(n, 3U);
  Eigen::MatrixXd hess(3, 3);
  const double step = 1e-3;
  auto cost = [&](const std::vector<double>& th) {
    return h::regularised_cost(start, d, 0, d.size(), o, th, f.weight_yaw, f.weight_ay);
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      auto at = [&](double si, double sj) {
        std::vector<double> t = f.theta;
        t[i] += si * step;
        t[j] += sj * step;
        return cost(t);
      };
      hess(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          (at(1, 1) - at(1, -1) - at(-1, 1) + at(-1, -1)) / (4.0 * step * step);
    }
  }
  const Eigen::MatrixXd cov = hess.inverse();
  for (std::size_t i = 0; i < n; ++i) {
    const double se_log =
        std::sqrt(cov(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i)));
    const double se_rel = f.values[i].std_error / f.values[i].value;
    EXPECT_NEAR(se_rel, se_log, tol * se_log) << f.values[i].name;
  }
}

TEST(SafeCalibration, StandardErrorsMatchAFiniteDifferenceHessian) {
  // Gauss-Newton omits the residuals' curvature term: small at a good fit. With a loose
  // stiffness prior (0.3) every SE is within 5 % of the Hessian's.
  expect_standard_errors_match_hessian(0.3, 0.05);
  // At the shipped prior (0.1) J_z's is 5.8 % off here (0.106 vs 0.100 in log J_z, larger:
  // the "not informative" refusal errs towards refusing). The SE enters that refusal as SE /
  // prior sigma against 0.7, so a 10 % error moves the ratio by at most 10 %: the bound here.
  expect_standard_errors_match_hessian(h::CalibrationPrior{}.log_stiffness_sigma, 0.10);
}

TEST(SafeCalibration, NoiseSigmasStayWithinTheirDocumentedRanges) {
  const auto truth = linear_sedan();
  const auto d = gentle_lap(truth);
  h::CalibrationOptions o;
  o.fit_noise = true;
  o.fit_stiffness = false;  // the start is the truth: a stiffness fit has nothing to improve
  const auto r = h::calibrate(truth, d, o);
  ASSERT_FALSE(r.refused) << r.reason;
  const auto& n = r.vehicle.estimator.noise;
  const h::NoiseBounds b;
  EXPECT_GE(n.lateral_accel_mps2, b.lateral_accel_mps2[0]);
  EXPECT_LE(n.lateral_accel_mps2, b.lateral_accel_mps2[1]);
  EXPECT_GE(n.yaw_rate_meas_radps, b.yaw_rate_meas_radps[0]);
  EXPECT_GE(n.beta_dynamics_rad, b.beta_dynamics_rad[0]);
  EXPECT_GE(n.yaw_rate_dynamics_radps, b.yaw_rate_dynamics_radps[0]);
  EXPECT_LT(r.heldout_nll_fit, r.heldout_nll_start);
  EXPECT_EQ(r.values.size(), 4U);  // four sigmas, each with a standard error
  for (const auto& v : r.values) EXPECT_GT(v.std_error, 0.0) << v.name;
}

}  // namespace
