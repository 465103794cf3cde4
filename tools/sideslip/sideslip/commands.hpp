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
// --tyre-mu, --gn-iterations, --stiffness-walk, --stiffness-initial of the
// saturating-tyre smoother (core/nonlinear_smoother.hpp).
void add_saturating_options(CLI::App* cmd, host::SaturatingOptions* o);
// Applies the overrides and re-validates (throws InputError naming the option).
void apply_noise_overrides(const NoiseOverrides& o, host::VehicleFile* v);

}  // namespace sideslip::cli
