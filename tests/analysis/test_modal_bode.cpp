// ComputeModalBodes (analysis/modal_bode.h): the modal form where it is
// checked, the exact solve elsewhere, against the exact sweep (ComputeBodes).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "analysis/eigen_decomposition.h"
#include "analysis/frequency_response.h"
#include "analysis/modal_bode.h"
#include "analysis/modal_grid.h"
#include "tests/analysis/large_models.h"
#include "tests/analysis/lti_builders.h"
#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

// Largest |a - b| / |b| over every pair and point.
double WorstRelative(const std::vector<BodeCurve>& a, const std::vector<BodeCurve>& b) {
  double worst = 0.0;
  for (size_t k = 0; k < b.size(); ++k)
    for (size_t i = 0; i < b[k].response.size(); ++i)
      worst = std::max(worst, std::abs(a[k].response[i] - b[k].response[i]) / std::abs(b[k].response[i]));
  return worst;
}

bool SameBits(const std::vector<BodeCurve>& a, const std::vector<BodeCurve>& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k)
    if (a[k].response != b[k].response || a[k].mag_db != b[k].mag_db || a[k].phase_deg != b[k].phase_deg ||
        a[k].input != b[k].input || a[k].output != b[k].output)
      return false;
  return true;
}

// 140 lightly damped modes (zeta 0.001 to 0.02) bordered by 20 dense states,
// 300 states, 2 inputs, 3 outputs, on a log grid with the points of every
// mode's peak (as `lvlin analyze` tabulates it).
struct LargeCase {
  LinearModel model = testing::Named(testing::ToDense(testing::MakeBorderedModal({}).model));
  EigenDecomposition eig = ComputeEigenDecomposition(model.A);
  std::vector<double> freq_hz = [this] {
    std::vector<std::complex<double>> values(eig.values.data(), eig.values.data() + eig.size());
    return ModalResponseGridHz({0.05, 500.0, 300}, values);
  }();
};

TEST(ModalBode, MatchesTheExactSweepToOneInABillionAndIsModalAlmostEverywhere) {
  const LargeCase c;
  ASSERT_GT(c.freq_hz.size(), 2000u);  // the modes' points dominate the grid
  ModalBodeSummary how;
  const std::vector<BodeCurve> modal = ComputeModalBodes(c.model, {}, c.freq_hz, c.eig, {}, {}, &how);
  const std::vector<BodeCurve> exact = ComputeBodes(c.model, {}, c.freq_hz);
  ASSERT_EQ(modal.size(), 6u);
  EXPECT_LT(WorstRelative(modal, exact), 2e-9);
  EXPECT_TRUE(how.modal);
  EXPECT_EQ(how.failed_checks, 0);
  EXPECT_GE(how.checks, 140);  // every mode's damped frequency, and the log checks
  EXPECT_LE(how.max_checked_error, 1e-9);
  EXPECT_EQ(how.exact_points, how.checks);
  EXPECT_EQ(how.modal_points + how.exact_points, static_cast<long>(c.freq_hz.size()));
  EXPECT_GT(how.modal_points, static_cast<long>(0.9 * static_cast<double>(c.freq_hz.size())));
  // The curves are those of their responses, in the order of ComputeBodes.
  for (size_t k = 0; k < modal.size(); ++k) {
    EXPECT_EQ(modal[k].input, exact[k].input);
    EXPECT_EQ(modal[k].output, exact[k].output);
    EXPECT_EQ(modal[k].freq_hz, c.freq_hz);
    for (size_t i = 0; i < modal[k].response.size(); i += 97)
      EXPECT_DOUBLE_EQ(modal[k].mag_db[i], 20 * std::log10(std::abs(modal[k].response[i])));
  }
}

TEST(ModalBode, PairsAndThreadCountsGiveTheSameBits) {
  const LargeCase c;
  const std::vector<IoPair> pairs = {{.input = 1, .output = 2}, {.input = 0, .output = 0}};
  const std::vector<BodeCurve> one = ComputeModalBodes(c.model, pairs, c.freq_hz, c.eig, {.threads = 1});
  const std::vector<BodeCurve> three = ComputeModalBodes(c.model, pairs, c.freq_hz, c.eig, {.threads = 3});
  EXPECT_TRUE(SameBits(one, three));
  const std::vector<BodeCurve> all = ComputeModalBodes(c.model, {}, c.freq_hz, c.eig, {.threads = 2});
  ASSERT_EQ(one.size(), 2u);
  EXPECT_EQ(one[0].output, "y3");
  EXPECT_EQ(one[0].input, "u2");
  EXPECT_LT(WorstRelative({one[1]}, {all[0]}), 1e-15);  // u1 -> y1 is the first of all
}

