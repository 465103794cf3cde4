// The simulator against hand-computed references: Magic Formula values, the
// PRNG's reference sequence, steady-state circle kinematics (r = u/R,
// a_y = u^2/R from the driven path), the analytic linear steady-state
// sideslip, determinism and the vehicle-file tables it reads.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Dense>

#include "host/run_estimators.hpp"
#include "host/simulator.hpp"
#include "host/vehicle_file.hpp"

namespace {

using sideslip::host::ManoeuvreKind;
using sideslip::host::ManoeuvreSpec;

sideslip::host::VehicleFile sedan() {
  return sideslip::host::load_vehicle_file(std::filesystem::path(SIDESLIP_SOURCE_DIR) /
                                           "vehicles/demo_sedan.toml");
}

// No sensor errors and no roll: the measured signals are the truth.
sideslip::host::VehicleFile ideal_sedan() {
  auto v = sedan();
  v.sensors = sideslip::host::SensorSettings{};
  for (auto* c :
       {&v.sensors.speed, &v.sensors.lateral_accel, &v.sensors.yaw_rate, &v.sensors.steering}) {
    c->cycle_s = 0.01;
  }
  v.simulation.roll_gradient_radpmps2 = 0.0;
  return v;
}

// Values computed by hand (Python math, an independent implementation) for
// B = 10, C = 1.9, E = 0.97, mu = 1, Fz = 4000 N.
TEST(MagicFormula, HandComputedValues) {
  const sideslip::host::TyreAxle a{10.0, 1.9, 0.97, 1.0};
  EXPECT_NEAR(sideslip::host::magic_formula(a, 0.01, 4000.0), 750.5870210460914, 1e-9);
  EXPECT_NEAR(sideslip::host::magic_formula(a, 0.05, 4000.0), 2942.4773502829075, 1e-9);
  EXPECT_NEAR(sideslip::host::magic_formula(a, 0.1, 4000.0), 3823.3684123365647, 1e-9);
  EXPECT_NEAR(sideslip::host::magic_formula(a, -0.2, 4000.0), -3996.7109425667663, 1e-9);
  EXPECT_EQ(sideslip::host::magic_formula(a, 0.0, 4000.0), 0.0);
  // Slope at zero is B C D; with E = 0 the peak D is reached at B a = tan(pi / (2 C)).
  const double h = 1e-7;
  EXPECT_NEAR(sideslip::host::magic_formula(a, h, 4000.0) / h, 10.0 * 1.9 * 4000.0, 1e-2);
  const sideslip::host::TyreAxle e0{10.0, 1.9, 0.0, 0.8};
  const double peak_alpha = std::tan(3.14159265358979323846 / (2.0 * 1.9)) / 10.0;
  EXPECT_NEAR(sideslip::host::magic_formula(e0, peak_alpha, 4000.0), 0.8 * 4000.0, 1e-9);
}

// xoshiro256** seeded by splitmix64(0): the state's first word is splitmix64's
// published first output, the next values from a Python transcription of
// the reference C code.
TEST(Prng, ReferenceSequence) {
  sideslip::host::Prng p(0);
  EXPECT_EQ(p.next_u64(), 11091344671253066420ULL);
  EXPECT_EQ(p.next_u64(), 13793997310169335082ULL);
  EXPECT_EQ(p.next_u64(), 1900383378846508768ULL);
}

TEST(Prng, NormalHasUnitVariance) {
  sideslip::host::Prng p(42);
  const int n = 400000;
  double s = 0;
  double s2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = p.normal();
    s += x;
    s2 += x * x;
  }
  const double mean = s / n;
  const double var = s2 / n - mean * mean;
  // 5-sigma bounds of the sample mean (1/sqrt(n)) and variance (sqrt(2/n)).
  EXPECT_LT(std::fabs(mean), 5.0 / std::sqrt(n));
  EXPECT_LT(std::fabs(var - 1.0), 5.0 * std::sqrt(2.0 / n));
}

// Circle fit (Kasa): x^2 + y^2 + D x + E y + F = 0 by least squares.
double fitted_radius(const std::vector<sideslip::host::TruthRow>& rows, std::size_t from) {
  const auto n = static_cast<Eigen::Index>(rows.size() - from);
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& r = rows[from + static_cast<std::size_t>(i)];
    a(i, 0) = r.x_m;
    a(i, 1) = r.y_m;
    a(i, 2) = 1.0;
    b(i) = -(r.x_m * r.x_m + r.y_m * r.y_m);
  }
  const Eigen::Vector3d p = a.colPivHouseholderQr().solve(b);
  return std::sqrt(p(0) * p(0) / 4.0 + p(1) * p(1) / 4.0 - p(2));
}

