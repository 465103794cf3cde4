// The paper's results on the Stanford 250 LM lap, the checked-in expected
// table, exactness on real windows and float vs double over the whole lap.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "batch_streaming_checks.hpp"
#include "golden_table.hpp"
#include "host/dataset.hpp"
#include "host/metrics.hpp"
#include "host/run_estimators.hpp"
#include "host/vehicle_file.hpp"
#include "reference_checks.hpp"
#include "test_support.hpp"

namespace {

using sideslip::host::EstimatorKind;
using sideslip::host::RunOptions;

struct Lap {
  sideslip::host::Dataset data;
  sideslip::host::VehicleFile vehicle;
};

const Lap& lap() {
  static const Lap l = [] {
    Lap x;
    x.data = sideslip::host::load_dataset(sideslip::test::stanford_dir());
    x.vehicle = sideslip::host::load_vehicle_file(std::filesystem::path(SIDESLIP_SOURCE_DIR) /
                                                  "vehicles/ferrari_250lm.toml");
    return x;
  }();
  return l;
}

std::map<std::string, RunOptions> standard_runs() {
  std::map<std::string, RunOptions> r;
  RunOptions kf;
  kf.kind = EstimatorKind::kKalman;
  r["kf"] = kf;
  RunOptions paper;
  r["fgls_paper_lag4"] = paper;
  RunOptions m0;
  m0.prior_mode = sideslip::core::PriorMode::kMarginal;
  m0.lag = 0;
  r["fgls_marginal_lag0"] = m0;
  RunOptions m4 = m0;
  m4.lag = 4;
  r["fgls_marginal_lag4"] = m4;
  RunOptions batch;
  batch.kind = EstimatorKind::kBatch;
  r["batch"] = batch;
  return r;
}

sideslip::host::Scores run(const RunOptions& o) {
  const auto rows = sideslip::host::run_estimator(lap().vehicle, lap().data.samples<double>(), o);
  return sideslip::host::score("", rows, lap().data.beta_true_rad, lap().data.yaw_rate_radps);
}

// The paper's / independent re-run's figures (dataset README, issue): whole lap. These come
// from a different code path (the paper's MATLAB implementation, 3 decimals), so they keep an
// absolute 0.005 deg (0.01 deg for the KF); this code's own figures are the golden table below.
TEST(Stanford, ReproducesThePapersTable) {
  SIDESLIP_REQUIRE_STANFORD();
  auto runs = standard_runs();
  EXPECT_NEAR(run(runs["batch"]).beta_rmse_deg[2], 0.557, 0.005);
  EXPECT_NEAR(run(runs["fgls_paper_lag4"]).beta_rmse_deg[2], 0.574, 0.005);
  EXPECT_NEAR(run(runs["kf"]).beta_rmse_deg[2], 0.863, 0.01);
  EXPECT_NEAR(run(runs["fgls_marginal_lag0"]).beta_rmse_deg[2], 0.753, 0.005);
  EXPECT_NEAR(run(runs["fgls_marginal_lag4"]).beta_rmse_deg[2], 0.641, 0.005);
  // Zero estimator: RMS of beta_true itself is 1.69 deg.
  std::vector<double> zero(lap().data.size(), 0.0);
  EXPECT_NEAR(
      57.29577951308232 * sideslip::host::rms_error(zero, lap().data.beta_true_rad, 0, zero.size()),
      1.69, 0.005);
}

// The checked-in expected table (tests/core/expected/stanford_rmse.csv): every figure within
// a relative 1e-6 (golden_table.hpp; regenerate with SIDESLIP_UPDATE_EXPECTED=1).
TEST(Stanford, MatchesCheckedInExpectedTable) {
  SIDESLIP_REQUIRE_STANFORD();
  sideslip::test::GoldenTable table("tests/core/expected/stanford_rmse.csv",
                                    "estimator,first_half_deg,second_half_deg,whole_deg");
  auto runs = standard_runs();
  for (const auto& name : table.keys()) {
    ASSERT_TRUE(runs.count(name)) << name;
    const auto s = run(runs[name]);
    table.check(name, {s.beta_rmse_deg[0], s.beta_rmse_deg[1], s.beta_rmse_deg[2]});
  }
  EXPECT_EQ(table.keys().size(), 5U);
}

TEST(Stanford, MarginalModeIsExactOnRealWindows) {
  SIDESLIP_REQUIRE_STANFORD();
  sideslip::test::check_marginal_exact(lap().data.samples<double>(), 300);
}

TEST(Stanford, PaperWindowsMatchDenseSolveOnRealData) {
  SIDESLIP_REQUIRE_STANFORD();
  auto s = lap().data.samples<double>();
  s.resize(2000);
  sideslip::test::check_paper_windows_against_dense(s);
}

// The streaming batch (input pulled from a functor, one backward pass) gives the same bits as
// solve() over the whole lap, in double and float, with and without sigma.
TEST(Stanford, StreamingBatchIsBitIdenticalOverTheWholeLap) {
  SIDESLIP_REQUIRE_STANFORD();
  const auto sd = lap().data.samples<double>();
  const auto sf = lap().data.samples<float>();
  ASSERT_EQ(sd.size(), 55001U);
  for (const bool sigma : {true, false}) {
    const auto cd = sideslip::test::ferrari_config<double>(sideslip::core::PriorMode::kMarginal);
    const auto cf = sideslip::test::ferrari_config<float>(sideslip::core::PriorMode::kMarginal);
    const std::size_t nd = sideslip::test::expect_streaming_bit_identical(cd, sd, sigma);
    const std::size_t nf = sideslip::test::expect_streaming_bit_identical(cf, sf, sigma);
    EXPECT_EQ(nd, sigma ? sd.size() : 0U);  // the lap never drops below min_speed_mps
    EXPECT_EQ(nf, sigma ? sf.size() : 0U);
  }
}

TEST(Stanford, FloatMatchesDoubleOverTheWholeLap) {
  SIDESLIP_REQUIRE_STANFORD();
  for (auto& [name, opt] : standard_runs()) {
    RunOptions f = opt;
    f.use_float = true;
    const auto rd = sideslip::host::run_estimator(lap().vehicle, lap().data.samples<double>(), opt);
    const auto rf = sideslip::host::run_estimator(lap().vehicle, lap().data.samples<double>(), f);
    std::vector<double> bd(rd.size());
    std::vector<double> bf(rf.size());
    for (std::size_t k = 0; k < rd.size(); ++k) {
      bd[k] = rd[k].beta_rad;
      bf[k] = rf[k].beta_rad;
      ASSERT_TRUE(std::isfinite(bf[k])) << name << " " << k;
    }
    const double diff_deg = 57.29577951308232 * sideslip::host::rms_error(bd, bf, 0, bd.size());
    EXPECT_LE(diff_deg, 0.01) << name;
    RecordProperty(name + "_float_vs_double_deg", std::to_string(diff_deg));
  }
}

}  // namespace
