// The saturating-tyre smoother on the five scored (seed 1) demo-sedan drives
// with the settings chosen on the seed-2 training drives
// (scripts/sim-saturating-settings): the checked-in table
// tests/sim/expected/sim_saturating.csv (scripts/regen-saturating-expected),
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

#include "host/metrics.hpp"
#include "host/run_estimators.hpp"
#include "host/simulator.hpp"
#include "host/vehicle_file.hpp"
#include "test_support.hpp"

namespace {

using sideslip::host::EstimatorKind;
using sideslip::host::RunOptions;

// The values of scripts/sim-saturating-settings.
sideslip::host::VehicleFile tuned_sedan() {
  auto v = sideslip::host::load_vehicle_file(std::filesystem::path(SIDESLIP_SOURCE_DIR) /
                                             "vehicles/demo_sedan.toml");
  auto& n = v.estimator.noise;
  n.beta_dynamics_rad = 0.0002;
  n.yaw_rate_dynamics_radps = 0.002;
  n.yaw_rate_meas_radps = 0.072;
  n.lateral_accel_mps2 = 0.05;
  return v;
}

RunOptions saturating(bool adapt, std::size_t lag) {
  RunOptions o;
  o.kind = EstimatorKind::kSaturating;
  o.lag = lag;
  o.saturating.adapt_stiffness = adapt;
  o.saturating.force_error_fraction = 0.1;
  o.saturating.force_error_quadratic = 0.1;
  o.saturating.lateral_accel_gain = 1.07;
  o.saturating.stiffness_walk = 1e-5;
  o.saturating.stiffness_initial = 0.02;
  return o;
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
  const auto authors = sideslip::host::load_vehicle_file(
      std::filesystem::path(SIDESLIP_SOURCE_DIR) / "vehicles/demo_sedan.toml");
  const auto tuned = tuned_sedan();
  std::map<std::string, RunOptions> runs;
  RunOptions kf;
  kf.kind = EstimatorKind::kKalman;
  runs["kf"] = kf;
  for (const bool adapt : {false, true}) {
    for (const std::size_t lag : {std::size_t{0}, std::size_t{4}}) {
      runs[std::string(adapt ? "adaptive" : "nonlinear") + "_lag" + std::to_string(lag)] =
          saturating(adapt, lag);
    }
  }
  std::ifstream in(std::filesystem::path(SIDESLIP_SOURCE_DIR) /
                   "tests/sim/expected/sim_saturating.csv");
  ASSERT_TRUE(in);
  std::string line;
  std::getline(in, line);
  std::map<std::string, sideslip::host::Dataset> drives;
  std::map<std::string, double> rmse;
  int checked = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string key;
    std::string f_rmse;
    std::string f_cov;
    std::getline(ss, key, ',');
    std::getline(ss, f_rmse, ',');
    std::getline(ss, f_cov, ',');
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
    EXPECT_NEAR(s.beta_rmse_deg[2], std::stod(f_rmse), 0.005) << key;
    rmse[key] = s.beta_rmse_deg[2];
    if (!f_cov.empty()) {
      const double cov = within_2sigma_pct(rows, d.beta_true_rad);
      EXPECT_NEAR(cov, std::stod(f_cov), 0.5) << key;
      if (est == "nonlinear_lag0") {
        EXPECT_GE(cov, 90.0) << m;
        EXPECT_LE(cov, 98.0) << m;
      }
    }
    ++checked;
  }
  EXPECT_EQ(checked, 25);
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
// adaptive settings chosen on the first half (scripts/sim-saturating-settings).
// The linear `marginal` smoother with ferrari_250lm_tuned.toml stays better on
// the held-out half (0.406 / 0.408 deg at lag 0 / 4): asserted, as it is why
// the saturating model is not the Stanford default.
TEST(SaturatingStanford, MatchesCheckedInTable) {
  SIDESLIP_REQUIRE_STANFORD();
  const auto data = sideslip::host::load_dataset(sideslip::test::stanford_dir());
  const auto v = sideslip::host::load_vehicle_file(std::filesystem::path(SIDESLIP_SOURCE_DIR) /
                                                   "vehicles/ferrari_250lm_nonlinear.toml");
  std::ifstream in(std::filesystem::path(SIDESLIP_SOURCE_DIR) /
                   "tests/sim/expected/stanford_saturating_rmse.csv");
  ASSERT_TRUE(in);
  std::string line;
  std::getline(in, line);
  int checked = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string name;
    std::getline(ss, name, ',');
    std::vector<double> f;
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(std::stod(cell));
    ASSERT_EQ(f.size(), 3U) << line;
    RunOptions o;
    o.kind = EstimatorKind::kSaturating;
    o.lag = name.back() == '4' ? 4 : 0;
    o.saturating.adapt_stiffness = name.rfind("adaptive", 0) == 0;
    o.saturating.tyre_mu = 1.2;
    o.saturating.stiffness_walk = 1e-5;
    o.saturating.stiffness_initial = 0.02;
    const auto rows = sideslip::host::run_estimator(v, data.samples<double>(), o);
    const auto s = sideslip::host::score(name, rows, data.beta_true_rad, data.yaw_rate_radps);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(s.beta_rmse_deg[i], f[i], 0.005) << name << i;
    if (name == "nonlinear_lag0") {
      EXPECT_GT(s.beta_rmse_deg[1], 0.4061);
    }
    if (name == "nonlinear_lag4") {
      EXPECT_GT(s.beta_rmse_deg[1], 0.4078);
    }
    ++checked;
  }
  EXPECT_EQ(checked, 4);
}

}  // namespace