TEST(Simulator, SteadyStateCircleKinematics) {
  ManoeuvreSpec m;
  m.kind = ManoeuvreKind::kCircle;
  m.speed_mps = 15.0;
  m.steer_amplitude_rad = 0.04;
  m.steer_ramp_radps = 0.0;
  m.duration_s = 40.0;
  const auto d = sideslip::host::simulate(ideal_sedan(), m);
  const std::size_t from = d.truth.size() - 1500;  // last 15 s (about half of the circle)
  const double radius = fitted_radius(d.truth, from);
  const auto& last = d.truth.back();
  EXPECT_NEAR(last.u_mps, 15.0, 1e-9);
  EXPECT_NEAR(last.yaw_rate_radps, last.u_mps / radius, 0.005 * last.yaw_rate_radps);
  EXPECT_NEAR(last.lateral_accel_mps2, last.u_mps * last.u_mps / radius,
              0.005 * last.lateral_accel_mps2);
  // Sanity on the size of the circle: about (L + K u^2) / delta.
  EXPECT_GT(radius, 60.0);
  EXPECT_LT(radius, 120.0);
}

TEST(Simulator, LinearRangeSteadyStateBetaIsAnalytic) {
  const auto v = ideal_sedan();
  ManoeuvreSpec m;
  m.kind = ManoeuvreKind::kCircle;
  m.speed_mps = 20.0;
  m.steer_amplitude_rad = 0.005;
  m.steer_ramp_radps = 0.0;
  m.duration_s = 20.0;
  const auto d = sideslip::host::simulate(v, m);
  // Linear single-track at the tyres' slope at static load (Mitschke):
  // r = u delta / (L + K u^2),  beta = delta (lr - m lf u^2 / (Cr L)) / (L + K u^2).
  const double g = sideslip::host::kGravity;
  const double mass = 1500.0;
  const double lf = 1.2;
  const double lr = 1.5;
  const double l = lf + lr;
  const double cf = 8.5 * 1.9 * 1.0 * mass * g * lr / l;
  const double cr = 10.5 * 1.9 * 1.0 * mass * g * lf / l;
  const double u = 20.0;
  const double k = mass / l * (lr / cf - lf / cr);
  const double delta = 0.005;
  const double r_ss = u * delta / (l + k * u * u);
  const double beta_ss = delta * (lr - mass * lf * u * u / (cr * l)) / (l + k * u * u);
  const auto& last = d.truth.back();
  EXPECT_NEAR(last.yaw_rate_radps, r_ss, 0.01 * std::fabs(r_ss));
  EXPECT_NEAR(last.beta_rad, beta_ss, 0.01 * std::fabs(beta_ss));
  // Hand numbers for this car: r = 0.03144 rad/s, beta = -0.000856 rad.
  EXPECT_NEAR(r_ss, 0.03144, 5e-5);
  EXPECT_NEAR(beta_ss, -0.000856, 5e-6);
}

