// sideslip calibrate: cornering stiffness (and optionally factor noise) from a
// drive without the sideslip reference; fitted on the first rows only.
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "host/calibration.hpp"
#include "host/csv_output.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

namespace {
struct CalibrateArgs {
  std::string dataset;
  std::string vehicle;
  std::string output;
  double fit_fraction = 0.5;
  std::optional<std::size_t> fit_rows;
  bool fit_noise = false;
  bool keep_stiffness = false;
  bool fit_offsets = false;
  bool fit_inertia = false;
};

void run(const CalibrateArgs& a) {
  host::VehicleFile v = host::load_vehicle_file(a.vehicle);
  const host::Dataset d = host::load_dataset(a.dataset);
  if (!(a.fit_fraction > 0.0 && a.fit_fraction <= 1.0)) {
    throw host::InputError(
        fmt::format("option --fit-fraction: {} is outside (0, 1]", a.fit_fraction));
  }
  // Default: the first half [0, n/2), exactly the evaluation's first span.
  std::size_t rows =
      a.fit_fraction == 0.5
          ? d.size() / 2
          : static_cast<std::size_t>(std::floor(a.fit_fraction * static_cast<double>(d.size())));
  if (a.fit_rows) rows = *a.fit_rows;
  if (rows < 100 || rows > d.size()) {
    throw host::InputError(fmt::format(
        "option --fit-rows: {} is outside 100..{} (rows of the drive)", rows, d.size()));
  }
  std::printf("calibrate: fitting on rows [0, %zu) of %zu (beta_true is not used)\n", rows,
              d.size());
  if (!a.keep_stiffness) {
    const host::StiffnessFit f =
        host::fit_cornering_stiffness(v, d, 0, rows, a.fit_offsets, a.fit_inertia);
    std::printf(
        "  output error: Cf %.1f -> %.1f N/rad (x%.3f), Cr %.1f -> %.1f N/rad (x%.3f), %d "
        "iterations%s\n",
        v.estimator.vehicle.cornering_stiffness_front_npr, f.cf_npr,
        f.cf_npr / v.estimator.vehicle.cornering_stiffness_front_npr,
        v.estimator.vehicle.cornering_stiffness_rear_npr, f.cr_npr,
        f.cr_npr / v.estimator.vehicle.cornering_stiffness_rear_npr, f.iterations,
        f.converged ? "" : " (iteration limit)");
    std::printf("  residual RMS: yaw rate %.5f -> %.5f rad/s, a_y %.4f -> %.4f m/s^2\n",
                f.initial_yaw_rate_rms_radps, f.yaw_rate_rms_radps,
                f.initial_lateral_accel_rms_mps2, f.lateral_accel_rms_mps2);
    if (a.fit_offsets) {
      std::printf(
          "  offsets (nuisance, not written): steering %.5f rad, yaw rate %.5f rad/s, a_y %.4f "
          "m/s^2\n",
          f.steering_offset_rad, f.yaw_rate_offset_radps, f.lateral_accel_offset_mps2);
    }
    if (a.fit_inertia) {
      std::printf("  yaw inertia: %.1f -> %.1f kg m^2\n", v.estimator.vehicle.yaw_inertia_kgm2,
                  f.yaw_inertia_kgm2);
      v.estimator.vehicle.yaw_inertia_kgm2 = f.yaw_inertia_kgm2;
    }
    v.estimator.vehicle.cornering_stiffness_front_npr = f.cf_npr;
    v.estimator.vehicle.cornering_stiffness_rear_npr = f.cr_npr;
  }
  if (a.fit_noise) {
    const host::NoiseFit n = host::fit_factor_noise(v, d, 0, rows);
    std::printf(
        "  innovation ML (%d evaluations, NLL/sample %.4f -> %.4f): sigma_beta_dyn %.3e rad, "
        "sigma_r_dyn %.3e rad/s, sigma_yaw %.3e rad/s, sigma_ay %.3e m/s^2\n",
        n.evaluations, n.initial_neg_log_likelihood, n.neg_log_likelihood,
        n.noise.beta_dynamics_rad, n.noise.yaw_rate_dynamics_radps, n.noise.yaw_rate_meas_radps,
        n.noise.lateral_accel_mps2);
    v.estimator.noise = n.noise;
  }
  v.name += a.keep_stiffness ? " (noise calibrated)" : " (calibrated)";
  host::write_text_file(a.output, host::to_toml(v));
  std::printf("  -> %s\n", a.output.c_str());
}
}  // namespace

void register_calibrate_command(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Identify cornering stiffness (and noise) without the sideslip reference");
  cmd->add_option("--dataset", args->dataset, "folder in the Stanford text layout")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--vehicle", args->vehicle, "vehicle TOML file (start values)")->required();
  cmd->add_option("--output", args->output, "vehicle TOML file to write")->required();
  cmd->add_option("--fit-fraction", args->fit_fraction,
                  "fit on the first fraction of rows (default 0.5: rows [0, n/2))");
  cmd->add_option("--fit-rows", args->fit_rows, "fit on rows [0, N) (overrides --fit-fraction)");
  cmd->add_flag("--fit-noise", args->fit_noise,
                "also fit [factor_noise] by maximum likelihood of the innovations");
  cmd->add_flag("--fit-offsets", args->fit_offsets,
                "also fit constant steering, yaw-rate and a_y offsets as nuisance parameters");
  cmd->add_flag("--fit-inertia", args->fit_inertia, "also fit the yaw inertia J_z");
  cmd->add_flag("--keep-stiffness", args->keep_stiffness, "do not fit Cf, Cr");
  cmd->callback([args]() { run(*args); });
}

}  // namespace sideslip::cli
