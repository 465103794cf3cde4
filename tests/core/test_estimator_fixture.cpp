// Regression fixture of every host estimator on the Stanford lap, recorded before the
// estimator skeleton was refactored (issue 11) and checked against it since:
//   - a 64-bit FNV-1a digest over the bit patterns of every row (beta, r, sigma_beta, status)
//     of the whole lap: byte-identical output for the estimators whose arithmetic must not
//     change (the linear fixed-lag smoother, KF, batch; double and float);
//   - every 500th row at full precision (%.17g): compared at <= 1e-12 relative (absolute floor
//     1e-15) for the estimators whose arithmetic did not change; the nonlinear smoother (its
//     step acceptance since issue 12, see variants()), the offset smoother and the adaptive one
//     (generic block LDL^T instead of a block Cholesky, whose different rounding the adaptive
//     Gauss-Newton amplifies: 3e-9 relative measured at lag 4 in the RelWithDebInfo build) are held
//     to the golden-table bound of issue 11, 1e-6 relative with a 1e-9 floor (rad, rad/s: far below
//     any sensor's quantum), while the block solver itself is checked against dense solves at 1e-10
//     (test_block_ldlt.cpp).
// Re-recorded on purpose since: the KF's and batch's rows when they gained the consistency
// monitor (issue 12 item 4; sigma_beta and status only: beta and r of every row are unchanged,
// which FixedLagMarginal.EqualsKalmanFilterWithTheSameNoiseModel and
// ConsistencyMonitor.BatchFlagsWrongStiffnessWithoutMovingBeta also assert bit for bit), with
// the other estimators' recorded rows kept; the fgls rows when it gained the monitor (issue 12
// item 4; sigma_beta and status only, beta and r of every recorded row unchanged), the rows
// before it kept as the *_no_monitor variants, which must still match them bit for bit; every
// monitored estimator's sigma_beta when the model band's rear-slip fraction went from 0.5 to 0.4
// (chosen with the friction gates, docs/consistency-monitor.md; beta, r and status of every row
// unchanged, the *_no_monitor rows unchanged); the offset smoother's sigma_beta and status when
// it gained the monitor (beta, r of every recorded row unchanged within 1e-12 relative: the
// build type's rounding of its generic block solve); the KF's rows (kf, kf_float) when its
// monitor moved to the running fixed-point sums (25 Dec 2026: sigma_beta only, by <= 2e-9
// relative on the recorded rows; beta, r and status unchanged; the saturating rows, which are
// held to 1e-6, kept).
// Record (only on purpose, e.g. before a refactor):
//   SIDESLIP_RECORD_FIXTURE=1 build/dev/tests/core/core_stanford_tests --gtest_filter='Fixture*'
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "host/dataset.hpp"
#include "host/run_estimators.hpp"
#include "host/vehicle_file.hpp"
#include "test_support.hpp"