// Where no check passes, every point is solved exactly: the same bits as
// the exact sweep.
TEST(ModalBode, WhereTheChecksFailEveryPointIsTheExactSolve) {
  const LargeCase c;
  ModalBodeOptions strict;
  strict.max_relative_error = 1e-300;  // no modal value is that close
  ModalBodeSummary how;
  const std::vector<BodeCurve> modal = ComputeModalBodes(c.model, {}, c.freq_hz, c.eig, {}, strict, &how);
  EXPECT_TRUE(SameBits(modal, ComputeBodes(c.model, {}, c.freq_hz)));
  EXPECT_TRUE(how.modal);
  EXPECT_EQ(how.failed_checks, how.checks);
  EXPECT_EQ(how.modal_points, 0);
  EXPECT_EQ(how.exact_points, static_cast<long>(c.freq_hz.size()));
}

// A nearly defective A (each block's pair of eigenvalues 6e-9 apart, so V
// is nearly singular but not taken as defective): the checks reject the
// modal form and the result is the exact one.
TEST(ModalBode, ANearlyDefectiveModelStaysExact) {
  const int blocks = 20;
  LinearModel m;
  m.A = Eigen::MatrixXd::Zero(2 * blocks, 2 * blocks);
  for (int k = 0; k < blocks; ++k) {
    const double a = -0.1 * (k + 1);
    m.A.block(2 * k, 2 * k, 2, 2) << a, 1.0, 1e-17, a;
  }
  m.A(0, 2 * blocks - 1) = 0.3;  // couple the blocks
  m.B = Eigen::MatrixXd::Ones(2 * blocks, 1);
  m.C = Eigen::MatrixXd::Ones(1, 2 * blocks);
  m.D = Eigen::MatrixXd::Zero(1, 1);
  m = testing::Named(m);
  const EigenDecomposition eig = ComputeEigenDecomposition(m.A);
  ASSERT_FALSE(eig.defective());
  ASSERT_LT(eig.rcond, 1e-5);
  const std::vector<double> f = LogGridHz(1e-3, 10.0, 400);
  ModalBodeOptions any_size;
  any_size.min_states = 1;
  ModalBodeSummary how;
  const std::vector<BodeCurve> modal = ComputeModalBodes(m, {}, f, eig, {}, any_size, &how);
  EXPECT_TRUE(how.modal);
  EXPECT_LT(WorstRelative(modal, ComputeBodes(m, {}, f)), 1e-9);
  EXPECT_GT(how.failed_checks, 0);  // the modal form is off here, and the checks see it
}

TEST(ModalBode, BelowTheSizeLimitItIsTheExactSweep) {
  const LinearModel m = testing::Named(testing::SecondOrder(2.0, 0.01));
  const EigenDecomposition eig = ComputeEigenDecomposition(m.A);
  const std::vector<double> f = LogGridHz(0.01, 10.0, 200);
  ModalBodeSummary how;
  EXPECT_TRUE(SameBits(ComputeModalBodes(m, {}, f, eig, {}, {}, &how), ComputeBodes(m, {}, f)));
  EXPECT_FALSE(how.modal);
  EXPECT_EQ(how.exact_points, 200);
}

TEST(ModalBode, BadInputIsNamed) {
  const LinearModel m = testing::Named(testing::SecondOrder(2.0, 0.01));
  const EigenDecomposition eig = ComputeEigenDecomposition(m.A);
  const std::vector<double> f = LogGridHz(0.01, 10.0, 20);
  ModalBodeOptions bad;
  bad.max_relative_error = 0.5;
  EXPECT_EQ(bad.Validate(), "max_relative_error must be in [0, 0.001], got 0.5");
  EXPECT_EQ(testing::InvalidArgumentOf([&] { ComputeModalBodes(m, {}, f, eig, {}, bad); }),
            "ComputeModalBodes: max_relative_error must be in [0, 0.001], got 0.5");
  bad = {};
  bad.checks_per_decade = 0;
  EXPECT_EQ(bad.Validate(), "checks_per_decade must be >= 1, got 0");
  const EigenDecomposition other = ComputeEigenDecomposition(testing::SecondOrder(3.0, 0.2).A);
  EXPECT_NE(testing::InvalidArgumentOf([&] { ComputeModalBodes(m, {}, f, other); }).find("ComputeModalBodes"),
            std::string::npos);
  EXPECT_THROW(ComputeModalBodes(m, {{.input = 1, .output = 0}}, f, eig), std::out_of_range);
}

}  // namespace
}  // namespace lvlin
