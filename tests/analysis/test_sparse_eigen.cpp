// Shift-invert Arnoldi eigenvalues in a band against the dense LAPACK solve
// (dgeev) of a 2000-state bordered modal model: every oscillatory mode of
// the band found, none extra.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "analysis/large_models.h"
#include "analysis/sparse_eigen.h"
#include "tests/analysis/test_math.h"

extern "C" void dgeev_(const char* jobvl, const char* jobvr, const int* n, double* a,
                       const int* lda, double* wr, double* wi, double* vl, const int* ldvl,
                       double* vr, const int* ldvr, double* work, const int* lwork, int* info);

namespace lvlin {
namespace {

using cd = std::complex<double>;
using testing::kPi;

std::vector<cd> LapackEigenvalues(Eigen::MatrixXd a) {
  const int n = static_cast<int>(a.rows());
  std::vector<double> wr(n), wi(n);
  int lwork = -1, info = 0, one = 1;
  double query = 0, dummy = 0;
  dgeev_("N", "N", &n, a.data(), &n, wr.data(), wi.data(), &dummy, &one, &dummy, &one, &query,
         &lwork, &info);
  lwork = static_cast<int>(query);
  std::vector<double> work(lwork);
  dgeev_("N", "N", &n, a.data(), &n, wr.data(), wi.data(), &dummy, &one, &dummy, &one, work.data(),
         &lwork, &info);
  EXPECT_EQ(info, 0);
  std::vector<cd> l(n);
  for (int i = 0; i < n; ++i) l[i] = cd(wr[i], wi[i]);
  return l;
}

TEST(SparseEigen, BandOfA2000StateModalModelMatchesDenseLapack) {
  testing::BorderedModalSpec spec;
  spec.num_modes = 990;
  spec.num_border = 20;  // 2000 states
  spec.f_min_hz = 0.2;
  spec.f_max_hz = 300.0;
  const testing::BorderedModal bm = testing::MakeBorderedModal(spec);
  const double fmin = 1.0, fmax = 5.0;
  const BandEigenResult r = SparseEigenvaluesInBand(bm.model.A, fmin, fmax);
  std::vector<cd> ref;
  for (const cd& l : LapackEigenvalues(Eigen::MatrixXd(bm.model.A))) {
    const double f = std::abs(l) / (2 * kPi);
    if (l.imag() > 0 && f >= fmin && f <= fmax && -l.real() <= 0.3 * std::abs(l)) ref.push_back(l);
  }
  std::sort(ref.begin(), ref.end(), [](cd a, cd b) { return std::abs(a) < std::abs(b); });
  ASSERT_GT(ref.size(), 200u);
  for (const cd& l : ref) {
    bool hit = false;
    for (const cd& x : r.eigenvalues) hit = hit || std::abs(x - l) < 1e-6 * std::abs(l);
    if (!hit) ADD_FAILURE() << "missing " << l << " f " << std::abs(l) / (2 * kPi);
  }
  ASSERT_EQ(r.eigenvalues.size(), ref.size());
  double worst = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    worst = std::max(worst, std::abs(r.eigenvalues[i] - ref[i]) / std::abs(ref[i]));
  }
  EXPECT_LT(worst, 1e-9);
  // Damping ratios to 1e-6 absolute (the lightest are 0.001).
  for (size_t i = 0; i < ref.size(); ++i) {
    EXPECT_NEAR(-r.eigenvalues[i].real() / std::abs(r.eigenvalues[i]),
                -ref[i].real() / std::abs(ref[i]), 1e-6);
  }
  RecordProperty("modes_in_band", static_cast<int>(ref.size()));
  RecordProperty("shifts", r.shifts);
  RecordProperty("operator_applies", r.operator_applies);
}

TEST(SparseEigen, BadBandIsRejected) {
  Eigen::SparseMatrix<double> a(2, 2);
  a.insert(0, 0) = -1.0;
  a.insert(1, 1) = -2.0;
  EXPECT_THROW(SparseEigenvaluesInBand(a, 5.0, 1.0), std::invalid_argument);
  EXPECT_THROW(SparseEigenvaluesInBand(a, -1.0, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace lvlin