namespace {

using sideslip::host::EstimateRow;
using sideslip::host::EstimatorKind;
using sideslip::host::RunOptions;

constexpr std::size_t kEvery = 500;
constexpr double kRelTol = 1e-12;
constexpr double kAbsFloor = 1e-15;
constexpr double kChangedSolverRelTol = 1e-6;
constexpr double kChangedSolverAbsFloor = 1e-9;

struct Variant {
  std::string name;
  RunOptions options;
  bool bit_exact;               // digest must match (arithmetic unchanged by design)
  bool changed_solver = false;  // compared at kChangedSolverRelTol (see the header comment)
};

std::vector<Variant> variants() {
  std::vector<Variant> v;
  RunOptions paper;  // paper mode, M = 5, lag 4
  v.push_back({"fgls_paper_lag4", paper, true});
  RunOptions paper_f = paper;
  paper_f.use_float = true;
  v.push_back({"fgls_paper_lag4_float", paper_f, true});
  RunOptions m0;
  m0.prior_mode = sideslip::core::PriorMode::kMarginal;
  m0.lag = 0;
  v.push_back({"fgls_marginal_lag0", m0, true});
  RunOptions m4f = m0;
  m4f.lag = 4;
  m4f.use_float = true;
  v.push_back({"fgls_marginal_lag4_float", m4f, true});
  RunOptions m20 = m0;
  m20.window = 20;
  m20.lag = 19;
  v.push_back({"fgls_marginal_m20_lag19", m20, true});
  // Each fgls row again without the consistency monitor: the plain smoother's output (the ECU's
  // until it took the monitor), still the one recorded before the refactor (issue 11), bit for
  // bit.
  const std::size_t fgls_rows = v.size();
  for (std::size_t i = 0; i < fgls_rows; ++i) {
    Variant plain = v[i];
    plain.name += "_no_monitor";
    plain.options.consistency_monitor = false;
    v.push_back(plain);
  }
  RunOptions kf;
  kf.kind = EstimatorKind::kKalman;
  v.push_back({"kf", kf, true});
  RunOptions kf_f = kf;
  kf_f.use_float = true;
  v.push_back({"kf_float", kf_f, true});
  RunOptions batch;
  batch.kind = EstimatorKind::kBatch;
  v.push_back({"batch", batch, true});
  RunOptions offset;
  offset.prior_mode = sideslip::core::PriorMode::kMarginal;
  offset.ay_offset = true;  // the vehicle file's [ay_offset] settings (its defaults)
  v.push_back({"offset_lag4", offset, false, true});
  RunOptions sat;
  sat.kind = EstimatorKind::kSaturating;
  // The friction coefficient chosen for the Ferrari (ferrari_250lm_nonlinear.toml's [nonlinear]
  // tyre_mu), with the authors' noise of ferrari_250lm.toml; the adaptive row below keeps
  // SaturatingOptions' default stiffness walk (1e-4), not that file's 1e-5.
  static const auto nonlinear_vehicle = sideslip::host::load_vehicle_file(
      std::filesystem::path(SIDESLIP_SOURCE_DIR) / "vehicles/ferrari_250lm_nonlinear.toml");
  sat.saturating.tyre_mu = nonlinear_vehicle.nonlinear.tyre_mu;
  sat.lag = 0;
  // Since the Gauss-Newton step acceptance (issue 12, docs/consistency-monitor.md) a full step
  // that raises the window cost is halved or refused, so the iterate differs where plain
  // Gauss-Newton overshot: measured 3e-9 relative at sample 52500 (beta and sigma_beta), every
  // other recorded row at <= 1e-12. Held to the changed-solver bound; the record is the old one.
  v.push_back({"nonlinear_lag0", sat, false, true});
  RunOptions adapt = sat;
  adapt.saturating.adapt_stiffness = true;
  adapt.lag = 4;
  v.push_back({"adaptive_lag4", adapt, false, true});
  return v;
}

std::uint64_t digest(const std::vector<EstimateRow>& rows) {
  std::uint64_t h = 1469598103934665603ULL;
  const auto mix = [&h](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ULL;
    }
  };
  for (const EstimateRow& r : rows) {
    mix(&r.beta_rad, sizeof r.beta_rad);
    mix(&r.yaw_rate_radps, sizeof r.yaw_rate_radps);
    mix(&r.beta_sigma_rad, sizeof r.beta_sigma_rad);
    mix(&r.status, sizeof r.status);
  }
  return h;
}

std::filesystem::path fixture_file() {
  return std::filesystem::path(SIDESLIP_SOURCE_DIR) / "tests/core/expected/estimators_stanford.txt";
}

std::vector<EstimateRow> run(const Variant& v) {
  static const auto data = sideslip::host::load_dataset(sideslip::test::stanford_dir());
  static const auto vehicle = sideslip::host::load_vehicle_file(
      std::filesystem::path(SIDESLIP_SOURCE_DIR) / "vehicles/ferrari_250lm.toml");
  return sideslip::host::run_estimator(vehicle, data.samples<double>(), v.options);
}

