// The vehicle zoo (docs/zoo.md): the drawn cases respect the stated ranges,
// the seed split does not overlap, a drive is deterministic, and the smoke
// subset (scored seeds 2000-2004) matches its checked-in figures at relative 1e-6.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "host/zoo.hpp"

namespace {

namespace h = sideslip::host;

TEST(Zoo, SeedSplitIsDisjointAndLargeEnough) {
  EXPECT_LT(h::kZooTrainingSeeds.last, h::kZooScoredSeeds.first);
  EXPECT_GE(h::kZooScoredSeeds.last - h::kZooScoredSeeds.first + 1, 200U);
  // Ascending and apart: training, scored, extra training, confirmation, fresh, fourth, fifth,
  // sixth.
  EXPECT_LT(h::kZooScoredSeeds.last, h::kZooExtraTrainingSeeds.first);
  EXPECT_LT(h::kZooExtraTrainingSeeds.last, h::kZooConfirmationSeeds.first);
  EXPECT_GE(h::kZooConfirmationSeeds.last - h::kZooConfirmationSeeds.first + 1, 200U);
  EXPECT_LT(h::kZooConfirmationSeeds.last, h::kZooFreshSeeds.first);
  EXPECT_GE(h::kZooFreshSeeds.last - h::kZooFreshSeeds.first + 1, 200U);
  EXPECT_LT(h::kZooFreshSeeds.last, h::kZooFourthSeeds.first);
  EXPECT_GE(h::kZooFourthSeeds.last - h::kZooFourthSeeds.first + 1, 200U);
  EXPECT_LT(h::kZooFourthSeeds.last, h::kZooFifthSeeds.first);
  EXPECT_GE(h::kZooFifthSeeds.last - h::kZooFifthSeeds.first + 1, 200U);
  EXPECT_LT(h::kZooFifthSeeds.last, h::kZooSixthSeeds.first);
  EXPECT_GE(h::kZooSixthSeeds.last - h::kZooSixthSeeds.first + 1, 200U);
  // The table cmd_zoo.cpp parses and refuses from holds every held-out pool, in that order.
  const std::pair<std::string, h::SeedRange> want[] = {
      {"scored", h::kZooScoredSeeds}, {"confirmation", h::kZooConfirmationSeeds},
      {"fresh", h::kZooFreshSeeds},   {"fourth", h::kZooFourthSeeds},
      {"fifth", h::kZooFifthSeeds},   {"sixth", h::kZooSixthSeeds}};
  ASSERT_EQ(std::size(h::kZooHeldOutPools), std::size(want));
  for (std::size_t i = 0; i < std::size(want); ++i) {
    EXPECT_EQ(h::kZooHeldOutPools[i].name, want[i].first);
    EXPECT_EQ(h::kZooHeldOutPools[i].seeds.first, want[i].second.first);
    EXPECT_EQ(h::kZooHeldOutPools[i].seeds.last, want[i].second.last);
  }
}

TEST(Zoo, CasesRespectTheStatedRanges) {
  for (std::uint64_t s = h::kZooTrainingSeeds.first; s <= h::kZooTrainingSeeds.last; ++s) {
    const h::ZooCase z = h::make_zoo_case(s);
    const auto& t = z.truth.estimator.vehicle;
    const auto& n = z.nominal.estimator.vehicle;
    const double l = t.cog_to_front_axle_m + t.cog_to_rear_axle_m;
    EXPECT_GE(t.mass_kg, 800.0);
    EXPECT_LE(t.mass_kg, 2800.0);
    EXPECT_GE(l, 2.3);
    EXPECT_LE(l, 3.2);
    EXPECT_GE(t.cog_to_front_axle_m / l, 0.4);
    EXPECT_LE(t.cog_to_front_axle_m / l, 0.6);
    const double index =
        t.yaw_inertia_kgm2 / (t.mass_kg * t.cog_to_front_axle_m * t.cog_to_rear_axle_m);
    EXPECT_GE(index, 0.8 - 1e-12);
    EXPECT_LE(index, 1.2 + 1e-12);
    for (const auto* a : {&z.truth.tyre.front, &z.truth.tyre.rear}) {
      EXPECT_GE(a->mu, 0.3);
      EXPECT_LE(a->mu, 1.2);
    }
    EXPECT_FALSE(z.nominal.has_tyre);  // no tyre shape for the estimators
    EXPECT_LE(std::fabs(n.cornering_stiffness_front_npr / t.cornering_stiffness_front_npr - 1.0),
              0.3 + 1e-12);
    EXPECT_LE(std::fabs(n.cornering_stiffness_rear_npr / t.cornering_stiffness_rear_npr - 1.0),
              0.3 + 1e-12);
    EXPECT_LE(std::fabs(n.yaw_inertia_kgm2 / t.yaw_inertia_kgm2 - 1.0), 0.2 + 1e-12);
    EXPECT_EQ(static_cast<std::uint64_t>(z.truth.simulation.seed), s);
  }
}

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::string cur;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') {
        quoted = !quoted;
      } else if (c == ',' && !quoted) {
        f.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    f.push_back(cur);
    rows.push_back(f);
  }
  return rows;
}

TEST(Zoo, SmokeSubsetMatchesTheCheckedInFigures) {
  std::vector<h::ZooDriveResult> rows;
  for (std::uint64_t s = 2000; s <= 2004; ++s) rows.push_back(h::run_zoo_drive(s, {}));
  const std::string got = h::format_zoo_csv(rows);
  const auto expected_path =
      std::filesystem::path(SIDESLIP_SOURCE_DIR) / "tests/sim/expected/zoo_smoke.csv";
  std::ifstream f(expected_path);
  ASSERT_TRUE(f) << expected_path;
  std::stringstream ss;
  ss << f.rdbuf();
  const auto want = parse_csv(ss.str());
  const auto have = parse_csv(got);
  ASSERT_EQ(have.size(), want.size()) << got;
  for (std::size_t r = 0; r < want.size(); ++r) {
    ASSERT_EQ(have[r].size(), want[r].size()) << "row " << r;
    for (std::size_t c = 0; c < want[r].size(); ++c) {
      char* end = nullptr;
      const double w = std::strtod(want[r][c].c_str(), &end);
      const bool numeric = !want[r][c].empty() && end != nullptr && *end == '\0';
      if (numeric && r > 0) {
        const double g = std::strtod(have[r][c].c_str(), nullptr);
        EXPECT_NEAR(g, w, 1e-6 * std::max(std::fabs(w), 1e-9))
            << "row " << r << " column " << want[0][c];
      } else {
        EXPECT_EQ(have[r][c], want[r][c]) << "row " << r << " column " << want[0][c];
      }
    }
  }
  // Deterministic: the same seed again gives the same bytes.
  EXPECT_EQ(h::format_zoo_csv({h::run_zoo_drive(2000, {})}), h::format_zoo_csv({rows.front()}));
}

}  // namespace
