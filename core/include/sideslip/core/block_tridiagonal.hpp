// Hand-rolled block-tridiagonal Cholesky (and, below, LDL^T) on 2x2 blocks.
//
// The normal equations H x = g of a chain of states have H block-tridiagonal:
// diagonal blocks D_j and sub-diagonal blocks S_j = H(j+1, j). H = L L^T with
// L block-bidiagonal (diagonal L_j, sub-diagonal B_j), computed block by block:
//   L_0 L_0^T = D_0
//   B_{j-1} = S_{j-1} L_{j-1}^{-T},  L_j L_j^T = D_j - B_{j-1} B_{j-1}^T
// then forward (L y = g) and back (L^T x = y) substitution. Each step reads only
// its neighbour, so the same primitives serve the fixed-size window and the
// O(N) batch, which streams blocks through caller-provided storage.
#pragma once

#include <cstddef>

#include "sideslip/core/block2.hpp"

namespace sideslip::core {

template <typename Scalar>
struct BlockCholeskyCell {
  LowerChol2<Scalar> diag;  // L_j
  Mat2<Scalar> sub;         // B_j = L(j+1, j), written when block j+1 is factored
  Vec2<Scalar> y;           // forward result; overwritten by x in back substitution
};

// Block 0: factor D_0, y_0 = L_0^{-1} g_0.
template <typename Scalar>
bool block_forward_first(const Mat2<Scalar>& d0, const Vec2<Scalar>& g0,
                         BlockCholeskyCell<Scalar>* c0) {
  if (!cholesky2(d0, &c0->diag)) return false;
  c0->y = solve_lower(c0->diag, g0);
  return true;
}

// Block j >= 1 given the factored block j-1 and S_{j-1} = H(j, j-1).
template <typename Scalar>
bool block_forward_next(BlockCholeskyCell<Scalar>* prev, const Mat2<Scalar>& d,
                        const Mat2<Scalar>& s_prev, const Vec2<Scalar>& g,
                        BlockCholeskyCell<Scalar>* cur) {
  prev->sub = right_solve_lower_transpose(s_prev, prev->diag);
  const Mat2<Scalar> bbt = mul_a_at(prev->sub);
  Mat2<Scalar> schur;
  schur(0, 0) = d(0, 0) - bbt(0, 0);
  schur(1, 0) = d(1, 0) - bbt(1, 0);
  schur(0, 1) = schur(1, 0);
  schur(1, 1) = d(1, 1) - bbt(1, 1);
  if (!cholesky2(schur, &cur->diag)) return false;
  const Vec2<Scalar> by = mul(prev->sub, prev->y);
  Vec2<Scalar> r;
  r(0) = g(0) - by(0);
  r(1) = g(1) - by(1);
  cur->y = solve_lower(cur->diag, r);
  return true;
}

// Back substitution over cells[0..n): afterwards cells[j].y holds x_j.
template <typename Scalar>
void block_back_substitute(BlockCholeskyCell<Scalar>* cells, std::size_t n) {
  if (n == 0) return;
  cells[n - 1].y = solve_lower_transpose(cells[n - 1].diag, cells[n - 1].y);
  for (std::size_t k = n - 1; k > 0; --k) {
    BlockCholeskyCell<Scalar>& c = cells[k - 1];
    const Vec2<Scalar> btx = mul_t(c.sub, cells[k].y);
    Vec2<Scalar> r;
    r(0) = c.y(0) - btx(0);
    r(1) = c.y(1) - btx(1);
    c.y = solve_lower_transpose(c.diag, r);
  }
}

// One step of the backward covariance recursion: from Sigma_{j+1} (the
// marginal covariance of block j+1) and cell j, Sigma_j =
// (L_j L_j^T)^{-1} + G_j^T Sigma_{j+1} G_j with G_j = B_j L_j^{-1}.
template <typename Scalar>
Mat2<Scalar> block_covariance_step(const BlockCholeskyCell<Scalar>& c,
                                   const Mat2<Scalar>& sigma_next) {
  Mat2<Scalar> linv;
  linv(0, 0) = Scalar(1) / c.diag.l00;
  linv(0, 1) = Scalar(0);
  linv(1, 1) = Scalar(1) / c.diag.l11;
  linv(1, 0) = -c.diag.l10 * linv(0, 0) * linv(1, 1);
  const Mat2<Scalar> g = mul(c.sub, linv);
  const Mat2<Scalar> gsg = congruence_t(g, sigma_next);
  const Mat2<Scalar> own = inverse_from_chol(c.diag);
  Mat2<Scalar> sigma;
  sigma(0, 0) = own(0, 0) + gsg(0, 0);
  sigma(1, 0) = own(1, 0) + gsg(1, 0);
  sigma(0, 1) = sigma(1, 0);
  sigma(1, 1) = own(1, 1) + gsg(1, 1);
  return sigma;
}

// Diagonal blocks of H^{-1} (marginal covariances) from the factor, without a
// dense inverse. Writes cov[j] for j in [first, n).
template <typename Scalar>
void block_marginal_covariances(const BlockCholeskyCell<Scalar>* cells, std::size_t n,
                                std::size_t first, Mat2<Scalar>* cov) {
  if (n == 0) return;
  cov[n - 1] = inverse_from_chol(cells[n - 1].diag);
  for (std::size_t k = n - 1; k > first; --k) {
    cov[k - 1] = block_covariance_step(cells[k - 1], cov[k]);
  }
}

// ---- Block LDL^T (Thomas) form ---------------------------------------------
//
// Same system, eliminated with the inverse of each 2x2 pivot instead of its
// Cholesky factor:
//   P_0 = D_0,  K_{j-1} = S_{j-1} P_{j-1}^{-1},  P_j = D_j - K_{j-1} S_{j-1}^T,
//   g'_j = g_j - K_{j-1} g'_{j-1};  x_j = P_j^{-1} g'_j - K_j^T x_{j+1};
//   Sigma_j = P_j^{-1} + K_j^T Sigma_{j+1} K_j.
// Why: the Cholesky form puts sqrt -> div -> sqrt -> div on the serial chain
// from one block to the next, and two divisions per block on the back
// substitution chain; here the chain holds one division per block and the
// substitution and covariance chains only multiplies and adds, which makes the
// window solve about twice as fast. Plain scalars (no Eigen alignment) keep a
// cell at 9 scalars (72 bytes in double).
template <typename Scalar>
struct BlockLdltCell {
  Scalar w00{1}, w10{0}, w11{1};          // W_j = P_j^{-1} (symmetric)
  Scalar k00{0}, k01{0}, k10{0}, k11{0};  // K_j = S_j W_j, written when block j+1 is eliminated
  Scalar y0{0}, y1{0};                    // g'_j; overwritten by x_j in back substitution
};

namespace detail {
// Invert a symmetric 2x2 pivot block (lower triangle p00, p10, p11). Returns
// false for a pivot that is not positive definite relative to its own scale,
// the same test as cholesky2: p00 > 0 and p11 - p10^2/p00 > eps p11, written as
// det > eps p00 p11.
template <typename Scalar>
bool ldlt_pivot(Scalar p00, Scalar p10, Scalar p11, BlockLdltCell<Scalar>* c) {
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  if (!(p00 > Scalar(0)) || !std::isfinite(p00)) return false;
  const Scalar det = p00 * p11 - p10 * p10;
  if (!(det > eps * p00 * p11) || !std::isfinite(det)) return false;
  const Scalar r = Scalar(1) / det;
  c->w00 = p11 * r;
  c->w10 = -p10 * r;
  c->w11 = p00 * r;
  return true;
}
}  // namespace detail

// Block 0: invert D_0 (only the lower triangle is read), g'_0 = g_0.
template <typename Scalar>
bool ldlt_forward_first(const Mat2<Scalar>& d0, const Vec2<Scalar>& g0, BlockLdltCell<Scalar>* c0) {
  if (!detail::ldlt_pivot(d0(0, 0), d0(1, 0), d0(1, 1), c0)) return false;
  c0->y0 = g0(0);
  c0->y1 = g0(1);
  return true;
}

// Block j >= 1 given the eliminated block j-1 and S_{j-1} = H(j, j-1).
template <typename Scalar>
bool ldlt_forward_next(BlockLdltCell<Scalar>* prev, const Mat2<Scalar>& d, const Mat2<Scalar>& s,
                       const Vec2<Scalar>& g, BlockLdltCell<Scalar>* cur) {
  // K = S W (W symmetric).
  const Scalar k00 = s(0, 0) * prev->w00 + s(0, 1) * prev->w10;
  const Scalar k01 = s(0, 0) * prev->w10 + s(0, 1) * prev->w11;
  const Scalar k10 = s(1, 0) * prev->w00 + s(1, 1) * prev->w10;
  const Scalar k11 = s(1, 0) * prev->w10 + s(1, 1) * prev->w11;
  prev->k00 = k00;
  prev->k01 = k01;
  prev->k10 = k10;
  prev->k11 = k11;
  // P = D - K S^T (lower triangle).
  const Scalar p00 = d(0, 0) - (k00 * s(0, 0) + k01 * s(0, 1));
  const Scalar p10 = d(1, 0) - (k10 * s(0, 0) + k11 * s(0, 1));
  const Scalar p11 = d(1, 1) - (k10 * s(1, 0) + k11 * s(1, 1));
  if (!detail::ldlt_pivot(p00, p10, p11, cur)) return false;
  cur->y0 = g(0) - (k00 * prev->y0 + k01 * prev->y1);
  cur->y1 = g(1) - (k10 * prev->y0 + k11 * prev->y1);
  return true;
}

// Back substitution over cells[0..n): afterwards (y0, y1) of cell j hold x_j.
template <typename Scalar>
void ldlt_back_substitute(BlockLdltCell<Scalar>* cells, std::size_t n) {
  if (n == 0) return;
  BlockLdltCell<Scalar>& last = cells[n - 1];
  Scalar x0 = last.w00 * last.y0 + last.w10 * last.y1;
  Scalar x1 = last.w10 * last.y0 + last.w11 * last.y1;
  last.y0 = x0;
  last.y1 = x1;
  for (std::size_t k = n - 1; k > 0; --k) {
    BlockLdltCell<Scalar>& c = cells[k - 1];
    // x_j = W g' - K^T x_{j+1}
    const Scalar n0 = (c.w00 * c.y0 + c.w10 * c.y1) - (c.k00 * x0 + c.k10 * x1);
    const Scalar n1 = (c.w10 * c.y0 + c.w11 * c.y1) - (c.k01 * x0 + c.k11 * x1);
    x0 = n0;
    x1 = n1;
    c.y0 = x0;
    c.y1 = x1;
  }
}

// Marginal covariance of block n-1: W_{n-1}.
template <typename Scalar>
Mat2<Scalar> ldlt_last_covariance(const BlockLdltCell<Scalar>& c) {
  Mat2<Scalar> sigma;
  sigma(0, 0) = c.w00;
  sigma(1, 0) = c.w10;
  sigma(0, 1) = c.w10;
  sigma(1, 1) = c.w11;
  return sigma;
}

// One step of the backward covariance recursion: Sigma_j = W_j + K_j^T Sigma_{j+1} K_j.
template <typename Scalar>
Mat2<Scalar> ldlt_covariance_step(const BlockLdltCell<Scalar>& c, const Mat2<Scalar>& sn) {
  // T = Sigma_{j+1} K (2x2), then K^T T (symmetric, lower triangle computed).
  const Scalar t00 = sn(0, 0) * c.k00 + sn(0, 1) * c.k10;
  const Scalar t01 = sn(0, 0) * c.k01 + sn(0, 1) * c.k11;
  const Scalar t10 = sn(1, 0) * c.k00 + sn(1, 1) * c.k10;
  const Scalar t11 = sn(1, 0) * c.k01 + sn(1, 1) * c.k11;
  Mat2<Scalar> sigma;
  sigma(0, 0) = c.w00 + (c.k00 * t00 + c.k10 * t10);
  sigma(1, 0) = c.w10 + (c.k01 * t00 + c.k11 * t10);
  sigma(0, 1) = sigma(1, 0);
  sigma(1, 1) = c.w11 + (c.k01 * t01 + c.k11 * t11);
  return sigma;
}

}  // namespace sideslip::core
