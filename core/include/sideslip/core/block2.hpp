// Explicit 2x2 block arithmetic for the block-tridiagonal Cholesky.
//
// Why hand-written: every operation is spelled out in scalar form so that the
// order of floating-point operations is the same on x86-64, AArch64 and
// Cortex-M (no vectorised reductions), which makes results bit-exact across
// targets, and no Eigen expression can reach a heap allocation.
#pragma once

#include <cmath>
#include <limits>

#include "sideslip/core/types.hpp"

namespace sideslip::core {

// Lower-triangular Cholesky factor of a 2x2 SPD block: [[l00, 0], [l10, l11]].
template <typename Scalar>
struct LowerChol2 {
  Scalar l00{1};
  Scalar l10{0};
  Scalar l11{1};
};

// Factor a symmetric 2x2 block (only the lower triangle is read). Returns
// false for a non-positive or non-finite pivot; a pivot that is not positive
// relative to the block's own scale (below epsilon times the diagonal) is
// treated as non-positive, because the solve would be meaningless.
template <typename Scalar>
bool cholesky2(const Mat2<Scalar>& a, LowerChol2<Scalar>* out) {
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Scalar a00 = a(0, 0);
  const Scalar a10 = a(1, 0);
  const Scalar a11 = a(1, 1);
  if (!(a00 > Scalar(0)) || !std::isfinite(a00)) return false;
  const Scalar l00 = std::sqrt(a00);
  const Scalar l10 = a10 / l00;
  const Scalar pivot = a11 - l10 * l10;
  if (!(pivot > eps * a11) || !std::isfinite(pivot)) return false;
  out->l00 = l00;
  out->l10 = l10;
  out->l11 = std::sqrt(pivot);
  return true;
}

// L^{-1} b
template <typename Scalar>
Vec2<Scalar> solve_lower(const LowerChol2<Scalar>& l, const Vec2<Scalar>& b) {
  Vec2<Scalar> y;
  y(0) = b(0) / l.l00;
  y(1) = (b(1) - l.l10 * y(0)) / l.l11;
  return y;
}

// L^{-T} b
template <typename Scalar>
Vec2<Scalar> solve_lower_transpose(const LowerChol2<Scalar>& l, const Vec2<Scalar>& b) {
  Vec2<Scalar> x;
  x(1) = b(1) / l.l11;
  x(0) = (b(0) - l.l10 * x(1)) / l.l00;
  return x;
}

// O L^{-T}: each row o of O becomes (L^{-1} o^T)^T.
template <typename Scalar>
Mat2<Scalar> right_solve_lower_transpose(const Mat2<Scalar>& o, const LowerChol2<Scalar>& l) {
  Mat2<Scalar> b;
  for (int r = 0; r < 2; ++r) {
    const Scalar z0 = o(r, 0) / l.l00;
    const Scalar z1 = (o(r, 1) - l.l10 * z0) / l.l11;
    b(r, 0) = z0;
    b(r, 1) = z1;
  }
  return b;
}

// (L L^T)^{-1}, the inverse of the factored block.
template <typename Scalar>
Mat2<Scalar> inverse_from_chol(const LowerChol2<Scalar>& l) {
  // L^{-1} = [[1/l00, 0], [-l10/(l00 l11), 1/l11]]
  const Scalar i00 = Scalar(1) / l.l00;
  const Scalar i11 = Scalar(1) / l.l11;
  const Scalar i10 = -l.l10 * i00 * i11;
  Mat2<Scalar> inv;
  inv(0, 0) = i00 * i00 + i10 * i10;
  inv(0, 1) = i10 * i11;
  inv(1, 0) = inv(0, 1);
  inv(1, 1) = i11 * i11;
  return inv;
}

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

// B B^T (symmetric, both triangles written)
template <typename Scalar>
Mat2<Scalar> mul_a_at(const Mat2<Scalar>& b) {
  Mat2<Scalar> c;
  c(0, 0) = b(0, 0) * b(0, 0) + b(0, 1) * b(0, 1);
  c(1, 0) = b(1, 0) * b(0, 0) + b(1, 1) * b(0, 1);
  c(0, 1) = c(1, 0);
  c(1, 1) = b(1, 0) * b(1, 0) + b(1, 1) * b(1, 1);
  return c;
}

// G^T S G for symmetric S
template <typename Scalar>
Mat2<Scalar> congruence_t(const Mat2<Scalar>& g, const Mat2<Scalar>& s) {
  return mul_at_b(g, mul(s, g));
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
