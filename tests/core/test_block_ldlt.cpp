// The generic block LDL^T solver (core/block_ldlt.hpp) on 2x2, 3x3 and 4x4 blocks against a
// dense Eigen LLT and dense inverse of the same system, its failure reports, and a
// hand-computed 2-block system.
#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "sideslip/core/block_ldlt.hpp"

namespace {

using sideslip::core::LdltCell;

template <int N>
struct System {
  using Mat = Eigen::Matrix<double, N, N>;
  using Vec = Eigen::Matrix<double, N, 1>;
  std::vector<Mat> diag;
  std::vector<Mat> sub;  // sub[j] = H(j+1, j)
  std::vector<Vec> rhs;
  Eigen::MatrixXd dense() const {
    const int n = static_cast<int>(diag.size());
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(N * n, N * n);
    for (int j = 0; j < n; ++j) {
      h.block<N, N>(N * j, N * j) = diag[static_cast<std::size_t>(j)];
      if (j + 1 < n) {
        h.block<N, N>(N * j + N, N * j) = sub[static_cast<std::size_t>(j)];
        h.block<N, N>(N * j, N * j + N) = sub[static_cast<std::size_t>(j)].transpose();
      }
    }
    return h;
  }
  Eigen::VectorXd dense_rhs() const {
    Eigen::VectorXd g(N * static_cast<int>(rhs.size()));
    for (std::size_t j = 0; j < rhs.size(); ++j) g.segment<N>(N * static_cast<int>(j)) = rhs[j];
    return g;
  }
};

// Random SPD block-tridiagonal H = J^T J + 0.1 I from a random block-bidiagonal J.
template <int N>
System<N> random_system(std::mt19937* rng, int n) {
  using Mat = typename System<N>::Mat;
  std::normal_distribution<double> nd(0.0, 1.0);
  const auto random_mat = [&] {
    Mat m;
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) m(i, j) = nd(*rng) + (i == j ? 2.0 : 0.0);
    }
    return m;
  };
  std::vector<Mat> jd(static_cast<std::size_t>(n));
  std::vector<Mat> jo(static_cast<std::size_t>(n));
  for (auto& m : jd) m = random_mat();
  for (auto& m : jo) m = random_mat() - 2.0 * Mat::Identity();
  System<N> s;
  for (int j = 0; j < n; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    Mat d = jd[uj].transpose() * jd[uj] + 0.1 * Mat::Identity();
    if (j + 1 < n) d += jo[uj].transpose() * jo[uj];
    s.diag.push_back(d);
    if (j + 1 < n) s.sub.push_back(jd[uj + 1].transpose() * jo[uj]);
    typename System<N>::Vec g;
    for (int i = 0; i < N; ++i) g(i) = nd(*rng);
    s.rhs.push_back(g);
  }
  return s;
}

// Forward elimination block by block; the failing block in *failed.
template <int N>
bool eliminate(const System<N>& s, std::vector<LdltCell<double, N>>* cells, std::size_t* failed) {
  const std::size_t n = s.diag.size();
  cells->assign(n, LdltCell<double, N>{});
  for (std::size_t j = 0; j < n; ++j) {
    const bool ok = j == 0 ? sideslip::core::ldlt_forward_first(s.diag[0], s.rhs[0], &(*cells)[0])
                           : sideslip::core::ldlt_forward_next(
                                 &(*cells)[j - 1], s.diag[j], s.sub[j - 1], s.rhs[j], &(*cells)[j]);
    if (!ok) {
      *failed = j;
      return false;
    }
  }
  return true;
}

template <int N>
void check_against_dense(unsigned seed) {
  std::mt19937 rng(seed);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 12;
    const System<N> s = random_system<N>(&rng, n);
    std::vector<LdltCell<double, N>> cells;
    std::size_t failed = 0;
    ASSERT_TRUE(eliminate(s, &cells, &failed)) << "N " << N << " trial " << trial;
    std::vector<LdltCell<double, N>> forward = cells;
    sideslip::core::ldlt_back_substitute(cells.data(), cells.size());
    const Eigen::VectorXd ref = s.dense().llt().solve(s.dense_rhs());
    Eigen::VectorXd x(N * n);
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < N; ++i) x(N * j + i) = cells[static_cast<std::size_t>(j)].y[i];
    }
    EXPECT_LE((x - ref).norm() / ref.norm(), 1e-10) << "N " << N << " trial " << trial;
    const Eigen::MatrixXd inv = s.dense().inverse();
    auto sigma = sideslip::core::ldlt_last_covariance(cells[cells.size() - 1]);
    for (int j = n - 1; j >= 0; --j) {
      if (j < n - 1) {
        sigma = sideslip::core::ldlt_covariance_step(cells[static_cast<std::size_t>(j)], sigma);
      }
      const Eigen::Matrix<double, N, N> ref_block = inv.block<N, N>(N * j, N * j);
      EXPECT_LE((sigma - ref_block).norm() / ref_block.norm(), 1e-10)
          << "N " << N << " trial " << trial << " block " << j;
    }
    // The whole-chain entry point gives the same numbers.
    std::vector<typename System<N>::Vec> xc(static_cast<std::size_t>(n));
    std::vector<typename System<N>::Mat> cov(static_cast<std::size_t>(n));
    std::vector<LdltCell<double, N>> scratch(static_cast<std::size_t>(n));
    ASSERT_TRUE(sideslip::core::ldlt_solve_chain(s.diag.data(), s.sub.data(), s.rhs.data(),
                                                 s.diag.size(), scratch.data(), xc.data(),
                                                 cov.data()));
    for (int j = 0; j < n; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      EXPECT_LE((xc[uj] - ref.segment<N>(N * j)).norm(), 1e-10 * ref.norm());
      EXPECT_LE((cov[uj] - inv.block<N, N>(N * j, N * j)).norm(), 1e-10 * inv.norm());
    }
  }
}