std::string folder_bytes(const std::filesystem::path& dir) {
  std::string all;
  for (const char* f :
       {"t.txt", "vx.txt", "ayCG.txt", "yawRate.txt", "delta.txt", "beta_true.txt", "truth.csv"}) {
    std::ifstream in(dir / f, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    all += ss.str();
  }
  return all;
}

TEST(Simulator, DeterministicOutputBytes) {
  const auto tmp = std::filesystem::temp_directory_path() / "sideslip_sim_det";
  std::filesystem::remove_all(tmp);
  ManoeuvreSpec m;
  m.kind = ManoeuvreKind::kSineWithDwell;
  sideslip::host::write_simulated_drive(tmp / "a", sideslip::host::simulate(sedan(), m));
  sideslip::host::write_simulated_drive(tmp / "b", sideslip::host::simulate(sedan(), m));
  const std::string a = folder_bytes(tmp / "a");
  EXPECT_GT(a.size(), 10000U);
  EXPECT_EQ(a, folder_bytes(tmp / "b"));
  std::filesystem::remove_all(tmp);
}

TEST(Simulator, SensorModelsApplyBiasQuantumAndDelay) {
  auto v = ideal_sedan();
  v.sensors.yaw_rate.bias = 0.01;
  v.sensors.yaw_rate.quantum = 0.001;
  v.sensors.steering.delay_s = 0.05;
  ManoeuvreSpec m;
  m.kind = ManoeuvreKind::kStepSteer;
  const auto d = sideslip::host::simulate(v, m);
  for (std::size_t k = 0; k < d.truth.size(); ++k) {
    const double r = d.measured.yaw_rate_radps[k];
    // Quantised to 0.001 rad/s, and within half a quantum of truth + bias.
    EXPECT_NEAR(r / 0.001, std::round(r / 0.001), 1e-6);
    EXPECT_NEAR(r, d.truth[k].yaw_rate_radps + 0.01, 0.0005 + 1e-12);
    if (k >= 5) {
      EXPECT_DOUBLE_EQ(d.measured.steering_angle_rad[k], d.truth[k - 5].steering_rad);
    }
  }
}

TEST(Simulator, EveryManoeuvreRunsWithinRange) {
  for (auto k : {ManoeuvreKind::kCircle, ManoeuvreKind::kStepSteer, ManoeuvreKind::kSineWithDwell,
                 ManoeuvreKind::kLaneChange, ManoeuvreKind::kLap}) {
    ManoeuvreSpec m;
    m.kind = k;
    const auto d = sideslip::host::simulate(sedan(), m);
    ASSERT_GT(d.truth.size(), 500U) << sideslip::host::manoeuvre_name(k);
    double peak = 0;
    for (const auto& r : d.truth) peak = std::max(peak, std::fabs(r.lateral_accel_mps2));
    EXPECT_GT(peak, 2.0) << sideslip::host::manoeuvre_name(k);
    EXPECT_LT(peak, 1.0 * sideslip::host::kGravity + 0.5) << sideslip::host::manoeuvre_name(k);
  }
}

TEST(Simulator, LaneChangeFollowsTheOffsetLane) {
  ManoeuvreSpec m;
  m.kind = ManoeuvreKind::kLaneChange;
  const auto d = sideslip::host::simulate(ideal_sedan(), m);
  // In the offset lane (x 50..65 m) the car is within 0.5 m of y = 3.5 m.
  int in_lane = 0;
  for (const auto& r : d.truth) {
    if (r.x_m > 50.0 && r.x_m < 65.0) {
      EXPECT_NEAR(r.y_m, 3.5, 0.5) << "x " << r.x_m;
      ++in_lane;
    }
  }
  EXPECT_GT(in_lane, 50);
}

TEST(Simulator, MissingTyreTableIsAnError) {
  auto v = sedan();
  v.has_tyre = false;
  ManoeuvreSpec m;
  EXPECT_THROW(sideslip::host::simulate(v, m), sideslip::host::InputError);
}

TEST(VehicleFileTables, SedanRoundTripsWithSimulatorTables) {
  const auto v = sedan();
  EXPECT_TRUE(v.has_tyre && v.has_simulation && v.has_sensors);
  EXPECT_DOUBLE_EQ(v.tyre.rear.b, 10.5);
  EXPECT_DOUBLE_EQ(v.sensors.yaw_rate.noise, 0.004);
  const std::string t = sideslip::host::to_toml(v);
  EXPECT_EQ(sideslip::host::to_toml(sideslip::host::parse_vehicle_toml(t, "rt.toml")), t);
}

void expect_error(const std::string& toml, const std::string& needle) {
  const std::string base =
      "[vehicle]\nmass_kg = 1500\nyaw_inertia_kgm2 = 2500\ncog_to_front_axle_m = 1.2\n"
      "cog_to_rear_axle_m = 1.5\ncornering_stiffness_front_npr = 1e5\n"
      "cornering_stiffness_rear_npr = 1e5\nsteering_ratio = 16\n";
  try {
    sideslip::host::parse_vehicle_toml(base + toml, "x.toml");
    ADD_FAILURE() << "accepted: " << toml;
  } catch (const sideslip::host::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(VehicleFileTables, BadKeysAreNamed) {
  expect_error("[tyre]\nfront_b = 8\n", "missing key 'tyre.front_c'");
  expect_error(
      "[tyre]\nfront_b = 8\nfront_c = 1.9\nfront_e = 0\nfront_mu = 1\nrear_b = 8\nrear_c = "
      "1.9\nrear_e = 0\nrear_mu = 1\nrear_d = 3\n",
      "x.toml:18: unknown key 'tyre.rear_d'");
  expect_error("[sensors]\nyaw_rate_noise_rads = 0.1\n",
               "x.toml:10: unknown key 'sensors.yaw_rate_noise_rads'");
  expect_error("[sensors]\nspeed_cycle_s = 0\n", "key 'sensors.speed_cycle_s' must be in");
  expect_error("[simulation]\nintegration_step_s = 0.003\n",
               "key 'simulation.integration_step_s' must be in [1e-5, 0.01] s and divide");
  expect_error("[simulation]\nseed = 1.5\n", "key 'simulation.seed' must be an integer");
  expect_error("[simulation]\nsteps = 1\n", "unknown key 'simulation.steps'");
}

// [nonlinear]: the saturating smoother's settings; each bad key named with file:line.
TEST(VehicleFileTables, NonlinearTableIsValidatedAndNamed) {
  expect_error("[nonlinear]\nstiffness_walk = 0\n",
               "x.toml:10: key 'nonlinear.stiffness_walk' must be in [1e-9, 1]");
  expect_error("[nonlinear]\ngauss_newton_iterations = 2.5\n",
               "x.toml:10: key 'nonlinear.gauss_newton_iterations' must be an integer in [1, 8]");
  expect_error("[nonlinear]\nlateral_accel_gain = 0.1\n",
               "x.toml:10: key 'nonlinear.lateral_accel_gain' must be in [0.5, 2]");
  expect_error("[nonlinear]\ntyre_mu = 0\n", "x.toml:10: key 'nonlinear.tyre_mu' must be in");
  expect_error("[nonlinear]\n\nbeta_dynamics_rad = -1\n",
               "x.toml:11: key 'nonlinear.beta_dynamics_rad'");
  expect_error("[nonlinear]\nmu = 1\n", "x.toml:10: unknown key 'nonlinear.mu'");
  expect_error("[nonlinear]\nforce_error_fraction = \"a\"\n",
               "x.toml:10: key 'nonlinear.force_error_fraction' must be a number");
}

TEST(VehicleFileTables, NonlinearDefaultsAndRoundTrip) {
  const auto v = sedan();
  const auto& n = v;
  ASSERT_TRUE(n.has_nonlinear);
  EXPECT_EQ(n.nonlinear.lateral_accel_gain, 1.07);
  EXPECT_FALSE(n.nonlinear.tyre_mu.has_value());
  // Keys it does not set keep [factor_noise]'s values.
  EXPECT_EQ(n.nonlinear.noise.initial_prior, n.estimator.noise.initial_prior);
  EXPECT_EQ(n.nonlinear.noise.beta_dynamics_rad, 0.0002);
  EXPECT_NE(n.estimator.noise.beta_dynamics_rad, 0.0002);  // the linear one is untouched
  const std::string t = sideslip::host::to_toml(n);
  const auto again = sideslip::host::parse_vehicle_toml(t, "rt.toml");
  EXPECT_EQ(sideslip::host::to_toml(again), t);
  EXPECT_EQ(again.nonlinear.stiffness_walk, 1e-5);
  const auto ferrari = sideslip::host::load_vehicle_file(
      std::filesystem::path(SIDESLIP_SOURCE_DIR) / "vehicles/ferrari_250lm_nonlinear.toml");
  ASSERT_TRUE(ferrari.nonlinear.tyre_mu.has_value());
  EXPECT_EQ(*ferrari.nonlinear.tyre_mu, 1.2);
  EXPECT_EQ(ferrari.nonlinear.noise.lateral_accel_mps2, ferrari.estimator.noise.lateral_accel_mps2);
}

// [monitor]: the model band a file states (absent: the core's defaults), validated and named
// with file:line, round trip exact; the estimators use it unless an option sets the band.
TEST(VehicleFileTables, MonitorBandIsValidatedNamedRoundTripsAndUsed) {
  expect_error("[monitor]\nmodel_sigma_base_rad = -1\n",
               "x.toml:10: key 'monitor.model_sigma_base_rad' must be in [0, 1.5]");
  expect_error("[monitor]\n\nmodel_sigma_rear_slip_fraction = 11\n",
               "x.toml:11: key 'monitor.model_sigma_rear_slip_fraction' must be in [0, 10]");
  expect_error("[monitor]\nnis_z = 3\n", "x.toml:10: unknown key 'monitor.nis_z'");
  const std::string base =
      "[vehicle]\nmass_kg = 1500\nyaw_inertia_kgm2 = 2500\ncog_to_front_axle_m = 1.2\n"
      "cog_to_rear_axle_m = 1.5\ncornering_stiffness_front_npr = 1e5\n"
      "cornering_stiffness_rear_npr = 1e5\nsteering_ratio = 16\n";
  const auto none = sideslip::host::parse_vehicle_toml(base, "x.toml");
  EXPECT_FALSE(none.has_model_band);
  EXPECT_EQ(none.model_band.base_rad, 0.002);
  EXPECT_EQ(none.model_band.rear_slip_fraction, 0.3);
  EXPECT_EQ(sideslip::host::to_toml(none).find("[monitor]"), std::string::npos);
  const auto v = sideslip::host::parse_vehicle_toml(
      base + "[monitor]\nmodel_sigma_rear_slip_fraction = 0.25\n", "x.toml");
  ASSERT_TRUE(v.has_model_band);
  EXPECT_EQ(v.model_band.base_rad, 0.002);
  EXPECT_EQ(v.model_band.rear_slip_fraction, 0.25);
  const std::string t = sideslip::host::to_toml(v);
  EXPECT_EQ(sideslip::host::to_toml(sideslip::host::parse_vehicle_toml(t, "rt.toml")), t);
  // Used: a file stating the band gives the sigma of the options stating it, and options win.
  const auto d = sideslip::host::simulate(sedan(), ManoeuvreSpec{}).measured;
  const auto samples = d.samples<double>();
  auto file_default = sedan();
  file_default.has_model_band = false;  // the core's defaults (the sedan file states 0 0)
  auto file_quarter = file_default;
  file_quarter.has_model_band = true;
  file_quarter.model_band.base_rad = 0.002;
  file_quarter.model_band.rear_slip_fraction = 0.25;
  sideslip::host::RunOptions by_option;
  by_option.model_sigma_rear_slip_fraction = 0.25;
  const auto a = sideslip::host::run_estimator(file_quarter, samples, sideslip::host::RunOptions{});
  const auto b = sideslip::host::run_estimator(file_default, samples, by_option);
  const auto c = sideslip::host::run_estimator(file_default, samples, sideslip::host::RunOptions{});
  sideslip::host::RunOptions override_file;
  override_file.model_sigma_rear_slip_fraction = 0.3;
  const auto e = sideslip::host::run_estimator(file_quarter, samples, override_file);
  ASSERT_EQ(a.size(), c.size());
  std::size_t differ = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].beta_sigma_rad, b[k].beta_sigma_rad) << k;
    EXPECT_EQ(e[k].beta_sigma_rad, c[k].beta_sigma_rad) << k;
    EXPECT_EQ(a[k].beta_rad, c[k].beta_rad) << k;
    differ += a[k].beta_sigma_rad != c[k].beta_sigma_rad ? 1U : 0U;
  }
  EXPECT_GT(differ, a.size() / 2);
}

