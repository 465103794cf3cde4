// Block-tridiagonal Cholesky vs a dense Eigen LLT of the same system.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include <Eigen/Dense>

#include "sideslip/core/block_tridiagonal.hpp"
#include "test_support.hpp"

namespace {

using sideslip::core::BlockCholeskyCell;
using sideslip::core::Mat2;
using sideslip::core::Vec2;

struct System {
  std::vector<Mat2<double>> diag;
  std::vector<Mat2<double>> sub;  // sub[j] = H(j+1, j)
  std::vector<Vec2<double>> rhs;
  Eigen::MatrixXd dense() const {
    const int n = static_cast<int>(diag.size());
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    for (int j = 0; j < n; ++j) {
      h.block<2, 2>(2 * j, 2 * j) = diag[static_cast<std::size_t>(j)];
      if (j + 1 < n) {
        h.block<2, 2>(2 * j + 2, 2 * j) = sub[static_cast<std::size_t>(j)];
        h.block<2, 2>(2 * j, 2 * j + 2) = sub[static_cast<std::size_t>(j)].transpose();
      }
    }
    return h;
  }
  Eigen::VectorXd dense_rhs() const {
    Eigen::VectorXd g(2 * static_cast<int>(rhs.size()));
    for (std::size_t j = 0; j < rhs.size(); ++j) g.segment<2>(2 * static_cast<int>(j)) = rhs[j];
    return g;
  }
};

// Random SPD block-tridiagonal H = J^T J + eps I from a random block-bidiagonal J.
System random_system(std::mt19937* rng, int n) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::vector<Mat2<double>> jd(static_cast<std::size_t>(n));
  std::vector<Mat2<double>> jo(static_cast<std::size_t>(n));
  for (auto& m : jd) m << 2.0 + nd(*rng), nd(*rng), nd(*rng), 2.0 + nd(*rng);
  for (auto& m : jo) m << nd(*rng), nd(*rng), nd(*rng), nd(*rng);
  // J has block rows r: [.. jo[r-1] at col r-1, jd[r] at col r ..]
  System s;
  for (int j = 0; j < n; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    Mat2<double> d = jd[uj].transpose() * jd[uj] + 0.1 * Mat2<double>::Identity();
    if (j + 1 < n) d += jo[uj].transpose() * jo[uj];
    s.diag.push_back(d);
    if (j + 1 < n) s.sub.push_back(jd[uj + 1].transpose() * jo[uj]);
    s.rhs.push_back(Vec2<double>(nd(*rng), nd(*rng)));
  }
  return s;
}

// Solve with the project's primitives; returns false if a pivot failed.
bool block_solve(const System& s, std::vector<BlockCholeskyCell<double>>* cells,
                 std::size_t* failed_block) {
  const std::size_t n = s.diag.size();
  cells->assign(n, BlockCholeskyCell<double>{});
  for (std::size_t j = 0; j < n; ++j) {
    const bool ok = j == 0 ? sideslip::core::block_forward_first(s.diag[0], s.rhs[0], &(*cells)[0])
                           : sideslip::core::block_forward_next(
                                 &(*cells)[j - 1], s.diag[j], s.sub[j - 1], s.rhs[j], &(*cells)[j]);
    if (!ok) {
      *failed_block = j;
      return false;
    }
  }
  sideslip::core::block_back_substitute(cells->data(), n);
  return true;
}

TEST(BlockTridiagonal, MatchesDenseLltOnRandomSpdSystems) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 12;
    const System s = random_system(&rng, n);
    std::vector<BlockCholeskyCell<double>> cells;
    std::size_t failed = 0;
    ASSERT_TRUE(block_solve(s, &cells, &failed)) << "trial " << trial;
    const Eigen::VectorXd ref = s.dense().llt().solve(s.dense_rhs());
    Eigen::VectorXd x(2 * n);
    for (int j = 0; j < n; ++j) x.segment<2>(2 * j) = cells[static_cast<std::size_t>(j)].y;
    EXPECT_LE((x - ref).norm() / ref.norm(), 1e-10) << "trial " << trial;

    // Marginal covariances vs the dense inverse.
    std::vector<Mat2<double>> cov(static_cast<std::size_t>(n));
    sideslip::core::block_marginal_covariances(cells.data(), cells.size(), 0, cov.data());
    const Eigen::MatrixXd inv = s.dense().inverse();
    for (int j = 0; j < n; ++j) {
      const Eigen::Matrix2d ref_block = inv.block<2, 2>(2 * j, 2 * j);
      EXPECT_LE((cov[static_cast<std::size_t>(j)] - ref_block).norm() / ref_block.norm(), 1e-10)
          << "trial " << trial << " block " << j;
    }
  }
}

