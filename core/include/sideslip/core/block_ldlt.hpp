// The one block-tridiagonal solver of core/: block LDL^T (Thomas) elimination on N x N blocks,
// N a compile-time constant (2: [beta, r]; 3: with the a_y offset; 4: with the stiffness
// scales), plain fixed-size arrays, no heap.
//
// The normal equations H x = g of a chain of states have H block-tridiagonal: diagonal blocks
// D_j, sub-diagonal blocks S_j = H(j+1, j). Eliminated with the inverse of each pivot block:
//   P_0 = D_0,  K_{j-1} = S_{j-1} W_{j-1},  P_j = D_j - K_{j-1} S_{j-1}^T,  W_j = P_j^{-1}
//   g'_0 = g_0, g'_j = g_j - K_{j-1} g'_{j-1}
//   x_{n-1} = W_{n-1} g'_{n-1},  x_j = W_j g'_j - K_j^T x_{j+1}
//   Sigma_{n-1} = W_{n-1},  Sigma_j = W_j + K_j^T Sigma_{j+1} K_j  (marginal covariances)
// Each step reads only its neighbour, so the same functions serve the fixed-lag window (a few
// cells on the stack) and the O(N) batch (cells in caller storage). Eliminating the first block
// and stopping after the Schur step of the second (ldlt_schur) is the marginalisation of x_0:
// (P_1, g'_1) is the information prior it leaves on x_1.
//
// Why LDL^T and not Cholesky: the Cholesky form puts sqrt -> div -> sqrt -> div on the serial
// chain from one block to the next; here the chain holds one pivot inverse per block and the
// substitution and covariance chains only multiply and add. Why every sum written as an
// explicit left-to-right loop: the order of the floating-point operations is then fixed by the
// source (no vectorised reductions), the same on x86-64, AArch64 and Cortex-M, which makes the
// ECU's output frames bit-exact across targets (tests/cross/expected/). For N = 2 the pivot is
// inverted by the closed form below; these are the operations of the former 2x2 solver in the
// same order, so the 2-state estimators' bits did not change.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>

#include <Eigen/Core>

// The per-block steps are forced inline: called from the window's loops they then compile to
// the straight-line code of a hand-written 2x2 solver (Cortex-M4F step budget: without it GCC
// keeps them out of line and a step costs ~30 % more instructions). Arithmetic is unchanged.
#if defined(__GNUC__) || defined(__clang__)
#define SIDESLIP_LDLT_INLINE __attribute__((always_inline)) inline
#else
#define SIDESLIP_LDLT_INLINE inline
#endif

namespace sideslip::core {

// N as an array bound.
template <int N>
inline constexpr std::size_t kBlockDim = static_cast<std::size_t>(N);

// One eliminated block: W_j (symmetric, lower triangle packed row by row), K_j (written when
// block j+1 is eliminated) and g'_j (overwritten by x_j in back substitution). 9 scalars for
// N = 2 (72 bytes in double: the batch's per-sample storage).
// No default member initialisers, on purpose: the elimination writes every field of a cell
// before it reads it (w and y when block j is eliminated, k when block j+1 is), and zeroing the
// fixed-lag window's six stack cells on every step was ~300 of the Cortex-M4F's 1,730
// instructions per step (newlib memset). `LdltCell c{}` (or a std::vector) still zeroes.
template <typename Scalar, int N>
struct LdltCell {
  static_assert(N >= 1 && N <= 8, "block size is small and fixed");
  static constexpr std::size_t kPacked = static_cast<std::size_t>(N * (N + 1) / 2);
  Scalar w[kPacked];                     // W_j = P_j^{-1}, element (i, j <= i) at i (i + 1) / 2 + j
  Scalar k[kBlockDim<N>][kBlockDim<N>];  // K_j = S_j W_j
  Scalar y[kBlockDim<N>];                // g'_j, then x_j