// [monitor] road_mu: the believed road friction (absent: the friction gate off), validated and
// named with file:line, round trip exact; it arms the gate as --road-mu does (the option wins),
// moves status and sigma only, and the blend (its own gate) ignores it.
TEST(VehicleFileTables, MonitorRoadMuIsValidatedNamedRoundTripsAndUsed) {
  expect_error("[monitor]\nroad_mu = 0\n", "x.toml:10: key 'monitor.road_mu' must be in [0.05, 3]");
  expect_error("[monitor]\n\nroad_mu = 3.5\n",
               "x.toml:11: key 'monitor.road_mu' must be in [0.05, 3]");
  const std::string base =
      "[vehicle]\nmass_kg = 1500\nyaw_inertia_kgm2 = 2500\ncog_to_front_axle_m = 1.2\n"
      "cog_to_rear_axle_m = 1.5\ncornering_stiffness_front_npr = 1e5\n"
      "cornering_stiffness_rear_npr = 1e5\nsteering_ratio = 16\n";
  EXPECT_FALSE(sideslip::host::parse_vehicle_toml(base, "x.toml").road_mu.has_value());
  const auto v = sideslip::host::parse_vehicle_toml(base + "[monitor]\nroad_mu = 0.8\n", "x.toml");
  ASSERT_TRUE(v.road_mu.has_value());
  EXPECT_EQ(*v.road_mu, 0.8);
  EXPECT_EQ(v.model_band.rear_slip_fraction, 0.3);  // the band keeps the core's defaults
  const std::string t = sideslip::host::to_toml(v);
  EXPECT_EQ(sideslip::host::to_toml(sideslip::host::parse_vehicle_toml(t, "rt.toml")), t);
  // Used: on the sedan's drive a believed mu of 0.3 puts much of it over 0.7 mu g.
  const auto d = sideslip::host::simulate(sedan(), ManoeuvreSpec{}).measured;
  const auto samples = d.samples<double>();
  auto plain = sedan();
  auto with_mu = plain;
  with_mu.has_model_band = true;
  with_mu.road_mu = 0.3;
  sideslip::host::RunOptions by_option;
  by_option.road_mu = 0.3;
  sideslip::host::RunOptions option_wins;
  option_wins.road_mu = 2.5;  // over any a_y of the drive: nothing flagged by the gate
  const auto a = sideslip::host::run_estimator(with_mu, samples, sideslip::host::RunOptions{});
  const auto b = sideslip::host::run_estimator(plain, samples, by_option);
  const auto c = sideslip::host::run_estimator(plain, samples, sideslip::host::RunOptions{});
  const auto e = sideslip::host::run_estimator(with_mu, samples, option_wins);
  ASSERT_EQ(a.size(), c.size());
  std::size_t flagged = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].status, b[k].status) << k;
    EXPECT_EQ(a[k].beta_sigma_rad, b[k].beta_sigma_rad) << k;
    EXPECT_EQ(a[k].beta_rad, c[k].beta_rad) << k;
    EXPECT_EQ(e[k].status, c[k].status) << k;
    const bool mismatch = (a[k].status & sideslip::core::kStatusModelMismatch) != 0U;
    const bool before = (c[k].status & sideslip::core::kStatusModelMismatch) != 0U;
    if (mismatch && !before) {
      ++flagged;
      EXPECT_GE(a[k].beta_sigma_rad, 0.035) << k;
    }
  }
  EXPECT_GT(flagged, a.size() / 10);
  // Batch (its monitor runs after the solve) takes the file's mu too.
  sideslip::host::RunOptions batch;
  batch.kind = sideslip::host::EstimatorKind::kBatch;
  const auto xa = sideslip::host::run_estimator(with_mu, samples, batch);
  const auto xc = sideslip::host::run_estimator(plain, samples, batch);
  std::size_t batch_flagged = 0;
  for (std::size_t k = 0; k < xa.size(); ++k) {
    EXPECT_EQ(xa[k].beta_rad, xc[k].beta_rad) << k;
    batch_flagged += (xa[k].status & ~xc[k].status & sideslip::core::kStatusModelMismatch) != 0U;
  }
  EXPECT_GT(batch_flagged, xa.size() / 10);
  // The a_y-offset smoother too: the file's mu and band reach it as the options do, and
  // --no-monitor runs it plain (the same beta, no mismatch bit).
  sideslip::host::RunOptions offset;
  offset.ay_offset = true;
  auto with_mu_band = with_mu;
  with_mu_band.model_band.rear_slip_fraction = 0.25;
  sideslip::host::RunOptions offset_by_option = offset;
  offset_by_option.road_mu = 0.3;
  offset_by_option.model_sigma_base_rad = with_mu_band.model_band.base_rad;
  offset_by_option.model_sigma_rear_slip_fraction = 0.25;
  sideslip::host::RunOptions offset_plain = offset;
  offset_plain.consistency_monitor = false;
  const auto oa = sideslip::host::run_estimator(with_mu_band, samples, offset);
  const auto ob = sideslip::host::run_estimator(plain, samples, offset_by_option);
  const auto oc = sideslip::host::run_estimator(plain, samples, offset);
  const auto op = sideslip::host::run_estimator(with_mu_band, samples, offset_plain);
  std::size_t offset_flagged = 0;
  for (std::size_t k = 0; k < oa.size(); ++k) {
    EXPECT_EQ(oa[k].status, ob[k].status) << k;
    EXPECT_EQ(oa[k].beta_sigma_rad, ob[k].beta_sigma_rad) << k;
    EXPECT_EQ(oa[k].beta_rad, oc[k].beta_rad) << k;
    EXPECT_EQ(op[k].beta_rad, oc[k].beta_rad) << k;
    EXPECT_EQ(op[k].status & sideslip::core::kStatusModelMismatch, 0U) << k;
    offset_flagged += (oa[k].status & ~oc[k].status & sideslip::core::kStatusModelMismatch) != 0U;
  }
  EXPECT_GT(offset_flagged, oa.size() / 10);
  // The ECU application's monitor settings (sideslip-ecu, estimate --log) take it from the file,
  // with or without a model band in the file; a file built without [monitor] writes one for it.
  auto no_band = plain;
  no_band.has_model_band = false;
  no_band.road_mu = 0.4;
  sideslip::core::ConsistencyMonitorConfig<float> ecu_monitor{};
  sideslip::host::apply_file_model_band(no_band, &ecu_monitor);
  EXPECT_EQ(ecu_monitor.friction_mu, 0.4F);
  const auto reread =
      sideslip::host::parse_vehicle_toml(sideslip::host::to_toml(no_band), "rt.toml");
  ASSERT_TRUE(reread.road_mu.has_value());
  EXPECT_EQ(*reread.road_mu, 0.4);
  // ... with the band such a file runs with (the defaults), not the sedan's stored 0 0.
  EXPECT_EQ(reread.model_band.base_rad, sideslip::host::ModelBand{}.base_rad);
  EXPECT_EQ(reread.model_band.rear_slip_fraction, sideslip::host::ModelBand{}.rear_slip_fraction);
  // The blend keeps its own gate: the file's road_mu does not change it.
  sideslip::host::RunOptions blend;
  blend.kind = sideslip::host::EstimatorKind::kBlend;
  blend.saturating.tyre_mu = 1.0;
  const auto ba = sideslip::host::run_estimator(with_mu, samples, blend);
  const auto bc = sideslip::host::run_estimator(plain, samples, blend);
  for (std::size_t k = 0; k < ba.size(); ++k) {
    EXPECT_EQ(ba[k].status, bc[k].status) << k;
    EXPECT_EQ(ba[k].beta_sigma_rad, bc[k].beta_sigma_rad) << k;
  }
}

