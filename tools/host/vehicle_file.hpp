// Vehicle files (TOML, SI units): vehicle parameters plus estimator tuning.
//
//   name = "..."                       (optional)
//   sample_period_s = 0.01             (optional, default 0.01)
//   [vehicle]                          (required; every key required)
//   mass_kg, yaw_inertia_kgm2, cog_to_front_axle_m, cog_to_rear_axle_m,
//   cornering_stiffness_front_npr, cornering_stiffness_rear_npr, steering_ratio
//   [factor_noise]                     (optional; defaults = the authors' program)
//   beta_dynamics_rad, yaw_rate_dynamics_radps, yaw_rate_meas_radps,
//   lateral_accel_mps2, initial_prior, window_prior
//   [limits]                           (optional)
//   min_speed_mps, max_speed_mps, max_steering_angle_rad,
//   max_lateral_accel_mps2, max_yaw_rate_radps
//   [kalman]                           (optional; defaults = the authors' tuning)
//   process_noise = "steering" | "diagonal", steering_noise_rad,
//   beta_process_rad, yaw_rate_process_radps, lateral_accel_meas_mps2,
//   yaw_rate_meas_radps, initial_sigma
//   [tyre]                             (optional; required by `sideslip simulate`)
//   front_b, front_c, front_e, front_mu, rear_b, rear_c, rear_e, rear_mu
//     Pacejka Magic Formula per axle: F = D sin(C atan(B a - E (B a - atan(B a)))),
//     D = mu Fz (Fz = axle load incl. longitudinal load transfer); every key required.
//   [simulation]                       (optional; simulator settings, defaults below)
//   cog_height_m (0.55), roll_gradient_radpmps2 (0: quasi-static roll angle per m/s^2
//   of a_y; the accelerometer then reads a_y cos(phi) + g sin(phi)),
//   integration_step_s (0.001, RK4; must divide sample_period_s),
//   steering_rate_limit_radps (1.0, road-wheel), seed (1, integer >= 0)
//   [sensors]                          (optional; defaults = no sensor errors)
//   for S in speed (_mps), lateral_accel (_mps2), yaw_rate (_radps), steering (_rad,
//   road-wheel): S_noise_U (white Gaussian sigma), S_bias_U, S_quantum_U (0 = none),
//   S_delay_s (transport delay), S_cycle_s (sensor cycle time, sample-and-hold)
//   [nonlinear]                        (optional; the saturating-tyre smoother of
//                                       estimate/eval/consistency --nonlinear/--adaptive)
//   tyre_mu (default: [tyre] front_mu / rear_mu), gauss_newton_iterations (3, 1..8),
//   lateral_accel_gain (1, 0.5..2), force_error_fraction (0, 0..1),
//   force_error_quadratic (0, 0..1), stiffness_walk (1e-4, adaptive), stiffness_initial
//   (0.1, adaptive), and its own factor noise beta_dynamics_rad, yaw_rate_dynamics_radps,
//   yaw_rate_meas_radps, lateral_accel_mps2, initial_prior, window_prior (default: the
//   [factor_noise] values).
//   [ay_offset]                        (optional; the 3-state smoother of estimate/eval
//                                       --ay-offset / --ay-offset-walk)
//   offset_walk_mps2 (1e-3, 1e-9..10: sigma of the a_y offset's random walk per sample),
//   offset_initial_mps2 (1, 1e-6..100: sigma of its prior).
//   [monitor]                          (optional; the consistency monitor's model band)
//   model_sigma_base_rad (0.002, 0..1.5), model_sigma_rear_slip_fraction (0.3, 0..10).
//   [blend]                            (optional; estimate --estimator blend)
//   linear_weight (0.8, 0..1: the Kalman filter's weight w0, core/model_blend.hpp),
//   sigma_power (0; 0, 1, 2 or 3: how the weight follows the two models' sigma, 0 fixed).
//   docs/settings.md documents every key.
// Any unknown key, missing required key, wrong type or non-physical value is
// an error naming FILE:LINE and the key.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "host/errors.hpp"
#include "sideslip/core/config.hpp"
#include "sideslip/core/kalman_filter.hpp"
#include "sideslip/core/model_blend.hpp"
#include "sideslip/core/offset_smoother.hpp"