  static constexpr int at(int i, int j) {
    return i >= j ? i * (i + 1) / 2 + j : j * (j + 1) / 2 + i;
  }
  Scalar wij(int i, int j) const { return w[at(i, j)]; }
};

template <typename Scalar, int N>
using BlockMat = Eigen::Matrix<Scalar, N, N>;
template <typename Scalar, int N>
using BlockVec = Eigen::Matrix<Scalar, N, 1>;

namespace detail {

// Inverts the symmetric pivot block P (lower triangle read) into c->w. Returns false for a
// block that is not positive definite relative to its own scale.
//   N = 2: p00 > 0 and det = p00 p11 - p10^2 > eps p00 p11 (p11 - p10^2/p00 > eps p11).
//   N > 2: square-root-free LDL^T of P, each pivot d_i > eps P(i, i), then W = L^-T D^-1 L^-1.
template <typename Scalar, int N>
SIDESLIP_LDLT_INLINE bool ldlt_invert_pivot(const Scalar (&p)[LdltCell<Scalar, N>::kPacked],
                                            LdltCell<Scalar, N>* c) {
  using Cell = LdltCell<Scalar, N>;
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  if constexpr (N == 1) {
    if (!(p[0] > Scalar(0)) || !std::isfinite(p[0])) return false;
    c->w[0] = Scalar(1) / p[0];
    return true;
  } else if constexpr (N == 2) {
    const Scalar p00 = p[0];
    const Scalar p10 = p[1];
    const Scalar p11 = p[2];
    if (!(p00 > Scalar(0)) || !std::isfinite(p00)) return false;
    const Scalar det = p00 * p11 - p10 * p10;
    if (!(det > eps * p00 * p11) || !std::isfinite(det)) return false;
    const Scalar r = Scalar(1) / det;
    c->w[0] = p11 * r;
    c->w[1] = -p10 * r;
    c->w[2] = p00 * r;
    return true;
  } else {
    Scalar l[kBlockDim<N>][kBlockDim<N>]{};  // unit lower L
    Scalar d[kBlockDim<N>]{};
    for (int j = 0; j < N; ++j) {
      Scalar dj = p[Cell::at(j, j)];
      for (int m = 0; m < j; ++m) dj = dj - l[j][m] * l[j][m] * d[m];
      if (!(dj > eps * p[Cell::at(j, j)]) || !std::isfinite(dj)) return false;
      d[j] = dj;
      l[j][j] = Scalar(1);
      for (int i = j + 1; i < N; ++i) {
        Scalar v = p[Cell::at(i, j)];
        for (int m = 0; m < j; ++m) v = v - l[i][m] * l[j][m] * d[m];
        l[i][j] = v / dj;
      }
    }
    // L^{-1} (unit lower), by forward substitution on the identity.
    Scalar li[kBlockDim<N>][kBlockDim<N>]{};
    for (int col = 0; col < N; ++col) {
      li[col][col] = Scalar(1);
      for (int i = col + 1; i < N; ++i) {
        Scalar v = Scalar(0);
        for (int m = col; m < i; ++m) v = v - l[i][m] * li[m][col];
        li[i][col] = v;
      }
    }
    // W = L^{-T} D^{-1} L^{-1}: W(i, j) = sum_m li(m, i) li(m, j) / d_m, m >= max(i, j).
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j <= i; ++j) {
        Scalar v = Scalar(0);
        for (int m = i; m < N; ++m) v = v + li[m][i] * li[m][j] / d[m];
        c->w[Cell::at(i, j)] = v;
      }
    }
    return true;
  }
}

}  // namespace detail

// Block 0: invert D_0 (only the lower triangle is read), g'_0 = g_0.
template <typename Scalar, int N>
SIDESLIP_LDLT_INLINE bool ldlt_forward_first(const BlockMat<Scalar, N>& d0,
                                             const BlockVec<Scalar, N>& g0,
                                             LdltCell<Scalar, N>* c0) {
  using Cell = LdltCell<Scalar, N>;
  Scalar p[Cell::kPacked];
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j <= i; ++j) p[Cell::at(i, j)] = d0(i, j);
  }
  if (!detail::ldlt_invert_pivot<Scalar, N>(p, c0)) return false;
  for (int i = 0; i < N; ++i) c0->y[i] = g0(i);
  return true;
}