// [blend]: the blend's weight w0 and sigma power (absent: core::BlendConfig's 0.8 and 0),
// validated and named with file:line, round trip exact; the blend uses them unless
// --blend-linear-weight / --blend-sigma-power set them.
TEST(VehicleFileTables, BlendWeightIsValidatedNamedRoundTripsAndUsed) {
  expect_error("[blend]\nlinear_weight = 1.5\n",
               "x.toml:10: key 'blend.linear_weight' must be finite and within [0, 1]");
  expect_error("[blend]\n\nlinear_weight = -0.1\n",
               "x.toml:11: key 'blend.linear_weight' must be finite and within [0, 1]");
  expect_error("[blend]\nweight = 0.5\n", "x.toml:10: unknown key 'blend.weight'");
  expect_error("[blend]\nsigma_power = 1.5\n",
               "x.toml:10: key 'blend.sigma_power' must be 0, 1, 2 or 3");
  expect_error("[blend]\nlinear_weight = 0.5\nsigma_power = 4\n",
               "x.toml:11: key 'blend.sigma_power' must be 0, 1, 2 or 3");
  expect_error("[blend]\nsigma_power = -1\n",
               "x.toml:10: key 'blend.sigma_power' must be 0, 1, 2 or 3");
  const std::string base =
      "[vehicle]\nmass_kg = 1500\nyaw_inertia_kgm2 = 2500\ncog_to_front_axle_m = 1.2\n"
      "cog_to_rear_axle_m = 1.5\ncornering_stiffness_front_npr = 1e5\n"
      "cornering_stiffness_rear_npr = 1e5\nsteering_ratio = 16\n";
  const auto none = sideslip::host::parse_vehicle_toml(base, "x.toml");
  EXPECT_FALSE(none.has_blend);
  EXPECT_EQ(none.blend_linear_weight, 0.8);
  EXPECT_EQ(none.blend_sigma_power, 0);
  EXPECT_EQ(sideslip::host::to_toml(none).find("[blend]"), std::string::npos);
  const auto v =
      sideslip::host::parse_vehicle_toml(base + "[blend]\nlinear_weight = 0.25\n", "x.toml");
  ASSERT_TRUE(v.has_blend);
  EXPECT_EQ(v.blend_linear_weight, 0.25);
  EXPECT_EQ(v.blend_sigma_power, 0);
  const auto powered =
      sideslip::host::parse_vehicle_toml(base + "[blend]\nsigma_power = 2\n", "x.toml");
  EXPECT_EQ(powered.blend_sigma_power, 2);
  EXPECT_EQ(powered.blend_linear_weight, 0.8);
  const std::string tf = sideslip::host::to_toml(powered);
  EXPECT_NE(tf.find("sigma_power = 2\n"), std::string::npos);
  EXPECT_EQ(sideslip::host::parse_vehicle_toml(tf, "rt.toml").blend_sigma_power, 2);
  const std::string t = sideslip::host::to_toml(v);
  EXPECT_EQ(sideslip::host::to_toml(sideslip::host::parse_vehicle_toml(t, "rt.toml")), t);
  // Used: the file's weight gives the rows of the option stating it; the option wins.
  const auto d = sideslip::host::simulate(sedan(), ManoeuvreSpec{}).measured;
  const auto samples = d.samples<double>();
  auto file_default = sedan();
  file_default.has_blend = false;
  auto file_quarter = file_default;
  file_quarter.has_blend = true;
  file_quarter.blend_linear_weight = 0.25;
  sideslip::host::RunOptions blend;
  blend.kind = sideslip::host::EstimatorKind::kBlend;
  blend.saturating.tyre_mu = 1.0;
  sideslip::host::RunOptions by_option = blend;
  by_option.blend_linear_weight = 0.25;
  sideslip::host::RunOptions override_file = blend;
  override_file.blend_linear_weight = 0.8;
  const auto a = sideslip::host::run_estimator(file_quarter, samples, blend);
  const auto b = sideslip::host::run_estimator(file_default, samples, by_option);
  const auto c = sideslip::host::run_estimator(file_default, samples, blend);
  const auto e = sideslip::host::run_estimator(file_quarter, samples, override_file);
  // The sigma power likewise: the file's 2 is the option's 2, and the option wins over it.
  auto file_fixed = file_default;
  file_fixed.has_blend = true;
  file_fixed.blend_sigma_power = 2;
  sideslip::host::RunOptions fixed_by_option = blend;
  fixed_by_option.blend_sigma_power = 2;
  sideslip::host::RunOptions power_over_file = blend;
  power_over_file.blend_sigma_power = 0;
  const auto f = sideslip::host::run_estimator(file_fixed, samples, blend);
  const auto g = sideslip::host::run_estimator(file_default, samples, fixed_by_option);
  const auto h = sideslip::host::run_estimator(file_fixed, samples, power_over_file);
  ASSERT_EQ(a.size(), c.size());
  std::size_t differ = 0;
  std::size_t differ_power = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].beta_rad, b[k].beta_rad) << k;
    EXPECT_EQ(e[k].beta_rad, c[k].beta_rad) << k;
    EXPECT_EQ(f[k].beta_rad, g[k].beta_rad) << k;
    EXPECT_EQ(h[k].beta_rad, c[k].beta_rad) << k;
    differ += a[k].beta_rad != c[k].beta_rad ? 1U : 0U;
    differ_power += f[k].beta_rad != c[k].beta_rad ? 1U : 0U;
  }
  EXPECT_GT(differ, a.size() / 2);
  EXPECT_GT(differ_power, a.size() / 2);
}