bool close(double got, double want, bool changed_solver) {
  const double rel = changed_solver ? kChangedSolverRelTol : kRelTol;
  const double floor = changed_solver ? kChangedSolverAbsFloor : kAbsFloor;
  return std::fabs(got - want) <= rel * std::fmax(std::fabs(got), std::fabs(want)) + floor;
}

TEST(Fixture, EveryHostEstimatorMatchesTheRecordedLap) {
  SIDESLIP_REQUIRE_STANFORD();
  const char* rec = std::getenv("SIDESLIP_RECORD_FIXTURE");
  if (rec != nullptr && std::string(rec) == "1") {
    std::ofstream out(fixture_file());
    ASSERT_TRUE(out) << fixture_file();
    out << "# tests/core/test_estimator_fixture.cpp: digest NAME HEX | row NAME K BETA R SIGMA "
           "STATUS\n";
    for (const Variant& v : variants()) {
      const auto rows = run(v);
      out << fmt::format("digest {} {:016x}\n", v.name, digest(rows));
      for (std::size_t k = 0; k < rows.size(); k += kEvery) {
        out << fmt::format("row {} {} {:.17g} {:.17g} {:.17g} {}\n", v.name, k, rows[k].beta_rad,
                           rows[k].yaw_rate_radps, rows[k].beta_sigma_rad, rows[k].status);
      }
    }
    GTEST_SKIP() << "recorded " << fixture_file();
  }
  std::ifstream in(fixture_file());
  ASSERT_TRUE(in) << "fixture missing: " << fixture_file();
  std::map<std::string, std::uint64_t> digests;
  std::map<std::string, std::vector<std::pair<std::size_t, EstimateRow>>> expected;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string kind;
    std::string name;
    ss >> kind >> name;
    if (kind == "digest") {
      std::string hex;
      ss >> hex;
      digests[name] = std::stoull(hex, nullptr, 16);
    } else {
      std::size_t k = 0;
      EstimateRow r;
      ss >> k >> r.beta_rad >> r.yaw_rate_radps >> r.beta_sigma_rad >> r.status;
      ASSERT_FALSE(ss.fail()) << "bad fixture line: " << line;
      expected[name].emplace_back(k, r);
    }
  }
  const auto vs = variants();
  ASSERT_EQ(digests.size(), vs.size());
  for (const Variant& v : vs) {
    SCOPED_TRACE(v.name);
    const auto rows = run(v);
    ASSERT_TRUE(digests.count(v.name));
    if (v.bit_exact) {
      EXPECT_EQ(fmt::format("{:016x}", digest(rows)), fmt::format("{:016x}", digests[v.name]))
          << "output is no longer bit-identical to the recorded one";
    }
    const auto& exp = expected[v.name];
    ASSERT_EQ(exp.size(), (rows.size() + kEvery - 1) / kEvery);
    int bad = 0;
    for (const auto& [k, want] : exp) {
      const EstimateRow& got = rows[k];
      const bool cs = v.changed_solver;
      if (!close(got.beta_rad, want.beta_rad, cs) ||
          !close(got.yaw_rate_radps, want.yaw_rate_radps, cs) ||
          !close(got.beta_sigma_rad, want.beta_sigma_rad, cs) || got.status != want.status) {
        if (++bad <= 5) {
          ADD_FAILURE() << "sample " << k << ": got " << fmt::format("{:.17g}", got.beta_rad) << " "
                        << got.yaw_rate_radps << " " << got.beta_sigma_rad << " " << got.status
                        << ", recorded " << fmt::format("{:.17g}", want.beta_rad) << " "
                        << want.yaw_rate_radps << " " << want.beta_sigma_rad << " " << want.status;
        }
      }
    }
    EXPECT_EQ(bad, 0);
  }
}

}  // namespace