// The Schur step of block j >= 1 given the eliminated block j-1 and S = H(j, j-1): writes
// K_{j-1} = S W_{j-1} into prev and returns P_j = D_j - K S^T (lower triangle packed into p)
// and g'_j = g_j - K g'_{j-1}. After eliminating x_0 alone, (P_1, g'_1) is the prior that the
// marginalisation of x_0 leaves on x_1.
template <typename Scalar, int N>
SIDESLIP_LDLT_INLINE void ldlt_schur(LdltCell<Scalar, N>* prev, const BlockMat<Scalar, N>& d,
                                     const BlockMat<Scalar, N>& s, const BlockVec<Scalar, N>& g,
                                     Scalar (&p)[LdltCell<Scalar, N>::kPacked],
                                     Scalar (&y)[kBlockDim<N>]) {
  using Cell = LdltCell<Scalar, N>;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      Scalar acc = s(i, 0) * prev->wij(0, j);
      for (int m = 1; m < N; ++m) acc = acc + s(i, m) * prev->wij(m, j);
      prev->k[i][j] = acc;
    }
  }
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j <= i; ++j) {
      Scalar acc = prev->k[i][0] * s(j, 0);
      for (int m = 1; m < N; ++m) acc = acc + prev->k[i][m] * s(j, m);
      p[Cell::at(i, j)] = d(i, j) - acc;
    }
  }
  for (int i = 0; i < N; ++i) {
    Scalar acc = prev->k[i][0] * prev->y[0];
    for (int m = 1; m < N; ++m) acc = acc + prev->k[i][m] * prev->y[m];
    y[i] = g(i) - acc;
  }
}

// Block j >= 1: the Schur step and the inverse of its pivot.
template <typename Scalar, int N>
SIDESLIP_LDLT_INLINE bool ldlt_forward_next(LdltCell<Scalar, N>* prev, const BlockMat<Scalar, N>& d,
                                            const BlockMat<Scalar, N>& s,
                                            const BlockVec<Scalar, N>& g,
                                            LdltCell<Scalar, N>* cur) {
  Scalar p[LdltCell<Scalar, N>::kPacked];
  Scalar y[kBlockDim<N>];
  ldlt_schur(prev, d, s, g, p, y);
  if (!detail::ldlt_invert_pivot<Scalar, N>(p, cur)) return false;
  for (int i = 0; i < N; ++i) cur->y[i] = y[i];
  return true;
}

// x_{n-1} = W_{n-1} g'_{n-1}: the first value of back substitution.
template <typename Scalar, int N>
SIDESLIP_LDLT_INLINE void ldlt_last_value(const LdltCell<Scalar, N>& c, Scalar (&x)[kBlockDim<N>]) {
  for (int i = 0; i < N; ++i) {
    Scalar acc = c.wij(i, 0) * c.y[0];
    for (int m = 1; m < N; ++m) acc = acc + c.wij(i, m) * c.y[m];
    x[i] = acc;
  }
}

// x_j = W_j g'_j - K_j^T x_{j+1}.
template <typename Scalar, int N>
SIDESLIP_LDLT_INLINE void ldlt_back_value(const LdltCell<Scalar, N>& c,
                                          const Scalar (&x_next)[kBlockDim<N>],
                                          Scalar (&x)[kBlockDim<N>]) {
  for (int i = 0; i < N; ++i) {
    Scalar wy = c.wij(i, 0) * c.y[0];
    for (int m = 1; m < N; ++m) wy = wy + c.wij(i, m) * c.y[m];
    Scalar kx = c.k[0][i] * x_next[0];
    for (int m = 1; m < N; ++m) kx = kx + c.k[m][i] * x_next[m];
    x[i] = wy - kx;
  }
}