TEST(BlockTridiagonal, ReportsNonSpdSystemInsteadOfSolving) {
  std::mt19937 rng(7);
  System s = random_system(&rng, 6);
  // Make block 3 indefinite after elimination: a negative diagonal entry.
  s.diag[3](1, 1) = -5.0;
  std::vector<BlockCholeskyCell<double>> cells;
  std::size_t failed = 99;
  EXPECT_FALSE(block_solve(s, &cells, &failed));
  EXPECT_EQ(failed, 3U);
  // A singular first block is reported too.
  System z = random_system(&rng, 3);
  z.diag[0].setZero();
  EXPECT_FALSE(block_solve(z, &cells, &failed));
  EXPECT_EQ(failed, 0U);
  // NaN is never accepted as a pivot.
  System q = random_system(&rng, 3);
  q.diag[1](0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(block_solve(q, &cells, &failed));
  EXPECT_EQ(failed, 1U);
}

// The block LDL^T (Thomas) form the estimators use, against the same dense
// references as the Cholesky form above.
bool ldlt_solve(const System& s, std::vector<sideslip::core::BlockLdltCell<double>>* cells,
                std::size_t* failed_block) {
  const std::size_t n = s.diag.size();
  cells->assign(n, sideslip::core::BlockLdltCell<double>{});
  for (std::size_t j = 0; j < n; ++j) {
    const bool ok = j == 0 ? sideslip::core::ldlt_forward_first(s.diag[0], s.rhs[0], &(*cells)[0])
                           : sideslip::core::ldlt_forward_next(
                                 &(*cells)[j - 1], s.diag[j], s.sub[j - 1], s.rhs[j], &(*cells)[j]);
    if (!ok) {
      *failed_block = j;
      return false;
    }
  }
  sideslip::core::ldlt_back_substitute(cells->data(), n);
  return true;
}

TEST(BlockLdlt, MatchesDenseLltAndInverseOnRandomSpdSystems) {
  std::mt19937 rng(54321);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 12;
    const System s = random_system(&rng, n);
    std::vector<sideslip::core::BlockLdltCell<double>> cells;
    std::size_t failed = 0;
    ASSERT_TRUE(ldlt_solve(s, &cells, &failed)) << "trial " << trial;
    const Eigen::VectorXd ref = s.dense().llt().solve(s.dense_rhs());
    Eigen::VectorXd x(2 * n);
    for (int j = 0; j < n; ++j) {
      x(2 * j) = cells[static_cast<std::size_t>(j)].y0;
      x(2 * j + 1) = cells[static_cast<std::size_t>(j)].y1;
    }
    EXPECT_LE((x - ref).norm() / ref.norm(), 1e-10) << "trial " << trial;
    const Eigen::MatrixXd inv = s.dense().inverse();
    Mat2<double> sigma = sideslip::core::ldlt_last_covariance(cells[cells.size() - 1]);
    for (int j = n - 1; j >= 0; --j) {
      if (j < n - 1) {
        sigma = sideslip::core::ldlt_covariance_step(cells[static_cast<std::size_t>(j)], sigma);
      }
      const Eigen::Matrix2d ref_block = inv.block<2, 2>(2 * j, 2 * j);
      EXPECT_LE((sigma - ref_block).norm() / ref_block.norm(), 1e-10)
          << "trial " << trial << " block " << j;
    }
  }
}

