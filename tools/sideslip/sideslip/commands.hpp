// Subcommands of the `sideslip` CLI; each lives in its own cmd_*.cpp.
#pragma once

#include <optional>

#include <CLI/CLI.hpp>

#include "host/run_estimators.hpp"
#include "host/vehicle_file.hpp"

namespace sideslip::cli {

void register_estimate_command(CLI::App& app);
void register_eval_command(CLI::App& app);
void register_convert_command(CLI::App& app);
void register_dbc_command(CLI::App& app);
void register_log_command(CLI::App& app);
void register_replay_command(CLI::App& app);  // Linux (SocketCAN) builds only
void register_simulate_command(CLI::App& app);
void register_calibrate_command(CLI::App& app);
void register_consistency_command(CLI::App& app);
void register_tune_command(CLI::App& app);
void register_zoo_command(CLI::App& app);
void register_report_command(CLI::App& app);

// --sigma-* options that override the vehicle file's [factor_noise].
struct NoiseOverrides {
  std::optional<double> beta_dynamics_rad;
  std::optional<double> yaw_rate_dynamics_radps;
  std::optional<double> yaw_rate_meas_radps;
  std::optional<double> lateral_accel_mps2;
  std::optional<double> initial_prior;
  std::optional<double> window_prior;
};

void add_noise_overrides(CLI::App* cmd, NoiseOverrides* o);
// Applies the overrides and re-validates (throws InputError naming the option).
void apply_noise_overrides(const NoiseOverrides& o, host::VehicleFile* v);

// --tyre-mu, --gn-iterations, --stiffness-walk, ... of the saturating-tyre smoother
// (core/nonlinear_smoother.hpp): each overrides the vehicle file's [nonlinear] key.
struct SaturatingOverrides {
  std::optional<double> tyre_mu;
  std::optional<int> gauss_newton_iterations;
  std::optional<double> stiffness_walk;
  std::optional<double> stiffness_initial;
  std::optional<double> lateral_accel_gain;
  std::optional<double> force_error_fraction;
  std::optional<double> force_error_quadratic;
};
void add_saturating_options(CLI::App* cmd, SaturatingOverrides* o);
// Refuses (InputError naming the options given) saturating-tyre options where no saturating
// smoother runs, and --stiffness-walk / --stiffness-initial where the adaptive one does not:
// they were ignored, so `estimate --estimator fgls --tyre-mu 0.3` ran fgls unchanged.
// saturating_hint / adaptive_hint say where they work ("--estimator nonlinear, adaptive or
// blend", "--estimator adaptive").
void check_saturating_options_used(const SaturatingOverrides& o, bool saturating_runs,
                                   bool adaptive_runs, const char* saturating_hint,
                                   const char* adaptive_hint);

// The vehicle files of one run: `linear` for every estimator but the saturating one, which runs
// with `saturating` ([nonlinear]'s factor noise); the --sigma-* overrides apply to both.
struct RunVehicles {
  host::VehicleFile linear;
  host::VehicleFile saturating;
  const host::VehicleFile& for_run(const host::RunOptions& o) const {
    // The blend's saturating smoother takes [nonlinear]'s noise; its Kalman filter reads [kalman].
    return o.kind == host::EstimatorKind::kSaturating || o.kind == host::EstimatorKind::kBlend
               ? saturating
               : linear;
  }
};
RunVehicles load_run_vehicles(const std::string& path, const NoiseOverrides& noise);
// The saturating run: [nonlinear]'s settings, then the command-line overrides.
host::RunOptions saturating_run(const host::VehicleFile& v, const SaturatingOverrides& o,
                                bool adapt_stiffness, std::size_t lag, std::size_t window);

}  // namespace sideslip::cli