// Back substitution over cells[0..n): afterwards cells[j].y holds x_j.
template <typename Scalar, int N>
SIDESLIP_LDLT_INLINE void ldlt_back_substitute(LdltCell<Scalar, N>* cells, std::size_t n) {
  if (n == 0) return;
  Scalar x[kBlockDim<N>];
  ldlt_last_value(cells[n - 1], x);
  for (int i = 0; i < N; ++i) cells[n - 1].y[i] = x[i];
  for (std::size_t k = n - 1; k > 0; --k) {
    ldlt_back_value(cells[k - 1], cells[k].y, x);
    for (int i = 0; i < N; ++i) cells[k - 1].y[i] = x[i];
  }
}

// Marginal covariance of the last block: W_{n-1}.
template <typename Scalar, int N>
SIDESLIP_LDLT_INLINE BlockMat<Scalar, N> ldlt_last_covariance(const LdltCell<Scalar, N>& c) {
  BlockMat<Scalar, N> sigma;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) sigma(i, j) = c.wij(i, j);
  }
  return sigma;
}

// One step of the backward covariance recursion: Sigma_j = W_j + K_j^T Sigma_{j+1} K_j.
template <typename Scalar, int N>
SIDESLIP_LDLT_INLINE BlockMat<Scalar, N> ldlt_covariance_step(const LdltCell<Scalar, N>& c,
                                                              const BlockMat<Scalar, N>& sn) {
  Scalar t[kBlockDim<N>][kBlockDim<N>];  // T = Sigma_{j+1} K
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      Scalar acc = sn(i, 0) * c.k[0][j];
      for (int m = 1; m < N; ++m) acc = acc + sn(i, m) * c.k[m][j];
      t[i][j] = acc;
    }
  }
  BlockMat<Scalar, N> sigma;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j <= i; ++j) {
      Scalar acc = c.k[0][i] * t[0][j];
      for (int m = 1; m < N; ++m) acc = acc + c.k[m][i] * t[m][j];
      sigma(i, j) = c.wij(i, j) + acc;
      sigma(j, i) = sigma(i, j);
    }
  }
  return sigma;
}

// A whole chain of n blocks: d[0..n), s[0..n-1) with s[j] = H(j+1, j), g[0..n). Writes
// x[0..n) and, when cov is non-null, the marginal covariances cov[0..n). Returns false on a
// pivot that is not positive definite (nothing written then) or a non-finite result.
template <typename Scalar, int N>
bool ldlt_solve_chain(const BlockMat<Scalar, N>* d, const BlockMat<Scalar, N>* s,
                      const BlockVec<Scalar, N>* g, std::size_t n, LdltCell<Scalar, N>* cells,
                      BlockVec<Scalar, N>* x, BlockMat<Scalar, N>* cov) {
  if (n == 0) return false;
  if (!ldlt_forward_first(d[0], g[0], &cells[0])) return false;
  for (std::size_t j = 1; j < n; ++j) {
    if (!ldlt_forward_next(&cells[j - 1], d[j], s[j - 1], g[j], &cells[j])) return false;
  }
  ldlt_back_substitute(cells, n);
  BlockMat<Scalar, N> sigma = ldlt_last_covariance(cells[n - 1]);
  for (std::size_t b = n; b-- > 0;) {
    if (b + 1 < n) sigma = ldlt_covariance_step(cells[b], sigma);
    for (int i = 0; i < N; ++i) {
      if (!std::isfinite(cells[b].y[i])) return false;
    }
    if (!(sigma(0, 0) >= Scalar(0))) return false;
    for (int i = 0; i < N; ++i) x[b](i) = cells[b].y[i];
    if (cov != nullptr) cov[b] = sigma;
  }
  return true;
}

}  // namespace sideslip::core
