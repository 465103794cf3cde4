// Calibration (output error) recovers the simulator's stiffness; the
// calibrated Stanford file and its checked-in table; the simulated-drive table.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "golden_table.hpp"
#include "host/calibration.hpp"
#include "host/dataset.hpp"
#include "host/metrics.hpp"
#include "host/run_estimators.hpp"
#include "host/simulator.hpp"
#include "host/vehicle_file.hpp"
#include "sim_test_support.hpp"
#include "test_support.hpp"

namespace {

using sideslip::host::EstimatorKind;
using sideslip::host::RunOptions;

std::filesystem::path source(const char* rel) {
  return sideslip::test::source_path(rel);
}

using sideslip::test::linear_sedan;

TEST(Calibration, RecoversSimulatedStiffnessAndInertia) {
  const auto truth = linear_sedan();
  // Sine with dwell at constant speed, 0.02 rad: a_y up to about 2.5 m/s^2.
  // (On the lap, a_x up to 2.3 m/s^2 moves +-7 % of the front axle load and
  // with it the stiffness; the linear model has no load transfer.)
  sideslip::host::ManoeuvreSpec m;
  m.kind = sideslip::host::ManoeuvreKind::kSineWithDwell;
  m.steer_amplitude_rad = 0.02;
  const auto drive = sideslip::host::simulate(truth, m);
  auto start = truth;
  start.estimator.vehicle.cornering_stiffness_front_npr *= 0.7;
  start.estimator.vehicle.cornering_stiffness_rear_npr *= 1.4;
  const double cf = truth.estimator.vehicle.cornering_stiffness_front_npr;
  const double cr = truth.estimator.vehicle.cornering_stiffness_rear_npr;
  const std::size_t n = drive.measured.size();
  const auto f = sideslip::host::fit_cornering_stiffness(start, drive.measured, 0, n, false, false);
  // Tolerance 3 % (measured: 0.4 %, 0.1 %): the estimator's model is forward
  // Euler at 10 ms, the simulator RK4 at 1 ms with cos(delta), atan slip
  // angles, the tyre's residual curvature and the sensor errors.
  EXPECT_NEAR(f.cf_npr, cf, 0.03 * cf);
  EXPECT_NEAR(f.cr_npr, cr, 0.03 * cr);
  start.estimator.vehicle.yaw_inertia_kgm2 *= 1.3;
  const auto g = sideslip::host::fit_cornering_stiffness(start, drive.measured, 0, n, false, true);
  EXPECT_NEAR(g.cf_npr, cf, 0.03 * cf);  // measured 1.1 %, 1.7 %, J_z 2.7 %
  EXPECT_NEAR(g.cr_npr, cr, 0.03 * cr);
  EXPECT_NEAR(g.yaw_inertia_kgm2, 2500.0, 0.05 * 2500.0);
  RecordProperty("cf_ratio", std::to_string(f.cf_npr / cf));
  RecordProperty("cr_ratio", std::to_string(f.cr_npr / cr));
}

std::map<std::string, RunOptions> standard_runs() {
  std::map<std::string, RunOptions> r;
  RunOptions kf;
  kf.kind = EstimatorKind::kKalman;
  r["kf"] = kf;
  r["fgls_paper_lag4"] = RunOptions{};
  RunOptions m0;
  m0.prior_mode = sideslip::core::PriorMode::kMarginal;
  m0.lag = 0;
  r["fgls_marginal_lag0"] = m0;
  for (std::size_t lag = 1; lag <= 4; ++lag) {
    RunOptions ml = m0;
    ml.lag = lag;
    r["fgls_marginal_lag" + std::to_string(lag)] = ml;
  }
  RunOptions batch;
  batch.kind = EstimatorKind::kBatch;
  r["batch"] = batch;
  // 3-state smoother, a_y offset random walk 1e-4 m/s^2 per sample (chosen on the first half).
  RunOptions o0 = m0;
  o0.offset_walk_mps2 = 1e-4;
  r["fgls_offset_lag0"] = o0;
  o0.lag = 4;
  r["fgls_offset_lag4"] = o0;
  return r;
}

// Rows "name,first,second,whole" after a header.
constexpr const char* kHalvesHeader = "estimator,first_half_deg,second_half_deg,whole_deg";

// beta RMSE over the first half, the second (held-out) half and the whole drive.
std::vector<double> halves(const sideslip::host::Scores& s) {
  return {s.beta_rmse_deg[0], s.beta_rmse_deg[1], s.beta_rmse_deg[2]};
}

TEST(StanfordCalibrated, CalibrateOnFirstHalfReproducesTheShippedFile) {
  SIDESLIP_REQUIRE_STANFORD();
  const auto data = sideslip::host::load_dataset(sideslip::test::stanford_dir());
  const auto authors = sideslip::host::load_vehicle_file(source("vehicles/ferrari_250lm.toml"));
  const auto shipped =
      sideslip::host::load_vehicle_file(source("vehicles/ferrari_250lm_calibrated.toml"));
  // The second half is cut off before fitting: it cannot influence the result.
  sideslip::host::Dataset first = data;
  const std::size_t half = data.size() / 2;
  for (auto* col : {&first.t_s, &first.speed_mps, &first.lateral_accel_mps2, &first.yaw_rate_radps,
                    &first.steering_angle_rad, &first.beta_true_rad}) {
    col->resize(half);
  }
  first.beta_true_rad.clear();
  const auto f = sideslip::host::fit_cornering_stiffness(authors, first, 0, half, false, true);
  const auto& sv = shipped.estimator.vehicle;
  EXPECT_NEAR(f.cf_npr, sv.cornering_stiffness_front_npr, 1e-3 * sv.cornering_stiffness_front_npr);
  EXPECT_NEAR(f.cr_npr, sv.cornering_stiffness_rear_npr, 1e-3 * sv.cornering_stiffness_rear_npr);
  EXPECT_NEAR(f.yaw_inertia_kgm2, sv.yaw_inertia_kgm2, 1e-3 * sv.yaw_inertia_kgm2);
}

TEST(StanfordCalibrated, MatchesCheckedInExpectedTableAndTargets) {
  SIDESLIP_REQUIRE_STANFORD();
  const auto data = sideslip::host::load_dataset(sideslip::test::stanford_dir());
  const auto v =
      sideslip::host::load_vehicle_file(source("vehicles/ferrari_250lm_calibrated.toml"));
  auto runs = standard_runs();
  std::map<std::string, sideslip::host::Scores> got;
  sideslip::test::GoldenTable table("tests/sim/expected/stanford_calibrated_rmse.csv",
                                    kHalvesHeader);
  for (const auto& name : table.keys()) {
    ASSERT_TRUE(runs.count(name)) << name;
    const auto rows = sideslip::host::run_estimator(v, data.samples<double>(), runs[name]);
    got[name] = sideslip::host::score(name, rows, data.beta_true_rad, data.yaw_rate_radps);
    table.check(name, halves(got[name]));
  }
  EXPECT_EQ(table.keys().size(), 10U);
  // The targets on the held-out half: <= 0.50 deg at lag 0 and
  // <= 0.45 deg with a lag of at most 4 samples (lag 1 here).
  EXPECT_LE(got["fgls_marginal_lag0"].beta_rmse_deg[1], 0.50);
  EXPECT_LE(got["fgls_marginal_lag1"].beta_rmse_deg[1], 0.45);
}

// Every estimator on the five simulated manoeuvres of the demo sedan (whole drive).
TEST(SimulatedDrives, MatchCheckedInExpectedTable) {
  const auto v = sideslip::host::load_vehicle_file(source("vehicles/demo_sedan.toml"));
  auto runs = standard_runs();
  std::map<std::string, sideslip::host::Dataset> drives;
  sideslip::test::GoldenTable table("tests/sim/expected/sim_rmse.csv",
                                    "manoeuvre:estimator,whole_deg");
  for (const auto& key : table.keys()) {
    const std::string manoeuvre = key.substr(0, key.find(':'));
    const std::string est = key.substr(key.find(':') + 1);
    if (!drives.count(manoeuvre)) {
      sideslip::host::ManoeuvreSpec m;
      m.kind = sideslip::host::parse_manoeuvre(manoeuvre);
      drives[manoeuvre] = sideslip::host::simulate(v, m).measured;
    }
    const auto& d = drives[manoeuvre];
    ASSERT_TRUE(runs.count(est)) << est;
    const auto rows = sideslip::host::run_estimator(v, d.samples<double>(), runs[est]);
    const auto s = sideslip::host::score(est, rows, d.beta_true_rad, d.yaw_rate_radps);
    table.check(key, {s.beta_rmse_deg[2]});
  }
  EXPECT_EQ(table.keys().size(), 25U);
}

}  // namespace

