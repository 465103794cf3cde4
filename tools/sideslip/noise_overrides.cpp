#include <string>
#include <vector>

#include <fmt/format.h>

#include "host/cli_count.hpp"
#include "host/saturating_settings.hpp"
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

void add_saturating_options(CLI::App* cmd, SaturatingOverrides* o) {
  cmd->add_option(
         "--tyre-mu", o->tyre_mu,
         "saturating tyres: peak force / static axle load, both axles (default: [nonlinear] "
         "tyre_mu, else [tyre] mu)")
      ->check(host::finite_range(0.05, 3.0));  // [tyre] mu's range; NaN passed a Range
  cmd->add_option("--gn-iterations", o->gauss_newton_iterations,
                  "saturating tyres: Gauss-Newton iterations per step (1..8)")
      ->check(host::decimal_count())
      ->check(CLI::Range(1, 8));
  cmd->add_option("--stiffness-walk", o->stiffness_walk,
                  "adaptive: sigma of the stiffness-scale random walk per sample")
      ->check(CLI::Range(1e-9, 1.0));
  cmd->add_option("--stiffness-initial", o->stiffness_initial,
                  "adaptive: sigma of the prior on the stiffness scales (mean 1)")
      ->check(CLI::Range(1e-6, 10.0));
  cmd->add_option("--ay-gain", o->lateral_accel_gain,
                  "saturating tyres: accelerometer reading / true a_y (body roll), 0.5..2")
      ->check(CLI::Range(0.5, 2.0));
  cmd->add_option("--force-error", o->force_error_fraction,
                  "saturating tyres: axle-force model error as a fraction of the force (factor "
                  "sigmas grow with |a_y|), 0..1")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--force-error-quadratic", o->force_error_quadratic,
                  "saturating tyres: model error k2 a_y^2 / g added to --force-error's k1 |a_y|, "
                  "0..1")
      ->check(CLI::Range(0.0, 1.0));
}

void check_saturating_options_used(const SaturatingOverrides& o, bool saturating_runs,
                                   bool adaptive_runs, const char* saturating_hint,
                                   const char* adaptive_hint) {
  const auto refuse = [](const std::vector<const char*>& given, const char* what,
                         const char* hint) {
    if (given.empty()) return;
    std::string names;
    for (const char* g : given) names += (names.empty() ? "" : ", ") + std::string(g);
    throw host::InputError(fmt::format("option{} {}: for {}, only with {} (elsewhere ignored)",
                                       given.size() > 1 ? "s" : "", names, what, hint));
  };
  std::vector<const char*> given;
  if (!saturating_runs) {
    if (o.tyre_mu) given.push_back("--tyre-mu");
    if (o.gauss_newton_iterations) given.push_back("--gn-iterations");
    if (o.lateral_accel_gain) given.push_back("--ay-gain");
    if (o.force_error_fraction) given.push_back("--force-error");
    if (o.force_error_quadratic) given.push_back("--force-error-quadratic");
    refuse(given, "the saturating-tyre smoother", saturating_hint);
  }
  given.clear();
  if (!adaptive_runs) {
    if (o.stiffness_walk) given.push_back("--stiffness-walk");
    if (o.stiffness_initial) given.push_back("--stiffness-initial");
    refuse(given, "the adaptive smoother's online stiffness", adaptive_hint);
  }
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

RunVehicles load_run_vehicles(const std::string& path, const NoiseOverrides& noise) {
  RunVehicles v;
  v.linear = host::load_vehicle_file(path);
  v.saturating = host::saturating_vehicle(v.linear);
  apply_noise_overrides(noise, &v.linear);
  apply_noise_overrides(noise, &v.saturating);
  return v;
}

host::RunOptions saturating_run(const host::VehicleFile& v, const SaturatingOverrides& o,
                                bool adapt_stiffness, std::size_t lag, std::size_t window) {
  host::RunOptions r = host::saturating_run(v, adapt_stiffness, lag, window);
  host::SaturatingOptions& s = r.saturating;
  if (o.tyre_mu) s.tyre_mu = o.tyre_mu;
  if (o.gauss_newton_iterations) s.gauss_newton_iterations = *o.gauss_newton_iterations;
  if (o.stiffness_walk) s.stiffness_walk = *o.stiffness_walk;
  if (o.stiffness_initial) s.stiffness_initial = *o.stiffness_initial;
  if (o.lateral_accel_gain) s.lateral_accel_gain = *o.lateral_accel_gain;
  if (o.force_error_fraction) s.force_error_fraction = *o.force_error_fraction;
  if (o.force_error_quadratic) s.force_error_quadratic = *o.force_error_quadratic;
  return r;
}

}  // namespace sideslip::cli