TEST(BlockLdlt, ReportsNonSpdSystemInsteadOfSolving) {
  std::mt19937 rng(7);
  System s = random_system(&rng, 6);
  s.diag[3](1, 1) = -5.0;
  std::vector<sideslip::core::BlockLdltCell<double>> cells;
  std::size_t failed = 99;
  EXPECT_FALSE(ldlt_solve(s, &cells, &failed));
  EXPECT_EQ(failed, 3U);
  System z = random_system(&rng, 3);
  z.diag[0].setZero();
  EXPECT_FALSE(ldlt_solve(z, &cells, &failed));
  EXPECT_EQ(failed, 0U);
  System q = random_system(&rng, 3);
  q.diag[1](0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(ldlt_solve(q, &cells, &failed));
  EXPECT_EQ(failed, 1U);
  // A semidefinite block ([[1, 1], [1, 1]]) is rejected like cholesky2 rejects it.
  System p = random_system(&rng, 2);
  p.diag[0] << 1, 1, 1, 1;
  EXPECT_FALSE(ldlt_solve(p, &cells, &failed));
  EXPECT_EQ(failed, 0U);
}

TEST(BlockLdlt, HandComputedTwoBlockSystem) {
  // H = [[4, 2, 1, 0], [2, 10, 0, 1], [1, 0, 3, 0], [0, 1, 0, 5]], g = H [1, 2, 3, 4].
  // P_0 = D_0 = [[4, 2], [2, 10]], det 36, W_0 = [[10, -2], [-2, 4]] / 36.
  Mat2<double> d0;
  d0 << 4, 2, 2, 10;
  Mat2<double> d1;
  d1 << 3, 0, 0, 5;
  Mat2<double> s0 = Mat2<double>::Identity();  // H(1, 0)
  const Vec2<double> g0(4 + 4 + 3, 2 + 20 + 4);
  const Vec2<double> g1(1 + 9, 2 + 20);
  sideslip::core::BlockLdltCell<double> c[2];
  ASSERT_TRUE(sideslip::core::ldlt_forward_first(d0, g0, &c[0]));
  EXPECT_DOUBLE_EQ(c[0].w00, 10.0 / 36.0);
  EXPECT_DOUBLE_EQ(c[0].w10, -2.0 / 36.0);
  EXPECT_DOUBLE_EQ(c[0].w11, 4.0 / 36.0);
  ASSERT_TRUE(sideslip::core::ldlt_forward_next(&c[0], d1, s0, g1, &c[1]));
  sideslip::core::ldlt_back_substitute(c, 2);
  EXPECT_NEAR(c[0].y0, 1.0, 1e-14);
  EXPECT_NEAR(c[0].y1, 2.0, 1e-14);
  EXPECT_NEAR(c[1].y0, 3.0, 1e-14);
  EXPECT_NEAR(c[1].y1, 4.0, 1e-14);
}

TEST(Cholesky2, HandComputedFactor) {
  // [[4, 2], [2, 10]] = L L^T with L = [[2, 0], [1, 3]].
  Mat2<double> a;
  a << 4, 2, 2, 10;
  sideslip::core::LowerChol2<double> l;
  ASSERT_TRUE(sideslip::core::cholesky2(a, &l));
  EXPECT_DOUBLE_EQ(l.l00, 2.0);
  EXPECT_DOUBLE_EQ(l.l10, 1.0);
  EXPECT_DOUBLE_EQ(l.l11, 3.0);
  // Solve [[4,2],[2,10]] x = [10.6, 26] -> x = [1.5, 2.3].
  const Vec2<double> y = sideslip::core::solve_lower(l, Vec2<double>(10.6, 26));
  const Vec2<double> x = sideslip::core::solve_lower_transpose(l, y);
  EXPECT_NEAR(x(0), 1.5, 1e-14);
  EXPECT_NEAR(x(1), 2.3, 1e-14);
  Mat2<double> semi;
  semi << 1, 1, 1, 1;  // singular
  EXPECT_FALSE(sideslip::core::cholesky2(semi, &l));
}

}  // namespace
