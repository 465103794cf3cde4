// The saturating-tyre smoother on the five scored (seed 1) demo-sedan drives
// with the settings chosen on the seed-2 training drives (vehicles/demo_sedan.toml
// [nonlinear]): the checked-in table tests/sim/expected/sim_saturating.csv
// (scripts/regen-saturating-expected),
// the issue's targets for the kept estimator (`nonlinear`, lag 0): beats the
// Kalman filter and the linear factor graph on beta RMSE in every manoeuvre,
// and its 2-sigma band holds 90-98 % of the samples in every manoeuvre.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "golden_table.hpp"
#include "host/metrics.hpp"
#include "host/run_estimators.hpp"
#include "host/saturating_settings.hpp"
#include "host/simulator.hpp"
#include "host/vehicle_file.hpp"
#include "test_support.hpp"

namespace {

using sideslip::host::EstimatorKind;
using sideslip::host::RunOptions;

// The saturating smoother's settings are the vehicle file's [nonlinear] table (chosen on the
// seed-2 training drives): the test reads them, as the CLI does.
sideslip::host::VehicleFile demo_sedan() {
  return sideslip::host::load_vehicle_file(std::filesystem::path(SIDESLIP_SOURCE_DIR) /
                                           "vehicles/demo_sedan.toml");
}

double within_2sigma_pct(const std::vector<sideslip::host::EstimateRow>& rows,
                         const std::vector<double>& truth) {
  std::size_t n = 0;
  std::size_t in = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (!(rows[k].beta_sigma_rad > 0.0)) continue;
    ++n;
    if (std::fabs(rows[k].beta_rad - truth[k]) <= 2.0 * rows[k].beta_sigma_rad) ++in;
  }
  return n > 0 ? 100.0 * static_cast<double>(in) / static_cast<double>(n) : 0.0;
}

TEST(SaturatingSimulated, MatchesCheckedInTableAndTheIssueTargets) {
  const auto authors = demo_sedan();
  // The file is the simulator's own car and states no model band ([monitor] 0 0: its parameters
  // are exact), so this table and its 90-98 % target are of the model's own sigma; the band is
  // judged on the zoo's cars (docs/zoo.md).
  ASSERT_TRUE(authors.has_model_band);
  ASSERT_EQ(authors.model_band.rear_slip_fraction, 0.0);
  const auto tuned = sideslip::host::saturating_vehicle(authors);  // [nonlinear] factor noise
  std::map<std::string, RunOptions> runs;
  RunOptions kf;
  kf.kind = EstimatorKind::kKalman;
  runs["kf"] = kf;
  for (const bool adapt : {false, true}) {
    for (const std::size_t lag : {std::size_t{0}, std::size_t{4}}) {
      runs[std::string(adapt ? "adaptive" : "nonlinear") + "_lag" + std::to_string(lag)] =
          sideslip::host::saturating_run(authors, adapt, lag);
    }
  }
  sideslip::test::GoldenTable table("tests/sim/expected/sim_saturating.csv",
                                    "manoeuvre:estimator,whole_deg,within_2sigma_pct");
  std::map<std::string, sideslip::host::Dataset> drives;
  std::map<std::string, double> rmse;
  for (const auto& key : table.keys()) {
    const std::string m = key.substr(0, key.find(':'));
    const std::string est = key.substr(key.find(':') + 1);
    if (!drives.count(m)) {
      sideslip::host::ManoeuvreSpec spec;
      spec.kind = sideslip::host::parse_manoeuvre(m);
      drives[m] = sideslip::host::simulate(authors, spec).measured;
    }
    const auto& d = drives[m];
    ASSERT_TRUE(runs.count(est)) << est;
    const auto rows = sideslip::host::run_estimator(tuned, d.samples<double>(), runs[est]);
    const auto s = sideslip::host::score(est, rows, d.beta_true_rad, d.yaw_rate_radps);
    rmse[key] = s.beta_rmse_deg[2];
    // The coverage is a count of samples (deterministic too); the KF row has none.
    const double cov = est == "kf" ? std::nan("") : within_2sigma_pct(rows, d.beta_true_rad);
    table.check(key, {s.beta_rmse_deg[2], cov});
    if (est == "nonlinear_lag0") {
      EXPECT_GE(cov, 90.0) << m;
      EXPECT_LE(cov, 98.0) << m;
    }
  }
  EXPECT_EQ(table.keys().size(), 25U);
  for (const auto& [m, d] : drives) {
    // The linear factor graph (authors' sigma set, `marginal` lag 0).
    RunOptions lin;
    lin.prior_mode = sideslip::core::PriorMode::kMarginal;
    lin.lag = 0;
    const auto rows = sideslip::host::run_estimator(authors, d.samples<double>(), lin);
    const double linear =
        sideslip::host::score("lin", rows, d.beta_true_rad, d.yaw_rate_radps).beta_rmse_deg[2];
    EXPECT_LT(rmse[m + ":nonlinear_lag0"], rmse[m + ":kf"]) << m;
    EXPECT_LT(rmse[m + ":nonlinear_lag0"], linear) << m;
  }
}

