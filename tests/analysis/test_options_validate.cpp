// The numerical options validate themselves (lib/option_check.h): the
// defaults pass, a bad field is named with its value, and the searches that
// take the options refuse them with std::invalid_argument naming the search.

#include <gtest/gtest.h>

#include <Eigen/SparseCore>
#include <limits>
#include <stdexcept>
#include <string>

#include "analysis/csi.h"
#include "analysis/frequency_response.h"
#include "analysis/margins.h"
#include "analysis/mixed_precision_refinement.h"
#include "analysis/modal_grid.h"
#include "analysis/sparse_eigen.h"
#include "lib/linear_model.h"
#include "tests/analysis/lti_builders.h"
#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

using testing::InvalidArgumentOf;

// L = 2 / (s + 1).
LinearModel FirstOrderLoop() { return testing::FromPolynomials({2.0}, {1.0, 1.0}); }

TEST(OptionsValidate, MarginOptionsNameTheirFirstBadField) {
  EXPECT_EQ(MarginOptions{}.Validate(), "");
  MarginOptions o;
  o.points_per_decade = 0;
  EXPECT_EQ(o.Validate(), "points_per_decade must be >= 1, got 0");
  o = {};
  o.min_freq_rad_s = 10;
  o.max_freq_rad_s = 1;
  EXPECT_EQ(o.Validate(), "min_freq_rad_s (10) must be below max_freq_rad_s (1)");
  o = {};
  o.rel_tol_freq = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(o.Validate(), "rel_tol_freq must be in (0, 0.01], got nan");
  o = {};
  o.threads = -1;
  EXPECT_EQ(InvalidArgumentOf([&] { ComputeLoopMargins(FirstOrderLoop(), 0, 0, 1.0, o); }),
            "ComputeLoopMargins: threads must be >= 0, got -1");
  EXPECT_NO_THROW(ComputeLoopMargins(FirstOrderLoop(), 0, 0, 1.0, MarginOptions{}));
}

TEST(OptionsValidate, CsiOptionsNameTheirOwnAndTheirMarginsFields) {
  EXPECT_EQ(CsiOptions{}.Validate(), "");
  CsiOptions o;
  o.window_ratio = 1.0;
  EXPECT_EQ(o.Validate(), "window_ratio must exceed 1, got 1");
  o = {};
  o.margins.mode_halfwidths = -2;
  EXPECT_EQ(o.Validate(), "margins.mode_halfwidths must be positive, got -2");
  o = {};
  o.max_log_step = 0;
  const LinearModel m = FirstOrderLoop();
  EXPECT_EQ(InvalidArgumentOf([&] {
              AnalyzeCsi(m, 0, 0, 1.0, {}, CsiCriteria{}, o, ComputeLoopMargins(m, 0, 0, 1.0, MarginOptions{}));
            }),
            "AnalyzeCsi: max_log_step must be in (0, 0.1], got 0");
}

TEST(OptionsValidate, FrequencyResponseOptionsAreCheckedByTheEvaluator) {
  EXPECT_EQ(FrequencyResponseOptions{}.Validate(), "");
  FrequencyResponseOptions o;
  o.sparse_max_density = 2;
  EXPECT_EQ(o.Validate(), "sparse_max_density must be in [0, 1], got 2");
  o = {};
  o.bordered_max_block = 0;
  EXPECT_EQ(InvalidArgumentOf([&] { FrequencyResponseEvaluator(FirstOrderLoop(), o); }),
            "FrequencyResponseEvaluator: bordered_max_block must be >= 1, got 0");
  EXPECT_EQ(InvalidArgumentOf([&] { ComputeBodes(FirstOrderLoop(), {}, {1.0}, o); }),
            "FrequencyResponseEvaluator: bordered_max_block must be >= 1, got 0");
}

TEST(OptionsValidate, ModalGridOptionsAreCheckedByTheGrid) {
  EXPECT_EQ(ModalGridOptions{}.Validate(), "");
  ModalGridOptions o;
  o.points_per_mode = 0;
  EXPECT_EQ(o.Validate(), "points_per_mode must be >= 1, got 0");
  o = {};
  o.tail_ratio = 1;
  EXPECT_EQ(o.Validate(), "tail_ratio must exceed 1, got 1");
  o = {};
  o.max_log_step_halfwidths = -1;
  EXPECT_EQ(InvalidArgumentOf([&] { ModalResponseGridHz({0.1, 10.0, 10}, {}, o); }),
            "ModalResponseGridHz: max_log_step_halfwidths must be positive, got -1");
}

TEST(OptionsValidate, MixedPrecisionRefinementOptionsAreCheckedBeforeTheSolve) {
  EXPECT_EQ(MixedPrecisionRefinementOptions{}.Validate(), "");
  MixedPrecisionRefinementOptions o;
  o.max_steps = -1;
  EXPECT_EQ(o.Validate(), "max_steps must be >= 0, got -1");
  o = {};
  o.tolerance = 0;
  EXPECT_EQ(o.Validate(), "tolerance must be in (0, 1], got 0");
  // 1 x 1: (s - a) x = b, y = c x; the solve is never reached.
  const Eigen::MatrixXd a = Eigen::MatrixXd::Constant(1, 1, -1.0), c = Eigen::MatrixXd::Ones(1, 1),
                        d = Eigen::MatrixXd::Zero(1, 1);
  const Eigen::MatrixXcd b = Eigen::MatrixXcd::Ones(1, 1), x0 = Eigen::MatrixXcd::Constant(1, 1, 0.5);
  auto solve = [](Eigen::MatrixXcd& r) { r /= 2.0; };
  EXPECT_EQ(InvalidArgumentOf([&] { RefinedOutput(a, c, d, {1.0, 0.0}, b, x0, solve, true, o); }),
            "RefinedOutput: tolerance must be in (0, 1], got 0");
}

TEST(OptionsValidate, BandEigenOptionsAreCheckedByTheSearch) {
  EXPECT_EQ(BandEigenOptions{}.Validate(), "");
  BandEigenOptions o;
  o.krylov_dimension = 1;
  EXPECT_EQ(o.Validate(), "krylov_dimension must be >= 2, got 1");
  o = {};
  o.tolerance = 1;
  EXPECT_EQ(o.Validate(), "tolerance must be below 1, got 1");
  o = {};
  o.max_damping = -0.1;
  EXPECT_EQ(o.Validate(), "max_damping must be in [0, 1], got -0.1");
  o = {};
  o.max_shifts = 0;
  Eigen::SparseMatrix<double> a(2, 2);
  a.insert(0, 1) = 1.0;
  a.insert(1, 0) = -1.0;
  EXPECT_EQ(InvalidArgumentOf([&] { SparseEigenvaluesInBand(a, 0.01, 1.0, o); }),
            "SparseEigenvaluesInBand: max_shifts must be >= 1, got 0");
}

}  // namespace
}  // namespace lvlin
