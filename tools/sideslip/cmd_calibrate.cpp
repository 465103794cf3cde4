// sideslip calibrate: cornering stiffness (optionally yaw inertia and factor
// noise) from a drive without the sideslip reference, safely: bounded,
// regularised towards the start values, validated on a held-out tail, and
// refused (exit 1, nothing written) when the drive cannot support the fit
// (docs/calibration.md).
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "host/calibration.hpp"
#include "host/cli_count.hpp"
#include "host/csv_output.hpp"
#include "host/output_file.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

namespace {
struct CalibrateArgs {
  std::string dataset;
  std::string vehicle;
  std::string output;
  double fit_fraction = 0.5;
  std::optional<std::size_t> fit_rows;
  double validation_fraction = 0.25;
  double road_mu = 1.0;
  bool fit_noise = false;
  bool keep_stiffness = false;
  bool fit_offsets = false;
  bool fit_inertia = false;
  double max_rear_stiffness_raise = host::CalibrationLimits{}.max_rear_stiffness_raise;
  bool max_rear_stiffness_raise_given = false;
};

void run(const CalibrateArgs& a) {
  // --keep-stiffness leaves the noise fit only: without it the "calibrated" file was the start
  // values, and the stiffness fit's own options did nothing.
  if (a.keep_stiffness && (a.fit_inertia || a.fit_offsets || a.max_rear_stiffness_raise_given)) {
    throw host::InputError(
        "options --fit-inertia / --fit-offsets / --max-rear-stiffness-raise: they belong to the "
        "stiffness fit, which --keep-stiffness skips");
  }
  // CLI11's Range lets a NaN through, and a NaN switched the saturation check off.
  if (!(std::isfinite(a.road_mu) && a.road_mu >= 0.1 && a.road_mu <= 2.0)) {
    throw host::InputError(fmt::format("option --mu: {} is outside [0.1, 2]", a.road_mu));
  }
  if (a.keep_stiffness && !a.fit_noise) {
    throw host::InputError(
        "option --keep-stiffness: nothing left to fit (add --fit-noise; the file would be the "
        "start values)");
  }
  // The start file is the prior's centre: a calibration written over it would lose it.
  std::vector<host::NamedPath> inputs = host::dataset_inputs("--dataset", a.dataset);
  inputs.emplace_back("--vehicle", a.vehicle);
  host::refuse_output_clashes({{"--output", a.output}}, inputs);
  const host::VehicleFile v = host::load_vehicle_file(a.vehicle);
  const host::Dataset d = host::load_dataset(a.dataset);
  host::check_sample_period(d, v.estimator.sample_period_s, a.dataset);
  const std::size_t rows = host::calibration_rows(d.size(), a.fit_fraction, a.fit_rows);
  host::CalibrationOptions o;
  o.fit_stiffness = !a.keep_stiffness;
  o.fit_inertia = a.fit_inertia;
  o.fit_offsets = a.fit_offsets;
  o.fit_noise = a.fit_noise;
  o.rows = rows;
  o.validation_fraction = a.validation_fraction;
  o.road_mu = a.road_mu;
  o.limits.max_rear_stiffness_raise = a.max_rear_stiffness_raise;
  const host::CalibrationResult r = host::calibrate(v, d, o);
  std::printf(
      "calibrate: rows [0, %zu) of %zu: fit on [0, %zu), held-out validation [%zu, %zu) "
      "(beta_true is not used)\n",
      rows, d.size(), r.fit_end, r.fit_end, rows);
  for (const host::FittedValue& f : r.values) {
    std::printf("  %-30s %14.6g -> %14.6g  (SE %.3g, x%.3f)%s\n", f.name.c_str(), f.start, f.value,
                f.std_error, f.start != 0.0 ? f.value / f.start : 0.0,
                f.at_bound ? "  AT BOUND" : "");
  }
  if (o.fit_stiffness && r.fisher_condition > 0) {
    std::printf("  Fisher information condition (relative to the prior): %.3g, %d iterations\n",
                r.fisher_condition, r.iterations);
  }
  if (o.fit_stiffness && r.heldout_yaw_rms_start > 0) {
    std::printf(
        "  held-out output error: yaw rate RMS %.5f -> %.5f rad/s, a_y RMS %.4f -> %.4f m/s^2\n",
        r.heldout_yaw_rms_start, r.heldout_yaw_rms_fit, r.heldout_ay_rms_start,
        r.heldout_ay_rms_fit);
  }
  if (o.fit_noise && r.heldout_nll_start != 0) {
    std::printf("  held-out innovation NLL/sample: %.4f -> %.4f\n", r.heldout_nll_start,
                r.heldout_nll_fit);
  }
  if (r.refused) {
    throw host::Refusal(fmt::format("calibrate: {} (nothing written)", r.reason));
  }
  host::VehicleFile out = r.vehicle;
  out.name += a.keep_stiffness ? " (noise calibrated)" : " (calibrated)";
  host::write_text_file(a.output, host::to_toml(out));
  std::printf("  -> %s\n", a.output.c_str());
}
}  // namespace

void register_calibrate_command(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Identify cornering stiffness (and inertia, noise) without the sideslip reference; "
      "refuses (exit 1) unsafe drives");
  cmd->add_option("--dataset", args->dataset, "folder in the Stanford text layout")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--vehicle", args->vehicle, "vehicle TOML file (start values)")->required();
  cmd->add_option("--output", args->output, "vehicle TOML file to write (only on success)")
      ->required();
  CLI::Option* fit_fraction =
      cmd->add_option("--fit-fraction", args->fit_fraction,
                      "use the first fraction of rows (default 0.5: rows [0, n/2))");
  // One or the other: a --fit-fraction beside --fit-rows did nothing.
  cmd->add_option("--fit-rows", args->fit_rows, "use rows [0, N) (instead of --fit-fraction)")
      ->check(host::decimal_count())
      ->excludes(fit_fraction);
  cmd->add_option("--validation-fraction", args->validation_fraction,
                  "tail of the used rows held out for validation (default 0.25)")
      ->check(CLI::Range(0.05, 0.5));
  cmd->add_option("--mu", args->road_mu,
                  "road friction for the linear-range check (default 1.0: dry asphalt)")
      ->check(CLI::Range(0.1, 2.0));
  cmd->add_flag("--fit-noise", args->fit_noise,
                "also fit [factor_noise] by maximum likelihood of the innovations (bounded)");
  cmd->add_flag("--fit-offsets", args->fit_offsets,
                "also fit constant steering, yaw-rate and a_y offsets as nuisance parameters");
  cmd->add_flag("--fit-inertia", args->fit_inertia,
                "also fit the yaw inertia J_z (dynamic index J_z/(m lf lr) within [0.6, 1.5])");
  cmd->add_flag("--keep-stiffness", args->keep_stiffness, "do not fit Cf, Cr");
  CLI::Option* max_raise =
      cmd->add_option(
             "--max-rear-stiffness-raise", args->max_rear_stiffness_raise,
             fmt::format("refuse a fitted C_r above R x the start value (default {}; 3: no "
                         "limit beyond the physical bound)",
                         host::CalibrationLimits{}.max_rear_stiffness_raise))
          ->check(CLI::Range(1.0, host::CalibrationPrior{}.stiffness_max_ratio));
  cmd->callback([args, max_raise]() {
    args->max_rear_stiffness_raise_given = max_raise->count() != 0;
    run(*args);
  });
}

}  // namespace sideslip::cli
