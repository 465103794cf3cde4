// The discrete linear single-track model of the paper (forward Euler, eqs. 6a-6d of
// ../shared/paper/sideslip-factor-graph.tex) and its factors (the residuals 7a-7d) as
// whitened residual rows with Jacobians (SymForce-style: fixed-size outputs, each optional).
// Every estimator that uses the linear model takes its factor math from here.
#pragma once

#include "sideslip/core/block2.hpp"
#include "sideslip/core/det_math.hpp"
#include "sideslip/core/types.hpp"
#include "sideslip/core/vehicle_params.hpp"

namespace sideslip::core {

// Speed-independent model coefficients, computed once from the parameters.
template <typename Scalar>
struct ModelConstants {
  Scalar stiffness_sum_over_mass{0};         // (Cf + Cr) / m
  Scalar stiffness_moment_over_mass{0};      // (Cf lf - Cr lr) / m
  Scalar stiffness_moment_over_inertia{0};   // (Cf lf - Cr lr) / Jz
  Scalar stiffness_inertia_over_inertia{0};  // (Cf lf^2 + Cr lr^2) / Jz
  Scalar front_stiffness_over_mass{0};       // Cf / m
  Scalar front_moment_over_inertia{0};       // Cf lf / Jz
  Scalar rear_to_wheelbase{0};               // lr / (lf + lr), for the kinematic beta
  Scalar sample_period_s{0};

