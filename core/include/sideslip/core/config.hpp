// Estimator configuration: noise model, input limits, prior handling.
#pragma once

#include <cmath>

#include "sideslip/core/vehicle_params.hpp"

namespace sideslip::core {

// Standard deviations of the factors. Defaults: the authors' released program
// (see the dataset README), which reproduces the paper's figures.
template <typename Scalar>
struct FactorNoise {
  Scalar beta_dynamics_rad{Scalar(4e-3)};
  Scalar yaw_rate_dynamics_radps{Scalar(9e-3)};
  Scalar yaw_rate_meas_radps{Scalar(1e-2)};
  Scalar lateral_accel_mps2{Scalar(7.0)};
  Scalar initial_prior{Scalar(100)};  // sigma of the priors on the very first state
  Scalar window_prior{Scalar(1.0)};   // paper mode: sigma on each window's first state
};

// Range checks applied to every input sample. A value outside is rejected.
template <typename Scalar>
struct InputLimits {
  Scalar min_speed_mps{Scalar(3.0)};  // below: not fused, kinematic beta
  Scalar max_speed_mps{Scalar(120.0)};
  Scalar max_steering_angle_rad{Scalar(1.0)};  // road-wheel
  Scalar max_lateral_accel_mps2{Scalar(60.0)};
  Scalar max_yaw_rate_radps{Scalar(5.0)};
};

enum class PriorMode : unsigned char {
  // As the authors' program: sigma_window prior on each window's first state,
  // centred on the previous estimate; the whole window is re-estimated.
  kPaper,
  // Exact: the state leaving the window is marginalised (Schur complement)
  // into a 2x2 information prior on the next one.
  kMarginal,
};

template <typename Scalar>
struct EstimatorConfig {
  VehicleParams<Scalar> vehicle{};
  FactorNoise<Scalar> noise{};
  InputLimits<Scalar> limits{};
  Scalar sample_period_s{Scalar(0.01)};
  PriorMode prior_mode{PriorMode::kMarginal};
};

namespace detail {
// [1e-9, 1e8): no sensor or model is exact to 1e-9, so a smaller sigma is a unit mistake
// (1e-300 passed "> 0"); a bad noise fit's 1e-5 still loads and is the monitor's to catch.
template <typename Scalar>
bool sigma_ok(Scalar s) {
  return std::isfinite(s) && s >= Scalar(1e-9) && s < Scalar(1e8);
}
}  // namespace detail

template <typename Scalar>
ParamCheck validate(const FactorNoise<Scalar>& n) {
  using detail::sigma_ok;
  if (!sigma_ok(n.beta_dynamics_rad)) return {"beta_dynamics_rad", "sigma must be in [1e-9, 1e8)"};
  if (!sigma_ok(n.yaw_rate_dynamics_radps)) {
    return {"yaw_rate_dynamics_radps", "sigma must be in [1e-9, 1e8)"};
  }
  if (!sigma_ok(n.yaw_rate_meas_radps)) {
    return {"yaw_rate_meas_radps", "sigma must be in [1e-9, 1e8)"};
  }
  if (!sigma_ok(n.lateral_accel_mps2)) {
    return {"lateral_accel_mps2", "sigma must be in [1e-9, 1e8)"};
  }
  if (!sigma_ok(n.initial_prior)) return {"initial_prior", "sigma must be in [1e-9, 1e8)"};
  if (!sigma_ok(n.window_prior)) return {"window_prior", "sigma must be in [1e-9, 1e8)"};
  return {};
}

template <typename Scalar>
ParamCheck validate(const InputLimits<Scalar>& l) {
  if (!(std::isfinite(l.min_speed_mps) && l.min_speed_mps > Scalar(0))) {
    return {"min_speed_mps", "must be finite and > 0 (the model divides by u)"};
  }
  if (!(std::isfinite(l.max_speed_mps) && l.max_speed_mps > l.min_speed_mps)) {
    return {"max_speed_mps", "must be finite and > min_speed_mps"};
  }
  if (!(std::isfinite(l.max_steering_angle_rad) && l.max_steering_angle_rad > Scalar(0) &&
        l.max_steering_angle_rad <= Scalar(1.2))) {
    return {"max_steering_angle_rad", "must be in (0, 1.2] rad"};
  }
  if (!(std::isfinite(l.max_lateral_accel_mps2) && l.max_lateral_accel_mps2 > Scalar(0))) {
    return {"max_lateral_accel_mps2", "must be finite and > 0"};
  }
  if (!(std::isfinite(l.max_yaw_rate_radps) && l.max_yaw_rate_radps > Scalar(0))) {
    return {"max_yaw_rate_radps", "must be finite and > 0"};
  }
  return {};
}

template <typename Scalar>
ParamCheck validate(const EstimatorConfig<Scalar>& c) {
  ParamCheck r = validate(c.vehicle);
  if (!r.ok()) return r;
  r = validate(c.noise);
  if (!r.ok()) return r;
  r = validate(c.limits);
  if (!r.ok()) return r;
  if (!(std::isfinite(c.sample_period_s) && c.sample_period_s > Scalar(0) &&
        c.sample_period_s <= Scalar(1))) {
    return {"sample_period_s", "must be in (0, 1] s"};
  }
  return {};
}

}  // namespace sideslip::core
