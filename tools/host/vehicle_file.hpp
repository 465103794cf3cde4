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
// Any unknown key, missing required key, wrong type or non-physical value is
// an error naming FILE:LINE and the key.
#pragma once

#include <filesystem>
#include <string>

#include "host/errors.hpp"
#include "sideslip/core/config.hpp"
#include "sideslip/core/kalman_filter.hpp"

namespace sideslip::host {

struct VehicleFile {
  std::string name;
  core::EstimatorConfig<double> estimator{};
  core::KalmanConfig<double> kalman{};
};

VehicleFile load_vehicle_file(const std::filesystem::path& file);

// Parses TOML text (file_label is used in messages).
VehicleFile parse_vehicle_toml(const std::string& text, const std::string& file_label);

// Serialises to TOML accepted by parse_vehicle_toml (round-trip exact).
std::string to_toml(const VehicleFile& v);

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
  return o;
}

}  // namespace sideslip::host
