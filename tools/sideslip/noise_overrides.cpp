#include <fmt/format.h>

#include "sideslip/commands.hpp"

namespace sideslip::cli {

void add_noise_overrides(CLI::App* cmd, NoiseOverrides* o) {
  cmd->add_option("--sigma-beta-dynamics", o->beta_dynamics_rad,
                  "sigma of the beta-dynamics factor, rad");
  cmd->add_option("--sigma-yaw-rate-dynamics", o->yaw_rate_dynamics_radps,
                  "sigma of the yaw-rate-dynamics factor, rad/s");
  cmd->add_option("--sigma-yaw-rate", o->yaw_rate_meas_radps,
                  "sigma of the yaw-rate observation, rad/s");
  cmd->add_option("--sigma-lateral-accel", o->lateral_accel_mps2,
                  "sigma of the lateral-acceleration factor, m/s^2");
  cmd->add_option("--sigma-initial-prior", o->initial_prior,
                  "sigma of the priors on the first state");
  cmd->add_option("--sigma-window-prior", o->window_prior,
                  "paper mode: sigma of the prior on each window's first state");
}

void apply_noise_overrides(const NoiseOverrides& o, host::VehicleFile* v) {
  auto& n = v->estimator.noise;
  if (o.beta_dynamics_rad) n.beta_dynamics_rad = *o.beta_dynamics_rad;
  if (o.yaw_rate_dynamics_radps) n.yaw_rate_dynamics_radps = *o.yaw_rate_dynamics_radps;
  if (o.yaw_rate_meas_radps) n.yaw_rate_meas_radps = *o.yaw_rate_meas_radps;
  if (o.lateral_accel_mps2) n.lateral_accel_mps2 = *o.lateral_accel_mps2;
  if (o.initial_prior) n.initial_prior = *o.initial_prior;
  if (o.window_prior) n.window_prior = *o.window_prior;
  const core::ParamCheck c = core::validate(n);
  if (!c.ok()) {
    throw host::InputError(fmt::format("option --sigma-*: '{}' {}", c.bad_field, c.reason));
  }
}

}  // namespace sideslip::cli
