// Saturating axle lateral-force model for the nonlinear factors:
//   F(alpha) = D tanh(s C alpha / D),  D = mu Fz (peak force), C the [vehicle]
//   cornering stiffness, s a stiffness scale (1 unless adapted online).
// Why tanh and not the simulator's full Magic Formula: its slope at zero is
// exactly C, so the linear single-track model is its limit (mu -> infinity)
// and the same calibrated C serves both; it is monotone, so each measured
// force has one slip angle and Gauss-Newton has no post-peak branch to fall
// into; it needs one parameter per axle (mu), which a car without a tyre
// table (the 250 LM) can fit. Below the peak it is within 4 % of the demo
// sedan's Magic Formula (B 8.5, C 1.9, E 0.2) up to alpha = 0.06 rad.
// tanh is computed from +, -, *, /, ldexp only (det_tanh), so every target
// computes the same bits, as det_math.hpp does for tan/atan.
#pragma once

#include <cmath>
#include <limits>

namespace sideslip::core {

constexpr double kStandardGravityMps2 = 9.80665;

namespace detail {
// Terms of expm1_neg_series. Relative to the result (>= 0.82 y), the tail after term K is about
// y^K / (K+1)! / 0.82 at y = ln2/2: 7e-10 at K = 8, far below float's epsilon of 1.2e-7 (7 would
// do), and 1.5e-22 at K = 16 against double's 2.2e-16 (13 would do). float stops at 8: half the
// Horner steps of a tanh on the M4F, where the tyre model was half of a saturating step
// (scripts/step-cost --profile nonlinear); double keeps 16, so the host's numbers are unchanged.
template <typename Scalar>
constexpr int kExpm1SeriesTerms = std::numeric_limits<Scalar>::digits <= 24 ? 8 : 16;

// exp(-y) - 1 for 0 <= y <= ln2/2 by its Taylor series (no cancellation at
// small y, which the linear limit of the tyre model needs).
template <typename Scalar>
Scalar expm1_neg_series(Scalar y) {
  // sum_{k>=1} (-y)^k / k!, Horner to k = kExpm1SeriesTerms
  Scalar p = Scalar(1);
  for (int k = kExpm1SeriesTerms<Scalar>; k >= 2; --k) p = Scalar(1) - y * p / Scalar(k);
  return -y * p;
}
}  // namespace detail

// exp(-y) for y >= 0: y = k ln2 + r with |r| <= ln2/2, exp(-y) = 2^-k exp(-r).
template <typename Scalar>
Scalar det_exp_neg(Scalar y) {
  const Scalar ln2_hi = Scalar(0.693145751953125);  // exact in float and double
  const Scalar ln2_lo = Scalar(1.42860682030941723212e-6);
  const Scalar k = std::floor(y / Scalar(0.69314718055994530942) + Scalar(0.5));
  const Scalar r = (y - k * ln2_hi) - k * ln2_lo;
  Scalar e;
  if (r >= Scalar(0)) {
    e = Scalar(1) + detail::expm1_neg_series(r);
  } else {
    // exp(|r|) = 1 / exp(-|r|)
    e = Scalar(1) / (Scalar(1) + detail::expm1_neg_series(-r));
  }
  return std::ldexp(e, -static_cast<int>(k));
}

// tanh(z) for any finite z.
template <typename Scalar>
Scalar det_tanh(Scalar z) {
  const Scalar a = std::fabs(z);
  const Scalar sign = z < Scalar(0) ? Scalar(-1) : Scalar(1);
  if (a > Scalar(20)) return sign;  // 1 - tanh(20) < 1e-17
  const Scalar y = Scalar(2) * a;
  Scalar t;
  if (y <= Scalar(0.34657359027997265471)) {
    const Scalar em1 = detail::expm1_neg_series(y);  // exp(-2a) - 1
    t = -em1 / (Scalar(2) + em1);
  } else {
    const Scalar e = det_exp_neg(y);
    t = (Scalar(1) - e) / (Scalar(1) + e);
  }
  return sign * t;
}

template <typename Scalar>
struct AxleTyre {
  Scalar stiffness_npr{0};  // C, slope at zero slip
  Scalar peak_force_n{0};   // D = mu Fz
};

// Force and partial derivatives at slip angle alpha with stiffness scale s.
template <typename Scalar>
struct AxleForce {
  Scalar force_n{0};
  Scalar d_alpha{0};  // dF/dalpha, N/rad
  Scalar d_scale{0};  // dF/ds, N
};

template <typename Scalar>
AxleForce<Scalar> axle_force(const AxleTyre<Scalar>& t, Scalar alpha_rad, Scalar scale) {
  const Scalar cs = scale * t.stiffness_npr;
  const Scalar th = det_tanh(cs * alpha_rad / t.peak_force_n);
  const Scalar sech2 = Scalar(1) - th * th;
  AxleForce<Scalar> f;
  f.force_n = t.peak_force_n * th;
  f.d_alpha = cs * sech2;
  f.d_scale = t.stiffness_npr * alpha_rad * sech2;
  return f;
}

}  // namespace sideslip::core
