// The vehicle zoo (`sideslip zoo`, docs/zoo.md): randomised vehicles from the
// simulator, each driven through one of the five manoeuvres scaled to its
// friction, scored against estimators that know only what a user knows (the
// nominal linear [vehicle] values, with realistic errors, and no tyre shape).
//
// Seeds are split once, here: every setting, threshold and learned rule is
// chosen on the training seeds; every reported figure is on the scored seeds.
// A seed determines the vehicle, its sensors, the manoeuvre (seed mod 5), the
// nominal errors and the calibration drive, and nothing else does.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "host/calibration.hpp"
#include "host/simulator.hpp"
#include "host/vehicle_file.hpp"

namespace sideslip::host {

struct SeedRange {
  std::uint64_t first;
  std::uint64_t last;  // inclusive
};
// The one place the split is written (docs/zoo.md).
constexpr SeedRange kZooTrainingSeeds{1000, 1199};
constexpr SeedRange kZooScoredSeeds{2000, 2299};
// A larger training pool for choices that need rare failure cases (the blend's friction gate:
// docs/estimators.md); like kZooTrainingSeeds it never overlaps the scored seeds.
constexpr SeedRange kZooExtraTrainingSeeds{3000, 3799};
// A second held-out pool: first run on 24 Dec 2026 (commit dfe5571), after every choice in the
// repository had been made, to see whether the scored figures hold on drives no one had looked
// at (the scored seeds had been read by many sessions). Report only: choose nothing here.
constexpr SeedRange kZooConfirmationSeeds{5000, 5299};
// A third held-out pool, declared on 24 Dec 2026 before any drive of it was run, when the friction
// gates were re-chosen with a margin (docs/consistency-monitor.md, "A margin"): the other two
// pools had shown the gates chosen at the training drives' edge failing. First run only after
// that choice was made and committed (but for seed 6000, run once before it, its output deleted
// unread: docs/zoo.md). Report only: choose nothing here.
constexpr SeedRange kZooFreshSeeds{6000, 6299};
// A fourth held-out pool, declared on 24 Dec 2026 (session 19) before any drive of it was run,
// when the model band was re-chosen with a margin over the 80 % per-drive coverage
// (docs/consistency-monitor.md, "The band with a margin"): all three pools above had been read
// before the band's previous choice. First run only after that choice was made and committed.
// Report only: choose nothing here.
constexpr SeedRange kZooFourthSeeds{7000, 7299};
// A fifth held-out pool, declared on 24 Dec 2026 (session 20) before any drive of it was run,
// when calibration's limit on raising the rear stiffness was chosen (docs/calibration.md, "A
// stiffer rear axle"): all four pools above had been read. First run only after that choice was
// made and committed. Report only: choose nothing here.
constexpr SeedRange kZooFifthSeeds{8000, 8299};
// A sixth held-out pool, declared on 24 Dec 2026 (session 21) before any drive of it was run,
// when the monitor's sigma floor while mismatched was chosen on the training seeds
// (docs/consistency-monitor.md, "The mismatch floor"): all five pools above had been read.
// That choice qualified nothing and changed nothing, so the pool was not run: it is unread, the
// test pool of the next choice declared. Report only: choose nothing here.
constexpr SeedRange kZooSixthSeeds{9000, 9299};

// The held-out pools by their --seeds names, oldest first: a new pool is a constant above and a
// row here (cmd_zoo.cpp parses, refuses and lists from this table; scripts/zoo_pools.py must
// hold the same ranges, tested).
struct NamedSeedRange {
  const char* name;
  SeedRange seeds;
};
inline constexpr NamedSeedRange kZooHeldOutPools[] = {
    {"scored", kZooScoredSeeds}, {"confirmation", kZooConfirmationSeeds},
    {"fresh", kZooFreshSeeds},   {"fourth", kZooFourthSeeds},
    {"fifth", kZooFifthSeeds},   {"sixth", kZooSixthSeeds},
};

// A drive is discarded (not scored) when the car spins or slides out: the
// simulator leaves its valid range (|beta| >= 20 deg, u <= 2 m/s) or the true
// |beta| exceeds this at any sample.
constexpr double kZooSpinBetaRad = 12.0 * 3.14159265358979323846 / 180.0;

struct ZooCase {
  std::uint64_t seed{0};
  VehicleFile truth;     // the simulated car: [vehicle] true linear values, [tyre], sensors
  VehicleFile nominal;   // what the estimators get: [vehicle] with errors, no [tyre]
  double road_mu{0};     // the road's friction (axle mu scatter around it)
  double nominal_mu{0};  // what the user believes (+-15 %): the saturating smoother's mu
  ManoeuvreSpec manoeuvre;
  ManoeuvreSpec calibration;  // a gentle lap of the same car (other sensor noise)
  std::uint64_t calibration_sensor_seed{0};
};

// Deterministic in seed.
ZooCase make_zoo_case(std::uint64_t seed);

struct ZooEstimatorScore {
  double beta_rmse_deg{0};
  double within_2sigma_pct{0};
  std::size_t confidently_wrong{0};  // samples with |beta_hat - beta| > 3 deg and a usable status
  std::size_t samples{0};
  std::size_t within_2sigma{0};
  std::size_t usable{0};  // samples whose status is usable (core::is_valid): the availability
  double usable_pct{0};
};

struct ZooDriveResult {
  std::uint64_t seed{0};
  std::string manoeuvre;
  bool scored{false};
  std::string discard_reason;
  std::size_t samples{0};
  double max_abs_beta_deg{0};
  double max_abs_ay_mps2{0};
  std::string calibration_status;         // "ok" or the refusal reason (stiffness)
  std::string inertia_fit_status;         // "ok" or the refusal reason (stiffness + --fit-inertia)
  std::string noise_fit_status;           // "ok" or the refusal reason (stiffness + --fit-noise)
  std::vector<ZooEstimatorScore> scores;  // one per zoo_config_names()
};

struct ZooOptions {
  bool calibrate{true};                 // also the calibrated and noise-fitted configurations
  bool fit_offsets{false};              // calibrate --fit-offsets
  double min_heldout_improvement{0.0};  // CalibrationLimits::min_heldout_improvement
  // CalibrationPrior::log_stiffness_sigma (unset: calibrate's default): a calibration variant,
  // compared on training seeds only (docs/zoo.md).
  std::optional<double> calibration_stiffness_sigma;
  // CalibrationLimits::max_rear_stiffness_raise (unset: calibrate's default), likewise.
  std::optional<double> max_rear_stiffness_raise;
  // The believed friction for every configuration's monitor (its friction gate); false: the
  // gate off, an ablation that shows what the gate costs and buys (the blend keeps its own).
  bool friction_gate{true};
  std::filesystem::path write_drives;  // non-empty: write each drive's folder here
};

// Configurations scored on each drive (column order of drives.csv): the
// estimator (kf, fgls = fixed-lag marginal lag 0, nonlinear = saturating lag
// 0) and the vehicle file (nominal; _cal: `calibrate` (stiffness) on the
// calibration drive; _cal_inertia: `calibrate --fit-inertia`; _noise:
// `calibrate --fit-noise`). A refused calibration
// writes nothing, so that configuration runs the nominal file.
const std::vector<std::string>& zoo_config_names();

ZooDriveResult run_zoo_drive(std::uint64_t seed, const ZooOptions& options);

// drives.csv (one row per drive) and summary.json over the scored drives.
std::string format_zoo_csv(const std::vector<ZooDriveResult>& rows);
std::string format_zoo_summary(const std::vector<ZooDriveResult>& rows);

}  // namespace sideslip::host