namespace sideslip::host {

// Pacejka Magic Formula coefficients of one axle (lateral force vs slip angle).
struct TyreAxle {
  double b{0};   // stiffness factor, 1/rad
  double c{0};   // shape factor
  double e{0};   // curvature factor (<= 1)
  double mu{0};  // peak friction coefficient: D = mu Fz
};

struct TyreModel {
  TyreAxle front{};
  TyreAxle rear{};
};

struct SimulationSettings {
  double cog_height_m{0.55};
  double roll_gradient_radpmps2{0.0};
  double integration_step_s{0.001};
  double steering_rate_limit_radps{1.0};
  double seed{1.0};  // integer-valued
};

// One sensor signal: value = quantise(truth(t - delay) + bias + N(0, noise^2)),
// refreshed every cycle_s and held in between.
struct SensorChannel {
  double noise{0};
  double bias{0};
  double quantum{0};
  double delay_s{0};
  double cycle_s{0.01};
};

struct SensorSettings {
  SensorChannel speed{};
  SensorChannel lateral_accel{};
  SensorChannel yaw_rate{};
  SensorChannel steering{};
};

// [nonlinear]: settings of the saturating-tyre smoother (core/nonlinear_smoother.hpp).
struct NonlinearSettings {
  std::optional<double> tyre_mu;      // peak force / static axle load; default [tyre] mu
  double gauss_newton_iterations{3};  // integer 1..8
  double lateral_accel_gain{1.0};     // accelerometer reading / true a_y (body roll)
  double force_error_fraction{0.0};   // model mismatch k1: sigma grows with |a_y|
  double force_error_quadratic{0.0};  // model mismatch k2: sigma grows with a_y^2 / g
  double stiffness_walk{1e-4};        // adaptive: stiffness-scale random walk per sample
  double stiffness_initial{0.1};      // adaptive: prior sigma on the scales (mean 1)
  core::FactorNoise<double> noise{};  // its factor noise (default: [factor_noise])
};

// The model band a vehicle file states (core::ConsistencyMonitorConfig's two fields).
struct ModelBand {
  double base_rad{core::ConsistencyMonitorConfig<double>{}.model_sigma_base_rad};
  double rear_slip_fraction{
      core::ConsistencyMonitorConfig<double>{}.model_sigma_rear_slip_fraction};
};

struct VehicleFile {
  std::string name;
  core::EstimatorConfig<double> estimator{};
  core::KalmanConfig<double> kalman{};
  bool has_tyre{false};
  TyreModel tyre{};
  bool has_simulation{false};
  SimulationSettings simulation{};
  bool has_sensors{false};
  SensorSettings sensors{};
  bool has_nonlinear{false};
  NonlinearSettings nonlinear{};
  bool has_ay_offset{false};
  core::OffsetNoise<double> ay_offset{};  // [ay_offset]: the 3-state smoother's settings
  // [monitor]: the consistency monitor's model band for this file's parameter error
  // (docs/consistency-monitor.md, section 4); absent: the core's defaults, for a user's file.
  bool has_model_band{false};
  ModelBand model_band{};
  // [monitor] road_mu: the believed road friction, arming the monitor's friction gate
  // (docs/consistency-monitor.md, section 5); absent: the gate off. Written in [monitor].
  std::optional<double> road_mu;
  // [blend]: the blend's weight for this car (absent: core::BlendConfig's, chosen on the zoo).
  bool has_blend{false};
  double blend_linear_weight{core::BlendConfig<double>{}.linear_weight};
  int blend_sigma_power{core::BlendConfig<double>{}.sigma_power};
};

VehicleFile load_vehicle_file(const std::filesystem::path& file);

// Parses TOML text (file_label is used in messages).
VehicleFile parse_vehicle_toml(const std::string& text, const std::string& file_label);

// Serialises to TOML accepted by parse_vehicle_toml (round-trip exact).
std::string to_toml(const VehicleFile& v);

// The file's [monitor] band and road friction onto a monitor's settings (absent: left at the
// core's defaults, the friction gate off).
template <typename Scalar>
void apply_file_model_band(const VehicleFile& v, core::ConsistencyMonitorConfig<Scalar>* mc) {
  if (v.road_mu) mc->friction_mu = static_cast<Scalar>(*v.road_mu);
  if (!v.has_model_band) return;
  mc->model_sigma_base_rad = static_cast<Scalar>(v.model_band.base_rad);
  mc->model_sigma_rear_slip_fraction = static_cast<Scalar>(v.model_band.rear_slip_fraction);
}

template <typename Scalar>
core::EstimatorConfig<Scalar> estimator_config_as(const core::EstimatorConfig<double>& c) {
  core::EstimatorConfig<Scalar> o;
  auto s = [](double x) { return static_cast<Scalar>(x); };
  o.vehicle.mass_kg = s(c.vehicle.mass_kg);
  o.vehicle.yaw_inertia_kgm2 = s(c.vehicle.yaw_inertia_kgm2);
  o.vehicle.cog_to_front_axle_m = s(c.vehicle.cog_to_front_axle_m);
  o.vehicle.cog_to_rear_axle_m = s(c.vehicle.cog_to_rear_axle_m);
  o.vehicle.cornering_stiffness_front_npr = s(c.vehicle.cornering_stiffness_front_npr);
  o.vehicle.cornering_stiffness_rear_npr = s(c.vehicle.cornering_stiffness_rear_npr);
  o.vehicle.steering_ratio = s(c.vehicle.steering_ratio);
  o.noise.beta_dynamics_rad = s(c.noise.beta_dynamics_rad);
  o.noise.yaw_rate_dynamics_radps = s(c.noise.yaw_rate_dynamics_radps);
  o.noise.yaw_rate_meas_radps = s(c.noise.yaw_rate_meas_radps);
  o.noise.lateral_accel_mps2 = s(c.noise.lateral_accel_mps2);
  o.noise.initial_prior = s(c.noise.initial_prior);
  o.noise.window_prior = s(c.noise.window_prior);
  o.limits.min_speed_mps = s(c.limits.min_speed_mps);
  o.limits.max_speed_mps = s(c.limits.max_speed_mps);
  o.limits.max_steering_angle_rad = s(c.limits.max_steering_angle_rad);
  o.limits.max_lateral_accel_mps2 = s(c.limits.max_lateral_accel_mps2);
  o.limits.max_yaw_rate_radps = s(c.limits.max_yaw_rate_radps);
  o.sample_period_s = s(c.sample_period_s);
  o.prior_mode = c.prior_mode;
  return o;
}

template <typename Scalar>
core::KalmanConfig<Scalar> kalman_config_as(const core::KalmanConfig<double>& k) {
  core::KalmanConfig<Scalar> o;
  o.process_noise = k.process_noise;
  o.steering_noise_rad = static_cast<Scalar>(k.steering_noise_rad);
  o.beta_process_rad = static_cast<Scalar>(k.beta_process_rad);
  o.yaw_rate_process_radps = static_cast<Scalar>(k.yaw_rate_process_radps);
  o.lateral_accel_meas_mps2 = static_cast<Scalar>(k.lateral_accel_meas_mps2);
  o.yaw_rate_meas_radps = static_cast<Scalar>(k.yaw_rate_meas_radps);
  o.initial_sigma = static_cast<Scalar>(k.initial_sigma);
  const core::ConsistencyMonitorConfig<double>& m = k.monitor;
  o.monitor.enabled = m.enabled;
  o.monitor.nis_window_samples = m.nis_window_samples;
  o.monitor.nis_z = static_cast<Scalar>(m.nis_z);
  o.monitor.beta_bound_base_rad = static_cast<Scalar>(m.beta_bound_base_rad);
  o.monitor.beta_bound_per_g_rad = static_cast<Scalar>(m.beta_bound_per_g_rad);
  o.monitor.beta_drift_margin_rad = static_cast<Scalar>(m.beta_drift_margin_rad);
  o.monitor.beta_drift_fraction = static_cast<Scalar>(m.beta_drift_fraction);
  o.monitor.beta_drift_fraction_outward = static_cast<Scalar>(m.beta_drift_fraction_outward);
  o.monitor.mismatch_sigma_floor_rad = static_cast<Scalar>(m.mismatch_sigma_floor_rad);
  o.monitor.mismatch_sigma_fraction = static_cast<Scalar>(m.mismatch_sigma_fraction);
  o.monitor.model_sigma_base_rad = static_cast<Scalar>(m.model_sigma_base_rad);
  o.monitor.model_sigma_rear_slip_fraction = static_cast<Scalar>(m.model_sigma_rear_slip_fraction);
  o.monitor.friction_mu = static_cast<Scalar>(m.friction_mu);
  o.monitor.friction_utilisation = static_cast<Scalar>(m.friction_utilisation);
  o.monitor.friction_hold_samples = m.friction_hold_samples;
  return o;
}

}  // namespace sideslip::host
