// Diagonal balancing (lib/balance.h): the sparse form gives the dense
// form's scaling and matrix bit for bit, and the scaling is exact.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/SparseCore>

#include "lib/balance.h"
#include "tests/utilities/matrix_near.h"

namespace lvlin {
namespace {

// A 5th-order companion form whose last row spans ten decades beside a
// sparse random block of unit entries, coupled both ways.
Eigen::MatrixXd BadlyScaled() {
  const double a[5] = {1.4e2, 1.3e4, 5.5e5, 1.4e8, 1.1e12};
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(12, 12);
  for (int i = 0; i < 4; ++i) m(i, i + 1) = 1.0;
  for (int j = 0; j < 5; ++j) m(4, j) = -a[4 - j];
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 5; i < 12; ++i)
    for (int j = 5; j < 12; ++j)
      if ((i * 7 + j * 3) % 4 == 0 || i == j) m(i, j) = u(rng);
  m(4, 7) = 0.3;
  m(9, 0) = 2e6;
  return m;
}

TEST(Balance, TheSparseFormIsTheDenseFormBitForBit) {
  Eigen::MatrixXd dense = BadlyScaled();
  const Eigen::MatrixXd original = dense;
  Eigen::SparseMatrix<double> sparse = dense.sparseView(0.0, 0.0);
  const Eigen::VectorXd d_dense = BalanceInPlace(dense);
  const Eigen::VectorXd d_sparse = BalanceInPlace(sparse);
  ASSERT_EQ(d_sparse.size(), 12);
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(d_sparse(i), d_dense(i)) << i;
    EXPECT_EQ(std::exp2(std::round(std::log2(d_dense(i)))), d_dense(i)) << i;  // a power of two
  }
  EXPECT_EQ(Eigen::MatrixXd(sparse), dense);
  // S^-1 A S, exactly: entry (i, j) is (a_ij d_j) / d_i, rounded once each
  // (d is a power of two, so there is no rounding at all).
  const Eigen::MatrixXd scaled = ((original * d_dense.asDiagonal()).array().colwise() / d_dense.array()).matrix();
  EXPECT_MATRIX_NEAR(dense, scaled, 0.0);
  // Balanced: the companion's 1e12 is gone, every row and column within a
  // few decades.
  EXPECT_GT(original.cwiseAbs().maxCoeff(), 1e12);
  EXPECT_LT(dense.cwiseAbs().maxCoeff(), 1e7);
}

}  // namespace
}  // namespace lvlin
