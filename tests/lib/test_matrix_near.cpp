// The matrix comparisons of the tests (tests/utilities/matrix_near.h): what
// passes, what fails, and the message a failure prints.

#include "tests/utilities/matrix_near.h"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include <Eigen/Dense>

namespace lvlin {
namespace {

using cd = std::complex<double>;
using testing::MatrixNear;
using testing::MatrixRelativeNear;

const Eigen::MatrixXd kA{{1, 2}, {3, 4}};

TEST(MatrixNear, PassesWithinTheAbsoluteTolerance) {
  EXPECT_MATRIX_NEAR(kA, kA, 0.0);
  Eigen::MatrixXd b = kA;
  b(1, 0) += 1e-10;
  EXPECT_MATRIX_NEAR(b, kA, 1e-9);
  EXPECT_MATRIX_NEAR(kA, b, 1e-9);
  // Expressions, fixed sizes, vectors, arrays and an inclusive bound.
  EXPECT_MATRIX_NEAR(kA - kA, Eigen::Matrix2d::Zero(), 0.0);
  EXPECT_MATRIX_NEAR(Eigen::Vector3d(1, 2, 3), (Eigen::VectorXd{{1, 2, 3.5}}), 0.5);
  EXPECT_MATRIX_NEAR(Eigen::Array2d(1, 2), Eigen::Array2d(1, 2.25), 0.25);
  EXPECT_MATRIX_NEAR(Eigen::MatrixXd(0, 3), Eigen::MatrixXd(0, 3), 0.0);
  EXPECT_MATRIX_NEAR(Eigen::Vector2d(0.0, 1), Eigen::Vector2d(-0.0, 1), 0.0);  // values, not bits
  ASSERT_MATRIX_NEAR(kA, kA, 0.0);
}

TEST(MatrixNear, ComplexEntriesCompareByModulus) {
  const Eigen::Vector2cd a(cd(1, 1), cd(0, 2));
  const Eigen::Vector2cd b(cd(1.3, 1.4), cd(0, 2));  // |difference| 0.5
  EXPECT_MATRIX_NEAR(a, b, 0.5);
  EXPECT_FALSE(MatrixNear("a", "b", "0.49", a, b, 0.49));
  // A real matrix against a complex one.
  EXPECT_MATRIX_NEAR(kA, kA.cast<cd>(), 0.0);
}

TEST(MatrixNear, FailsOnTheWorstEntryWithBothMatricesPrinted) {
  Eigen::MatrixXd b = kA;
  b(1, 0) = 3.25;
  b(0, 1) = 2.125;
  const ::testing::AssertionResult r = MatrixNear("kA", "b", "0.2", kA, b, 0.2);
  ASSERT_FALSE(r);
  EXPECT_EQ(std::string(r.message()),
            "Matrices differ: kA (2x2) vs b (2x2)\n"
            "  worst entry (1, 0): 3 vs 3.25, |difference| 0.25\n"
            "  tolerance: 0.2 = 0.2, absolute\n"
            "  kA =\n"
            "    1 2\n"
            "    3 4\n"
            "  b =\n"
            "       1 2.125\n"
            "    3.25     4\n");
  EXPECT_NONFATAL_FAILURE(EXPECT_MATRIX_NEAR(kA, b, 0.2), "worst entry (1, 0): 3 vs 3.25, |difference| 0.25");
  EXPECT_NONFATAL_FAILURE(EXPECT_MATRIX_NEAR(kA, b, 0.2), "tolerance: 0.2 = 0.2, absolute");
  // Just outside the bound fails; the shortest form prints the double itself.
  const double tol = std::nextafter(0.25, 0.0);
  EXPECT_NONFATAL_FAILURE(EXPECT_MATRIX_NEAR(kA, b, tol), "tolerance: tol = 0.24999999999999997, absolute");
}

TEST(MatrixNear, FailsOnDifferentSizes) {
  const Eigen::VectorXd column = Eigen::VectorXd::Zero(3);
  const Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(3);
  EXPECT_EQ(std::string(MatrixNear("column", "row", "1", column, row, 1.0).message()),
            "Sizes differ: column is 3x1, row is 1x3");
  EXPECT_NONFATAL_FAILURE(EXPECT_MATRIX_NEAR(kA, Eigen::MatrixXd::Zero(2, 3), 10.0),
                          "Sizes differ: kA is 2x2, Eigen::MatrixXd::Zero(2, 3) is 2x3");
}

TEST(MatrixNear, NaNAlwaysFailsAndIsTheWorstEntry) {
  Eigen::Vector3d a(1, 2, 3), b(1, 2, 3);
  a(0) = 100;
  a(2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NONFATAL_FAILURE(EXPECT_MATRIX_NEAR(a, b, 1e300), "worst entry (2, 0): nan vs 3, |difference| nan");
  EXPECT_NONFATAL_FAILURE(EXPECT_MATRIX_NEAR(b, b, std::numeric_limits<double>::quiet_NaN()), "worst entry");
}

TEST(MatrixNear, LargeMatricesPrintOnlyTheirSizes) {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Zero(13, 2);
  Eigen::MatrixXd b = a;
  b(12, 1) = 1;
  const std::string message = MatrixNear("a", "b", "0", a, b, 0.0).message();
  EXPECT_EQ(message,
            "Matrices differ: a (13x2) vs b (13x2)\n"
            "  worst entry (12, 1): 0 vs 1, |difference| 1\n"
            "  tolerance: 0 = 0, absolute\n"
            "  (13x2: larger than 12x12, not printed)\n");
  // 12 x 12 is still printed.
  const Eigen::MatrixXd c = Eigen::MatrixXd::Zero(12, 12), d = Eigen::MatrixXd::Identity(12, 12);
  EXPECT_NE(std::string(MatrixNear("c", "d", "0", c, d, 0.0).message()).find("  d =\n    1 0 0"), std::string::npos);
}

TEST(MatrixRelativeNear, ScalesTheToleranceByTheLargestExpectedEntry) {
  // max |kA| = 4: a relative 1e-3 allows 4e-3 on every entry, the small ones too.
  Eigen::MatrixXd b = kA;
  b(0, 0) += 3.9e-3;
  EXPECT_MATRIX_RELATIVE_NEAR(b, kA, 1e-3);
  b(0, 0) = 1 + 0x1p-7;  // 1.0078125, exactly
  const ::testing::AssertionResult r = MatrixRelativeNear("b", "kA", "1e-3", b, kA, 1e-3);
  ASSERT_FALSE(r);
  EXPECT_NE(std::string(r.message()).find("  worst entry (0, 0): 1.0078125 vs 1, |difference| 0.0078125\n"
                                          "  tolerance: 1e-3 = 0.001, relative to max |kA| = 4: |difference| <= 0.004\n"),
            std::string::npos)
      << r.message();
  EXPECT_NONFATAL_FAILURE(EXPECT_MATRIX_RELATIVE_NEAR(b, kA, 1e-3), "relative to max |kA| = 4");
  // The scale is the SECOND matrix's: swapping them changes the bound.
  EXPECT_MATRIX_RELATIVE_NEAR((Eigen::Vector2d(0, 10)), (Eigen::Vector2d(0.5, 10)), 0.05);
  EXPECT_NONFATAL_FAILURE(EXPECT_MATRIX_RELATIVE_NEAR((Eigen::Vector2d(0, 1)), (Eigen::Vector2d(0.5, 0)), 0.9),
                          "relative to max |(Eigen::Vector2d(0.5, 0))| = 0.5");
}

TEST(MatrixRelativeNear, AZeroReferenceAsksForZeros) {
  EXPECT_MATRIX_RELATIVE_NEAR(Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Zero(), 1.0);
  EXPECT_NONFATAL_FAILURE(
      EXPECT_MATRIX_RELATIVE_NEAR(Eigen::Vector2d(1e-300, 0), Eigen::Vector2d::Zero(), 1.0),
      "|difference| <= 0\n");
}

TEST(MatrixRelativeNear, ComplexReference) {
  const Eigen::Vector2cd ref(cd(3, 4), cd(0, 1));  // max modulus 5
  Eigen::Vector2cd a = ref;
  a(1) += cd(0, 0x1p-38);  // |difference| 3.6e-12, below 1e-12 * 5
  EXPECT_MATRIX_RELATIVE_NEAR(a, ref, 1e-12);
  EXPECT_NONFATAL_FAILURE(EXPECT_MATRIX_RELATIVE_NEAR(a, ref, 0.7e-12), "worst entry (1, 0): (0,1.");
  EXPECT_NONFATAL_FAILURE(EXPECT_MATRIX_RELATIVE_NEAR(a, ref, 0.7e-12), ") vs (0,1), |difference| 3.637978807091713e-12");
}

}  // namespace
}  // namespace lvlin
