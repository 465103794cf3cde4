// Explicit 2x2 arithmetic of the linear single-track model's factors and the Kalman filter.
//
// Why hand-written: every operation is spelled out in scalar form so that the
// order of floating-point operations is the same on x86-64, AArch64 and
// Cortex-M (no vectorised reductions), which makes results bit-exact across
// targets, and no Eigen expression can reach a heap allocation.
#pragma once

#include <cmath>

#include "sideslip/core/types.hpp"

namespace sideslip::core {

template <typename Scalar>
Mat2<Scalar> mul(const Mat2<Scalar>& a, const Mat2<Scalar>& b) {
  Mat2<Scalar> c;
  c(0, 0) = a(0, 0) * b(0, 0) + a(0, 1) * b(1, 0);
  c(0, 1) = a(0, 0) * b(0, 1) + a(0, 1) * b(1, 1);
  c(1, 0) = a(1, 0) * b(0, 0) + a(1, 1) * b(1, 0);
  c(1, 1) = a(1, 0) * b(0, 1) + a(1, 1) * b(1, 1);
  return c;
}

// A^T B
template <typename Scalar>
Mat2<Scalar> mul_at_b(const Mat2<Scalar>& a, const Mat2<Scalar>& b) {
  Mat2<Scalar> c;
  c(0, 0) = a(0, 0) * b(0, 0) + a(1, 0) * b(1, 0);
  c(0, 1) = a(0, 0) * b(0, 1) + a(1, 0) * b(1, 1);
  c(1, 0) = a(0, 1) * b(0, 0) + a(1, 1) * b(1, 0);
  c(1, 1) = a(0, 1) * b(0, 1) + a(1, 1) * b(1, 1);
  return c;
}

template <typename Scalar>
Vec2<Scalar> mul(const Mat2<Scalar>& a, const Vec2<Scalar>& v) {
  Vec2<Scalar> r;
  r(0) = a(0, 0) * v(0) + a(0, 1) * v(1);
  r(1) = a(1, 0) * v(0) + a(1, 1) * v(1);
  return r;
}

// A^T v
template <typename Scalar>
Vec2<Scalar> mul_t(const Mat2<Scalar>& a, const Vec2<Scalar>& v) {
  Vec2<Scalar> r;
  r(0) = a(0, 0) * v(0) + a(1, 0) * v(1);
  r(1) = a(0, 1) * v(0) + a(1, 1) * v(1);
  return r;
}

template <typename Scalar>
Mat2<Scalar> zero2() {
  Mat2<Scalar> z;
  z(0, 0) = Scalar(0);
  z(0, 1) = Scalar(0);
  z(1, 0) = Scalar(0);
  z(1, 1) = Scalar(0);
  return z;
}

template <typename Scalar>
Vec2<Scalar> zero_vec2() {
  Vec2<Scalar> z;
  z(0) = Scalar(0);
  z(1) = Scalar(0);
  return z;
}

template <typename Scalar>
Mat2<Scalar> diag2(Scalar d0, Scalar d1) {
  Mat2<Scalar> m = zero2<Scalar>();
  m(0, 0) = d0;
  m(1, 1) = d1;
  return m;
}

template <typename Scalar>
bool all_finite(const Vec2<Scalar>& v) {
  return std::isfinite(v(0)) && std::isfinite(v(1));
}

}  // namespace sideslip::core