// Stanford 250 LM, vehicles/ferrari_250lm_nonlinear.toml, mu 1.2 and the
// adaptive settings chosen on the first half (the file's [nonlinear] table).
// The linear `marginal` smoother with ferrari_250lm_tuned.toml stays better on
// the held-out half (0.406 / 0.408 deg at lag 0 / 4): asserted, as it is why
// the saturating model is not the Stanford default.
TEST(SaturatingStanford, MatchesCheckedInTable) {
  SIDESLIP_REQUIRE_STANFORD();
  const auto data = sideslip::host::load_dataset(sideslip::test::stanford_dir());
  const auto v = sideslip::host::load_vehicle_file(std::filesystem::path(SIDESLIP_SOURCE_DIR) /
                                                   "vehicles/ferrari_250lm_nonlinear.toml");
  sideslip::test::GoldenTable table("tests/sim/expected/stanford_saturating_rmse.csv",
                                    "estimator,first_half_deg,second_half_deg,whole_deg");
  for (const auto& name : table.keys()) {
    const RunOptions o = sideslip::host::saturating_run(v, name.rfind("adaptive", 0) == 0,
                                                        name.back() == '4' ? 4U : 0U);
    const auto rows = sideslip::host::run_estimator(sideslip::host::saturating_vehicle(v),
                                                    data.samples<double>(), o);
    const auto s = sideslip::host::score(name, rows, data.beta_true_rad, data.yaw_rate_radps);
    table.check(name, {s.beta_rmse_deg[0], s.beta_rmse_deg[1], s.beta_rmse_deg[2]});
    if (name == "nonlinear_lag0") {
      EXPECT_GT(s.beta_rmse_deg[1], 0.4061);
    }
    if (name == "nonlinear_lag4") {
      EXPECT_GT(s.beta_rmse_deg[1], 0.4078);
    }
  }
  EXPECT_EQ(table.keys().size(), 4U);
}

// The blend's weight in ferrari_250lm_nonlinear.toml ([blend]) is the first-half choice over
// the fixed weights {0, 0.1, ..., 1} (sigma power 0; recomputed here, so the file cannot drift
// from it), and the held-out half with it meets the shipped files' 0.50 deg at lag 0 (issue 12
// item 5); measured 0.4697 deg.
TEST(SaturatingStanford, BlendWeightIsTheFirstHalfChoice) {
  SIDESLIP_REQUIRE_STANFORD();
  const auto data = sideslip::host::load_dataset(sideslip::test::stanford_dir());
  const auto v = sideslip::host::load_vehicle_file(std::filesystem::path(SIDESLIP_SOURCE_DIR) /
                                                   "vehicles/ferrari_250lm_nonlinear.toml");
  ASSERT_TRUE(v.has_blend);
  RunOptions o = sideslip::host::saturating_run(v, false, 0U);
  o.kind = sideslip::host::EstimatorKind::kBlend;
  o.blend_sigma_power = 0;  // the fixed weights
  EXPECT_EQ(v.blend_sigma_power, 0);
  double best_first = 1e9;
  double best_w = -1;
  double file_heldout = 0;
  for (int i = 0; i <= 10; ++i) {
    o.blend_linear_weight = 0.1 * i;
    const auto rows = sideslip::host::run_estimator(sideslip::host::saturating_vehicle(v),
                                                    data.samples<double>(), o);
    const auto s = sideslip::host::score("blend", rows, data.beta_true_rad, data.yaw_rate_radps);
    if (s.beta_rmse_deg[0] < best_first) {
      best_first = s.beta_rmse_deg[0];
      best_w = 0.1 * i;
    }
    if (std::fabs(0.1 * i - v.blend_linear_weight) < 1e-9) file_heldout = s.beta_rmse_deg[1];
  }
  EXPECT_NEAR(v.blend_linear_weight, best_w, 1e-9);
  EXPECT_LE(file_heldout, 0.50);
  EXPECT_NEAR(file_heldout, 0.4697, 5e-4);
}

}  // namespace