// [ay_offset]: the 3-state smoother's settings (defaults = core::OffsetNoise's), validated and
// named with file:line, round trip exact.
TEST(VehicleFileTables, AyOffsetTableIsValidatedNamedAndRoundTrips) {
  expect_error("[ay_offset]\noffset_walk_mps2 = 0\n",
               "x.toml:10: key 'ay_offset.offset_walk_mps2' must be in [1e-9, 10]");
  expect_error("[ay_offset]\n\noffset_initial_mps2 = 1000\n",
               "x.toml:11: key 'ay_offset.offset_initial_mps2' must be in [1e-6, 100]");
  expect_error("[ay_offset]\nwalk = 1\n", "x.toml:10: unknown key 'ay_offset.walk'");
  expect_error("[ay_offset]\noffset_walk_mps2 = \"a\"\n",
               "x.toml:10: key 'ay_offset.offset_walk_mps2' must be a number");
  const std::string base =
      "[vehicle]\nmass_kg = 1500\nyaw_inertia_kgm2 = 2500\ncog_to_front_axle_m = 1.2\n"
      "cog_to_rear_axle_m = 1.5\ncornering_stiffness_front_npr = 1e5\n"
      "cornering_stiffness_rear_npr = 1e5\nsteering_ratio = 16\n";
  const auto none = sideslip::host::parse_vehicle_toml(base, "x.toml");
  EXPECT_FALSE(none.has_ay_offset);
  EXPECT_EQ(none.ay_offset.offset_walk_mps2,
            sideslip::core::OffsetNoise<double>{}.offset_walk_mps2);
  EXPECT_EQ(none.ay_offset.offset_initial_mps2, 1.0);
  const auto v =
      sideslip::host::parse_vehicle_toml(base + "[ay_offset]\noffset_walk_mps2 = 0.02\n", "x.toml");
  ASSERT_TRUE(v.has_ay_offset);
  EXPECT_EQ(v.ay_offset.offset_walk_mps2, 0.02);
  EXPECT_EQ(v.ay_offset.offset_initial_mps2, 1.0);
  const std::string t = sideslip::host::to_toml(v);
  const auto again = sideslip::host::parse_vehicle_toml(t, "rt.toml");
  EXPECT_EQ(sideslip::host::to_toml(again), t);
  EXPECT_EQ(again.ay_offset.offset_walk_mps2, 0.02);
}