TEST(BlockLdlt, MatchesDenseLltAndInverse2x2) {
  check_against_dense<2>(54321);
}
TEST(BlockLdlt, MatchesDenseLltAndInverse3x3) {
  check_against_dense<3>(777);
}
TEST(BlockLdlt, MatchesDenseLltAndInverse4x4) {
  check_against_dense<4>(2024);
}

template <int N>
void check_failures() {
  std::mt19937 rng(7);
  std::vector<LdltCell<double, N>> cells;
  std::size_t failed = 99;
  System<N> s = random_system<N>(&rng, 6);
  s.diag[3](N - 1, N - 1) = -5.0;  // indefinite after elimination
  EXPECT_FALSE(eliminate(s, &cells, &failed));
  EXPECT_EQ(failed, 3U);
  System<N> z = random_system<N>(&rng, 3);
  z.diag[0].setZero();
  EXPECT_FALSE(eliminate(z, &cells, &failed));
  EXPECT_EQ(failed, 0U);
  System<N> q = random_system<N>(&rng, 3);
  q.diag[1](0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(eliminate(q, &cells, &failed));
  EXPECT_EQ(failed, 1U);
  // A semidefinite block (all ones) is rejected, relative to its own scale.
  System<N> p = random_system<N>(&rng, 2);
  p.diag[0].setOnes();
  EXPECT_FALSE(eliminate(p, &cells, &failed));
  EXPECT_EQ(failed, 0U);
  // The chain entry point reports the same failure and writes nothing usable.
  std::vector<typename System<N>::Vec> x(6);
  std::vector<LdltCell<double, N>> scratch(6);
  EXPECT_FALSE(sideslip::core::ldlt_solve_chain(s.diag.data(), s.sub.data(), s.rhs.data(),
                                                s.diag.size(), scratch.data(), x.data(),
                                                static_cast<typename System<N>::Mat*>(nullptr)));
}

TEST(BlockLdlt, ReportsNonSpdSystemInsteadOfSolving2x2) {
  check_failures<2>();
}
TEST(BlockLdlt, ReportsNonSpdSystemInsteadOfSolving3x3) {
  check_failures<3>();
}
TEST(BlockLdlt, ReportsNonSpdSystemInsteadOfSolving4x4) {
  check_failures<4>();
}

TEST(BlockLdlt, HandComputedTwoBlockSystem) {
  // H = [[4, 2, 1, 0], [2, 10, 0, 1], [1, 0, 3, 0], [0, 1, 0, 5]], g = H [1, 2, 3, 4].
  // P_0 = D_0 = [[4, 2], [2, 10]], det 36, W_0 = [[10, -2], [-2, 4]] / 36.
  Eigen::Matrix2d d0;
  d0 << 4, 2, 2, 10;
  Eigen::Matrix2d d1;
  d1 << 3, 0, 0, 5;
  const Eigen::Matrix2d s0 = Eigen::Matrix2d::Identity();  // H(1, 0)
  const Eigen::Vector2d g0(4 + 4 + 3, 2 + 20 + 4);
  const Eigen::Vector2d g1(1 + 9, 2 + 20);
  LdltCell<double, 2> c[2];
  ASSERT_TRUE(sideslip::core::ldlt_forward_first(d0, g0, &c[0]));
  EXPECT_DOUBLE_EQ(c[0].wij(0, 0), 10.0 / 36.0);
  EXPECT_DOUBLE_EQ(c[0].wij(1, 0), -2.0 / 36.0);
  EXPECT_DOUBLE_EQ(c[0].wij(0, 1), -2.0 / 36.0);
  EXPECT_DOUBLE_EQ(c[0].wij(1, 1), 4.0 / 36.0);
  ASSERT_TRUE(sideslip::core::ldlt_forward_next(&c[0], d1, s0, g1, &c[1]));
  sideslip::core::ldlt_back_substitute(c, 2);
  EXPECT_NEAR(c[0].y[0], 1.0, 1e-14);
  EXPECT_NEAR(c[0].y[1], 2.0, 1e-14);
  EXPECT_NEAR(c[1].y[0], 3.0, 1e-14);
  EXPECT_NEAR(c[1].y[1], 4.0, 1e-14);
}

// Marginalising x_0 by the Schur step leaves on x_1 exactly the prior that the dense
// Schur complement H11 - H10 H00^{-1} H01 (and its right-hand side) gives.
TEST(BlockLdlt, SchurStepIsTheMarginalPrior3x3) {
  std::mt19937 rng(99);
  const System<3> s = random_system<3>(&rng, 2);
  LdltCell<double, 3> c0;
  ASSERT_TRUE(sideslip::core::ldlt_forward_first(s.diag[0], s.rhs[0], &c0));
  double p[LdltCell<double, 3>::kPacked];
  double y[3];
  sideslip::core::ldlt_schur(&c0, s.diag[1], s.sub[0], s.rhs[1], p, y);
  const Eigen::Matrix3d h00inv = s.diag[0].inverse();
  const Eigen::Matrix3d ref = s.diag[1] - s.sub[0] * h00inv * s.sub[0].transpose();
  const Eigen::Vector3d ref_g = s.rhs[1] - s.sub[0] * h00inv * s.rhs[0];
  using Cell3 = LdltCell<double, 3>;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(p[Cell3::at(i, j)], ref(i, j), 1e-10 * ref.norm());
    EXPECT_NEAR(y[i], ref_g(i), 1e-10 * ref_g.norm());
  }
}

}  // namespace