namespace {

// vehicles/ferrari_250lm_tuned.toml: the calibrated file with its factor
// noise tuned by `sideslip tune --lag 4` on the first half only.
TEST(StanfordTuned, MatchesCheckedInExpectedTableAndTargets) {
  SIDESLIP_REQUIRE_STANFORD();
  const auto data = sideslip::host::load_dataset(sideslip::test::stanford_dir());
  const auto v = sideslip::host::load_vehicle_file(source("vehicles/ferrari_250lm_tuned.toml"));
  auto runs = standard_runs();
  std::map<std::string, sideslip::host::Scores> got;
  sideslip::test::GoldenTable table("tests/sim/expected/stanford_tuned_rmse.csv", kHalvesHeader);
  for (const auto& name : table.keys()) {
    ASSERT_TRUE(runs.count(name)) << name;
    const auto rows = sideslip::host::run_estimator(v, data.samples<double>(), runs[name]);
    got[name] = sideslip::host::score(name, rows, data.beta_true_rad, data.yaw_rate_radps);
    table.check(name, halves(got[name]));
  }
  EXPECT_EQ(table.keys().size(), 5U);
  EXPECT_LE(got["fgls_marginal_lag0"].beta_rmse_deg[1], 0.50);
  EXPECT_LE(got["fgls_marginal_lag4"].beta_rmse_deg[1], 0.45);
}

}  // namespace
