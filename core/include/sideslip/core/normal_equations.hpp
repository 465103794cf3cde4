// Normal-equation contributions of one fused sample, built from the whitened
// factor rows (bicycle_model.hpp). The problem is linear, so each factor is
// linearised at x = 0: residual e(x) = J x + e0, contributing J^T J to the
// information and -J^T e0 to the right-hand side.
#pragma once

#include "sideslip/core/bicycle_model.hpp"
#include "sideslip/core/config.hpp"
#include "sideslip/core/input_gate.hpp"

namespace sideslip::core {

template <typename Scalar>
struct SampleTerms {
  Mat2<Scalar> meas_info;  // yaw-rate + lateral-acceleration factors on x_k
  Vec2<Scalar> meas_rhs;
  Mat2<Scalar> dyn_info_prev;  // dynamics k -> k+1, block (k, k)
  Mat2<Scalar> dyn_cross;      // dynamics k -> k+1, block (k+1, k)
  Vec2<Scalar> dyn_rhs_prev;   // dynamics k -> k+1, rhs of x_k
  Vec2<Scalar> dyn_rhs_next;   // dynamics k -> k+1, rhs of x_{k+1}
};

namespace detail {
template <typename Scalar>
void add_row(const RowVec2<Scalar>& j, Scalar e0, Mat2<Scalar>* info, Vec2<Scalar>* rhs) {
  (*info)(0, 0) += j(0) * j(0);
  (*info)(1, 0) += j(1) * j(0);
  (*info)(0, 1) = (*info)(1, 0);
  (*info)(1, 1) += j(1) * j(1);
  (*rhs)(0) -= j(0) * e0;
  (*rhs)(1) -= j(1) * e0;
}
}  // namespace detail

// Information of the dynamics factor on x_{k+1}: J_next^T J_next, constant.
template <typename Scalar>
Mat2<Scalar> dynamics_info_next(const FactorNoise<Scalar>& n) {
  const Scalar w0 = Scalar(1) / n.beta_dynamics_rad;
  const Scalar w1 = Scalar(1) / n.yaw_rate_dynamics_radps;
  return diag2(w0 * w0, w1 * w1);
}

template <typename Scalar>
SampleTerms<Scalar> sample_terms(const ModelConstants<Scalar>& c, const FactorNoise<Scalar>& n,
                                 const GatedSample<Scalar>& gs) {
  const Sample<Scalar>& s = gs.sample;
  const Vec2<Scalar> zero = zero_vec2<Scalar>();
  SampleTerms<Scalar> t;
  t.meas_info = zero2<Scalar>();
  t.meas_rhs = zero;
  if (gs.use_yaw_rate) {
    Scalar e0;
    RowVec2<Scalar> j;
    yaw_rate_factor(zero, s.yaw_rate_radps, n.yaw_rate_meas_radps, &e0, &j);
    detail::add_row(j, e0, &t.meas_info, &t.meas_rhs);
  }
  if (gs.use_lateral_accel) {
    Scalar e0;
    RowVec2<Scalar> j;
    lateral_accel_factor(c, zero, s.lateral_accel_mps2, s.speed_mps, s.steering_angle_rad,
                         n.lateral_accel_mps2, &e0, &j);
    detail::add_row(j, e0, &t.meas_info, &t.meas_rhs);
  }
  Vec2<Scalar> e0;
  Mat2<Scalar> jp;
  Mat2<Scalar> jn;
  dynamics_factor(c, zero, zero, s.speed_mps, s.steering_angle_rad, n.beta_dynamics_rad,
                  n.yaw_rate_dynamics_radps, &e0, &jp, &jn);
  t.dyn_info_prev = mul_at_b(jp, jp);
  t.dyn_cross = mul_at_b(jn, jp);
  const Vec2<Scalar> gp = mul_t(jp, e0);
  const Vec2<Scalar> gn = mul_t(jn, e0);
  t.dyn_rhs_prev(0) = -gp(0);
  t.dyn_rhs_prev(1) = -gp(1);
  t.dyn_rhs_next(0) = -gn(0);
  t.dyn_rhs_next(1) = -gn(1);
  return t;
}

}  // namespace sideslip::core
