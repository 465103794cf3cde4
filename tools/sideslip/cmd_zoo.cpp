// sideslip zoo: generate the vehicle zoo deterministically, run the estimators
// on each drive and write drives.csv + summary.json (docs/zoo.md).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "host/csv_output.hpp"
#include "host/errors.hpp"
#include "host/zoo.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

namespace {
struct ZooArgs {
  std::string seeds = "scored";
  std::string output;
  bool write_drives = false;
  bool no_calibrate = false;
  bool fit_offsets = false;
  bool no_friction_gate = false;
  double min_heldout_improvement = 0.0;
  bool min_heldout_improvement_given = false;
  std::optional<double> calibration_stiffness_sigma;
  std::optional<double> max_rear_stiffness_raise;
};

// "scored, confirmation, ... or sixth": the held-out pools' names, for messages.
std::string held_out_names(const char* last_joint) {
  std::string names;
  const std::size_t n = std::size(host::kZooHeldOutPools);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) names += i + 1 == n ? last_joint : ", ";
    names += host::kZooHeldOutPools[i].name;
  }
  return names;
}

host::SeedRange parse_seeds(const std::string& s) {
  if (s == "training") return host::kZooTrainingSeeds;
  if (s == "training-extra") return host::kZooExtraTrainingSeeds;
  for (const host::NamedSeedRange& p : host::kZooHeldOutPools) {
    if (s == p.name) return p.seeds;
  }
  const std::size_t dash = s.find('-');
  try {
    // Decimal digits only: stoull takes "-5" as 2^64 - 5 and passes over leading blanks.
    const auto digits = [](const std::string& part) {
      return !part.empty() && part.find_first_not_of("0123456789") == std::string::npos;
    };
    if (!digits(s.substr(0, dash)) || (dash != std::string::npos && !digits(s.substr(dash + 1)))) {
      throw std::invalid_argument(s);
    }
    std::size_t used = 0;
    const std::string a = s.substr(0, dash);
    const unsigned long long first = std::stoull(a, &used);
    if (used != a.size()) throw std::invalid_argument(s);
    unsigned long long last = first;
    if (dash != std::string::npos) {
      const std::string b = s.substr(dash + 1);
      last = std::stoull(b, &used);
      if (used != b.size()) throw std::invalid_argument(s);
    }
    if (last < first || last - first > 100000U) throw std::invalid_argument(s);
    return {first, last};
  } catch (const std::logic_error&) {
    throw host::InputError(
        fmt::format("option --seeds: '{}' is not training, training-extra, {}, N or FIRST-LAST "
                    "(FIRST <= LAST)",
                    s, held_out_names(", ")));
  }
}

bool overlaps(host::SeedRange a, host::SeedRange b) {
  return a.first <= b.last && a.last >= b.first;
}