// estimate --ay-offset runs the 3-state smoother with the file's [ay_offset]; --ay-offset-walk
// overrides its walk; other estimators refuse both.
TEST(VehicleFileTables, AyOffsetSettingsReachTheOffsetSmoother) {
  ManoeuvreSpec m;
  m.kind = ManoeuvreKind::kCircle;
  m.speed_mps = 15.0;
  m.steer_amplitude_rad = 0.04;
  m.duration_s = 10.0;
  auto v = ideal_sedan();
  const auto d = sideslip::host::simulate(v, m);
  const auto samples = d.measured.samples<double>();
  v.has_ay_offset = true;
  v.ay_offset.offset_walk_mps2 = 0.02;
  v.ay_offset.offset_initial_mps2 = 0.5;
  auto other_walk = v;  // the option must win over this file's walk
  other_walk.ay_offset.offset_walk_mps2 = 0.005;
  sideslip::host::RunOptions from_file;
  from_file.prior_mode = sideslip::core::PriorMode::kMarginal;
  from_file.ay_offset = true;
  sideslip::host::RunOptions by_option = from_file;
  by_option.ay_offset = false;
  by_option.offset_walk_mps2 = 0.02;
  sideslip::host::RunOptions plain = by_option;
  plain.offset_walk_mps2.reset();
  const auto a = sideslip::host::run_estimator(v, samples, from_file);
  const auto b = sideslip::host::run_estimator(other_walk, samples, by_option);
  const auto c = sideslip::host::run_estimator(v, samples, plain);
  const auto f = sideslip::host::run_estimator(other_walk, samples, from_file);
  auto other = v;
  other.ay_offset.offset_initial_mps2 = 1.0;  // the prior's sigma is read from the file too
  const auto e = sideslip::host::run_estimator(other, samples, from_file);
  ASSERT_EQ(a.size(), samples.size());
  std::size_t differs_from_plain = 0;
  std::size_t differs_by_prior = 0;
  std::size_t differs_by_walk = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].beta_rad, b[k].beta_rad) << k;
    ASSERT_EQ(a[k].beta_sigma_rad, b[k].beta_sigma_rad) << k;
    differs_from_plain += a[k].beta_rad != c[k].beta_rad ? 1U : 0U;
    differs_by_prior += a[k].beta_rad != e[k].beta_rad ? 1U : 0U;
    differs_by_walk += a[k].beta_rad != f[k].beta_rad ? 1U : 0U;
  }
  EXPECT_GT(differs_from_plain, a.size() / 2);
  EXPECT_GT(differs_by_prior, 0U);
  EXPECT_GT(differs_by_walk, a.size() / 2);  // the file's walk is read too
  sideslip::host::RunOptions kf = from_file;
  kf.kind = sideslip::host::EstimatorKind::kKalman;
  EXPECT_THROW(sideslip::host::run_estimator(v, samples, kf), sideslip::host::InputError);
}

}  // namespace