  static ModelConstants make(const VehicleParams<Scalar>& p, Scalar dt_s) {
    ModelConstants c;
    const Scalar cf = p.cornering_stiffness_front_npr;
    const Scalar cr = p.cornering_stiffness_rear_npr;
    const Scalar lf = p.cog_to_front_axle_m;
    const Scalar lr = p.cog_to_rear_axle_m;
    c.stiffness_sum_over_mass = (cf + cr) / p.mass_kg;
    c.stiffness_moment_over_mass = (cf * lf - cr * lr) / p.mass_kg;
    c.stiffness_moment_over_inertia = (cf * lf - cr * lr) / p.yaw_inertia_kgm2;
    c.stiffness_inertia_over_inertia = (cf * lf * lf + cr * lr * lr) / p.yaw_inertia_kgm2;
    c.front_stiffness_over_mass = cf / p.mass_kg;
    c.front_moment_over_inertia = cf * lf / p.yaw_inertia_kgm2;
    c.rear_to_wheelbase = lr / (lf + lr);
    c.sample_period_s = dt_s;
    return c;
  }
};

// x_k = F x_{k-1} + G delta_{k-1}, evaluated at u_{k-1} (paper eqs. 6a, 6b).
template <typename Scalar>
struct Transition {
  Mat2<Scalar> f;
  Vec2<Scalar> g;
};

template <typename Scalar>
Transition<Scalar> discrete_transition(const ModelConstants<Scalar>& c, Scalar speed_mps) {
  const Scalar dt = c.sample_period_s;
  const Scalar inv_u = Scalar(1) / speed_mps;
  Transition<Scalar> t;
  t.f(0, 0) = Scalar(1) - dt * c.stiffness_sum_over_mass * inv_u;
  t.f(0, 1) = -dt * (c.stiffness_moment_over_mass * inv_u * inv_u + Scalar(1));
  t.f(1, 0) = -dt * c.stiffness_moment_over_inertia;
  t.f(1, 1) = Scalar(1) - dt * c.stiffness_inertia_over_inertia * inv_u;
  t.g(0) = dt * c.front_stiffness_over_mass * inv_u;
  t.g(1) = dt * c.front_moment_over_inertia;
  return t;
}

// One step of the model: F x + G delta (eqs. 6a, 6b), the prediction the Kalman filter and
// the calibration's simulation share.
template <typename Scalar>
Vec2<Scalar> predict_state(const Transition<Scalar>& t, const Vec2<Scalar>& x,
                           Scalar steering_rad) {
  const Vec2<Scalar> fx = mul(t.f, x);
  Vec2<Scalar> next;
  next(0) = fx(0) + t.g(0) * steering_rad;
  next(1) = fx(1) + t.g(1) * steering_rad;
  return next;
}

// Predicted lateral acceleration a_y = h x + (Cf/m) delta at u_k (paper eq. 6d).
template <typename Scalar>
RowVec2<Scalar> lateral_accel_row(const ModelConstants<Scalar>& c, Scalar speed_mps) {
  RowVec2<Scalar> h;
  h(0) = -c.stiffness_sum_over_mass;
  h(1) = -c.stiffness_moment_over_mass / speed_mps;
  return h;
}

// Kinematic (zero-slip-tyre) sideslip: atan(lr tan(delta) / L).
template <typename Scalar>
Scalar kinematic_beta(const ModelConstants<Scalar>& c, Scalar steering_angle_rad) {
  return det_atan(c.rear_to_wheelbase * det_tan(steering_angle_rad));
}

// ---- Factors: whitened residuals e/sigma and their Jacobians -----------------

// Dynamics factor k-1 -> k (paper residuals 7a, 7b), whitened by sigma_beta, sigma_r.
template <typename Scalar>
void dynamics_factor(const ModelConstants<Scalar>& c, const Vec2<Scalar>& x_prev,
                     const Vec2<Scalar>& x_next, Scalar speed_prev_mps, Scalar steering_prev_rad,
                     Scalar sigma_beta_rad, Scalar sigma_yaw_rate_radps, Vec2<Scalar>* residual,
                     Mat2<Scalar>* jac_prev, Mat2<Scalar>* jac_next) {
  const Transition<Scalar> t = discrete_transition(c, speed_prev_mps);
  const Scalar w0 = Scalar(1) / sigma_beta_rad;
  const Scalar w1 = Scalar(1) / sigma_yaw_rate_radps;
  if (residual != nullptr) {
    // x_next - F x - G delta in this order, not x_next - predict_state(): the rounding of this
    // residual is part of the ECU's bit-exact output frames (tests/cross/expected/).
    const Vec2<Scalar> pred = mul(t.f, x_prev);
    (*residual)(0) = w0 * (x_next(0) - pred(0) - t.g(0) * steering_prev_rad);
    (*residual)(1) = w1 * (x_next(1) - pred(1) - t.g(1) * steering_prev_rad);
  }
  if (jac_prev != nullptr) {
    (*jac_prev)(0, 0) = -w0 * t.f(0, 0);
    (*jac_prev)(0, 1) = -w0 * t.f(0, 1);
    (*jac_prev)(1, 0) = -w1 * t.f(1, 0);
    (*jac_prev)(1, 1) = -w1 * t.f(1, 1);
  }
  if (jac_next != nullptr) {
    *jac_next = diag2(w0, w1);
  }
}

// Yaw-rate observation (paper residual 7c): e = r_measured - r_k.
template <typename Scalar>
void yaw_rate_factor(const Vec2<Scalar>& x, Scalar yaw_rate_meas_radps, Scalar sigma_radps,
                     Scalar* residual, RowVec2<Scalar>* jac) {
  const Scalar w = Scalar(1) / sigma_radps;
  if (residual != nullptr) *residual = w * (yaw_rate_meas_radps - x(1));
  if (jac != nullptr) {
    (*jac)(0) = Scalar(0);
    (*jac)(1) = -w;
  }
}

// Lateral-acceleration factor (paper residual 7d):
// e = a_y + (Cf+Cr)/m beta + (Cf lf - Cr lr)/(m u) r - Cf/m delta.
template <typename Scalar>
void lateral_accel_factor(const ModelConstants<Scalar>& c, const Vec2<Scalar>& x,
                          Scalar lateral_accel_mps2, Scalar speed_mps, Scalar steering_rad,
                          Scalar sigma_mps2, Scalar* residual, RowVec2<Scalar>* jac) {
  const Scalar w = Scalar(1) / sigma_mps2;
  const RowVec2<Scalar> h = lateral_accel_row(c, speed_mps);
  if (residual != nullptr) {
    *residual = w * (lateral_accel_mps2 - h(0) * x(0) - h(1) * x(1) -
                     c.front_stiffness_over_mass * steering_rad);
  }
  if (jac != nullptr) {
    (*jac)(0) = -w * h(0);
    (*jac)(1) = -w * h(1);
  }
}

// Prior on one state with independent sigmas: e = (x - mean) / sigma.
template <typename Scalar>
void prior_factor(const Vec2<Scalar>& x, const Vec2<Scalar>& mean, Scalar sigma_beta_rad,
                  Scalar sigma_yaw_rate_radps, Vec2<Scalar>* residual, Mat2<Scalar>* jac) {
  const Scalar w0 = Scalar(1) / sigma_beta_rad;
  const Scalar w1 = Scalar(1) / sigma_yaw_rate_radps;
  if (residual != nullptr) {
    (*residual)(0) = w0 * (x(0) - mean(0));
    (*residual)(1) = w1 * (x(1) - mean(1));
  }
  if (jac != nullptr) *jac = diag2(w0, w1);
}

}  // namespace sideslip::core