void run(const ZooArgs& a) {
  if (a.no_calibrate && (a.fit_offsets || a.min_heldout_improvement_given ||
                         a.calibration_stiffness_sigma || a.max_rear_stiffness_raise)) {
    // They shape the calibrated configurations only: with --no-calibrate the output was the
    // same byte for byte.
    throw host::InputError(
        "options --fit-offsets / --min-heldout-improvement / --calibration-prior-sigma / "
        "--max-rear-stiffness-raise: they set the calibration, which --no-calibrate skips");
  }
  const host::SeedRange range = parse_seeds(a.seeds);
  // The held-out pools: a range overlapping any is reported, never chosen on.
  bool held_out = false;
  for (const host::NamedSeedRange& p : host::kZooHeldOutPools) {
    held_out = held_out || overlaps(range, p.seeds);
  }
  std::printf("zoo: seeds %llu..%llu (%s)\n", static_cast<unsigned long long>(range.first),
              static_cast<unsigned long long>(range.last),
              held_out ? fmt::format("held out ({}): report only, choose nothing here",
                                     held_out_names(" or "))
                             .c_str()
                       : "not held out");
  host::ZooOptions opt;
  opt.calibrate = !a.no_calibrate;
  opt.fit_offsets = a.fit_offsets;
  opt.friction_gate = !a.no_friction_gate;
  opt.min_heldout_improvement = a.min_heldout_improvement;
  opt.calibration_stiffness_sigma = a.calibration_stiffness_sigma;
  opt.max_rear_stiffness_raise = a.max_rear_stiffness_raise;
  const std::filesystem::path out(a.output);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    throw host::InputError(
        fmt::format("option --output: cannot create folder {}: {}", out.string(), ec.message()));
  }
  if (a.write_drives) opt.write_drives = out / "drives";
  std::vector<host::ZooDriveResult> rows;
  // Stops at range.last without stepping past it (s <= last never failed at 2^64 - 1: the seed
  // wrapped to 0 and the run went on into the held-out pools).
  for (std::uint64_t s = range.first;; ++s) {
    rows.push_back(host::run_zoo_drive(s, opt));
    const bool last_seed = s == range.last;
    const host::ZooDriveResult& r = rows.back();
    if (!r.scored) {
      std::printf("  %llu %-11s discarded (%s)\n", static_cast<unsigned long long>(s),
                  r.manoeuvre.c_str(), r.discard_reason.c_str());
      if (last_seed) break;
      continue;
    }
    std::string line = fmt::format("  {} {:<11}", s, r.manoeuvre);
    for (std::size_t i = 0; i < r.scores.size(); ++i) {
      line += fmt::format(" {}={:.3f}", host::zoo_config_names()[i], r.scores[i].beta_rmse_deg);
    }
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
    if (last_seed) break;
  }
  host::write_text_file(out / "drives.csv", host::format_zoo_csv(rows));
  const std::string summary = host::format_zoo_summary(rows);
  host::write_text_file(out / "summary.json", summary);
  std::printf("%s-> %s\n", summary.c_str(), (out / "drives.csv").c_str());
}
}  // namespace

void register_zoo_command(CLI::App& app) {
  auto args = std::make_shared<ZooArgs>();
  CLI::App* cmd = app.add_subcommand(
      "zoo", "Randomised vehicles: generate the drives, run the estimators, score (docs/zoo.md)");
  std::string seeds_help = "training (1000-1199) | training-extra (3000-3799)";
  for (const host::NamedSeedRange& p : host::kZooHeldOutPools) {
    seeds_help += fmt::format(" | {} ({}-{}, held out{})", p.name, p.seeds.first, p.seeds.last,
                              std::string(p.name) == "scored" ? ", the default" : "");
  }
  cmd->add_option("--seeds", args->seeds, seeds_help + " | N | FIRST-LAST");
  cmd->add_option("--output", args->output, "folder for drives.csv and summary.json")->required();
  cmd->add_flag("--write-drives", args->write_drives,
                "also write each drive (text layout + truth.csv + nominal.toml) to OUTPUT/drives");
  cmd->add_flag("--no-calibrate", args->no_calibrate,
                "score the nominal files only (no calibrated / noise-fitted configurations)");
  cmd->add_flag("--no-friction-gate", args->no_friction_gate,
                "run the monitors without the believed friction (their friction gate off; an "
                "ablation: the blend keeps its own gate)");
  cmd->add_flag("--fit-offsets", args->fit_offsets,
                "calibrate with --fit-offsets (steering, yaw-rate, a_y offsets as nuisance)");
  CLI::Option* min_heldout =
      cmd->add_option("--min-heldout-improvement", args->min_heldout_improvement,
                      "calibration: required relative decrease of the held-out output-error cost")
          ->check(CLI::Range(0.0, 0.9));
  cmd->add_option("--calibration-prior-sigma", args->calibration_stiffness_sigma,
                  "calibration: prior sigma of log C_f, log C_r (default 0.1, calibrate's)")
      ->check(CLI::Range(0.01, 1.0));
  cmd->add_option("--max-rear-stiffness-raise", args->max_rear_stiffness_raise,
                  fmt::format("calibration: refuse a fitted C_r above R x the nominal (default {}, "
                              "calibrate's)",
                              host::CalibrationLimits{}.max_rear_stiffness_raise))
      ->check(CLI::Range(1.0, host::CalibrationPrior{}.stiffness_max_ratio));
  cmd->callback([args, min_heldout]() {
    args->min_heldout_improvement_given = min_heldout->count() != 0;
    run(*args);
  });
}

}  // namespace sideslip::cli
