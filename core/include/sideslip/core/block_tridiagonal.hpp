// Hand-rolled block-tridiagonal Cholesky on 2x2 blocks.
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

}  // namespace sideslip::core
