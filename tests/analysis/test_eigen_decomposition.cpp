// The LAPACK eigendecomposition (analysis/eigen_decomposition.h) against the
// former Eigen::EigenSolver path (eigenvectors, then the explicit inverse of
// V), and the results that share it: the eigen table, the margins with a
// shared decomposition, and the parallel sweeps and scans (bit-identical to
// the serial run whatever the thread count).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "analysis/eigen_decomposition.h"
#include "lib/balance.h"
#include "analysis/eigen_table.h"
#include "analysis/frequency_response.h"
#include "analysis/margins.h"
#include "app/case_file.h"
#include "app/run_case.h"
#include "models/case_loader.h"
#include "tests/analysis/large_models.h"
#include "tests/utilities/matrix_near.h"

namespace lvlin {
namespace {

using cd = std::complex<double>;

// The former path: Eigen's real Schur/QR with eigenvectors, then W = V^{-1}.
struct Reference {
  Eigen::VectorXcd values;
  Eigen::MatrixXcd right, left;
  bool defective = false;
};

Reference EigenSolverReference(const Eigen::MatrixXd& a) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(a, true);
  Reference r;
  r.values = es.eigenvalues();
  r.right = es.eigenvectors();
  Eigen::PartialPivLU<Eigen::MatrixXcd> lu(r.right);
  r.defective = !(lu.rcond() > 1e-10);
  if (!r.defective) r.left = lu.inverse();
  return r;
}

// Participation factors |v_k w_k| / sum_j |v_j w_j| of eigenvalue i.
Eigen::VectorXd Participation(const Eigen::MatrixXcd& v, const Eigen::MatrixXcd& w, Eigen::Index i) {
  Eigen::VectorXd p(v.rows());
  for (Eigen::Index k = 0; k < v.rows(); ++k) p(k) = std::abs(v(k, i) * w(i, k));
  return p / p.sum();
}

double Norm1(const Eigen::MatrixXd& a) { return a.cwiseAbs().colwise().sum().maxCoeff(); }

// Matches every LAPACK eigenvalue to the nearest unused reference one and
// checks eigenvalues to `value_tol` ||A||_1 and, where neither path finds A
// defective, every participation factor to `participation_tol` (absolute,
// factors sum to 1). Returns false if either path found A defective: the
// eigenvectors of a (near-)Jordan block are arbitrary to O(sqrt(eps)), so
// two QR implementations need not agree on V's condition, nor on the
// right-only fallback factors of such a model. Eigenvalues of a cluster at
// the origin (reference |lambda| < `origin_cluster`, rad/s) are only
// checked to be in the cluster on both paths: a near-defective cluster of
// multiplicity m splits by O(eps^(1/m)), differently on each path.
bool ExpectMatchesReference(const Eigen::MatrixXd& a, double value_tol, double participation_tol,
                            double origin_cluster = 0.0) {
  const EigenDecomposition eig = ComputeEigenDecomposition(a);
  // Eigen's QR does not balance and LAPACK's dgeevx (balanc 'B') does: the
  // reference takes the balanced A, a similarity by powers of two with the
  // same eigenvalues and participation factors, and the eigenvalues are
  // compared to its norm (a companion-form controller, whose output row
  // reaches 1e8 and, through the actuators' gains, puts entries of 1e12
  // in A, would otherwise set both the reference's errors and the scale).
  Eigen::MatrixXd balanced = a;
  BalanceInPlace(balanced);
  const Reference ref = EigenSolverReference(balanced);
  EXPECT_EQ(eig.size(), ref.values.size());
  if (eig.size() != ref.values.size()) return false;
  const bool vectors = !eig.defective() && !ref.defective;
  const double norm = Norm1(balanced);
  std::vector<char> used(ref.values.size(), 0);
  double worst_value = 0.0, worst_participation = 0.0;
  for (Eigen::Index i = 0; i < eig.values.size(); ++i) {
    Eigen::Index best = -1;
    for (Eigen::Index j = 0; j < ref.values.size(); ++j) {
      if (used[j]) continue;
      if (best < 0 || std::abs(ref.values(j) - eig.values(i)) < std::abs(ref.values(best) - eig.values(i)))
        best = j;
    }
    used[best] = 1;
    if (std::abs(ref.values(best)) < origin_cluster) {
      EXPECT_LT(std::abs(eig.values(i)), origin_cluster) << "reference " << ref.values(best);
    } else {
      worst_value = std::max(worst_value, std::abs(ref.values(best) - eig.values(i)) / norm);
    }
    if (!vectors) continue;
    const Eigen::VectorXd p = Participation(eig.right, eig.left, i);
    const Eigen::VectorXd q = Participation(ref.right, ref.left, best);
    worst_participation = std::max(worst_participation, (p - q).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_value, value_tol);
  EXPECT_LT(worst_participation, participation_tol);
  if (!vectors) return false;
  // W V = I (the probe's condition) and A V = V Lambda, measured in full here.
  const Eigen::MatrixXcd wv = eig.left * eig.right;
  EXPECT_MATRIX_NEAR(wv, Eigen::MatrixXcd::Identity(a.rows(), a.rows()), 1e-9);
  EXPECT_MATRIX_NEAR(a.cast<cd>() * eig.right, eig.right * eig.values.asDiagonal(), 1e-12 * norm);
  return true;
}

LinearModel LargeModel(int modes, int border, unsigned seed) {
  testing::BorderedModalSpec spec;
  spec.num_modes = modes;
  spec.num_border = border;
  spec.seed = seed;
  return testing::ToDense(testing::MakeBorderedModal(spec).model);
}

TEST(EigenDecomposition, MatchesEigenSolverOnTheLargeModels) {
  // 300 states (140 lightly damped modes, 20 border states) and 400 (190, 20).
  EXPECT_TRUE(ExpectMatchesReference(LargeModel(140, 20, 7).A, 1e-13, 1e-10));
  EXPECT_TRUE(ExpectMatchesReference(LargeModel(190, 20, 11).A, 1e-13, 1e-10));
}

TEST(EigenDecomposition, TheEigenTableKeepsItsParticipationFactors) {
  const LinearModel m = LargeModel(140, 20, 7);
  const Reference ref = EigenSolverReference(m.A);
  const std::vector<EigenEntry> table = ComputeEigenTable(m);
  ASSERT_EQ(table.size(), static_cast<size_t>(m.num_states()));
  for (const EigenEntry& e : table) {
    Eigen::Index j = 0;
    (ref.values.array() - e.value).abs().minCoeff(&j);
    const Eigen::VectorXd q = Participation(ref.right, ref.left, j);
    ASSERT_FALSE(e.dominant.empty());
    for (size_t r = 0; r < e.dominant.size(); ++r) {
      const int k = std::stoi(e.dominant[r].substr(1)) - 1;  // "x17" -> 16
      EXPECT_NEAR(e.dominant_participation[r], q(k), 1e-10) << e.value;
    }
    EXPECT_FALSE(e.participation_from_right_only);
  }
}

TEST(EigenDecomposition, LiftoffModelsMatchEigenSolver) {
  const CaseFile liftoff = LoadCaseFile(std::string(LVLIN_SOURCE_DIR) + "/cases/liftoff.toml");
  const RunCaseResult r = RunCase(liftoff.vehicle, liftoff.analysis);
  // The main model and every loop model of the lift-off case; their states
  // span radians to newtons, so the eigenvalues are compared to ||A||_1 of
  // the balanced A. The frozen-time models keep the drift and position
  // integrators: near-defective clusters at the origin (up to four
  // eigenvalues within 1e-5 rad/s, split differently by each QR), checked
  // to stay within 1e-4 rad/s of it, and whose eigenvectors make V near
  // singular (rcond about 1e-10 on both paths), so the participation
  // factors are compared only where neither path falls back. Every other
  // eigenvalue agrees to 1e-11 ||A||_1.
  ExpectMatchesReference(r.main.model.A, 1e-11, 1e-8, 1e-4);
  for (const LinearizedLoop& loop : r.loops) {
    SCOPED_TRACE(loop.spec.name);
    ExpectMatchesReference(loop.taylor.model.A, 1e-11, 1e-8, 1e-4);
  }
}

TEST(EigenDecomposition, DefectiveMatrixHasNoLeftEigenvectors) {
  Eigen::MatrixXd a(2, 2);
  a << 0, 1, 0, 0;  // double integrator: one eigenvector
  const EigenDecomposition eig = ComputeEigenDecomposition(a);
  EXPECT_TRUE(eig.defective());
  EXPECT_EQ(eig.rcond, 0.0);
  EXPECT_EQ(eig.left.size(), 0);
  LinearModel m;
  m.A = a;
  m.B = Eigen::MatrixXd::Zero(2, 1);
  m.C = Eigen::MatrixXd::Zero(1, 2);
  m.D = Eigen::MatrixXd::Zero(1, 1);
  for (const EigenEntry& e : ComputeEigenTable(m)) EXPECT_TRUE(e.participation_from_right_only);
}

TEST(EigenDecomposition, RepeatedEigenvalueFallsBackToTheInverse) {
  // Two identical modes mixed by a similarity: a full 2-dimensional
  // eigenspace per eigenvalue, where LAPACK's left and right vectors need not
  // be biorthogonal.
  Eigen::MatrixXd block(2, 2);
  block << -0.1, 3.0, -3.0, -0.1;
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(4, 4);
  d.topLeftCorner(2, 2) = block;
  d.bottomRightCorner(2, 2) = block;
  Eigen::MatrixXd t(4, 4);
  t << 1, 0.3, -0.2, 0.1, 0.4, 1, 0.2, -0.3, -0.1, 0.5, 1, 0.2, 0.3, -0.2, 0.6, 1;
  const Eigen::MatrixXd a = t * d * t.inverse();
  const EigenDecomposition eig = ComputeEigenDecomposition(a);
  ASSERT_FALSE(eig.defective());
  const Eigen::MatrixXcd wv = eig.left * eig.right;
  EXPECT_MATRIX_NEAR(wv, Eigen::MatrixXcd::Identity(4, 4), 1e-12);
  EXPECT_MATRIX_NEAR(eig.left * a.cast<cd>(), eig.values.asDiagonal() * eig.left, 1e-12);
  // Distinct eigenvalues need no inverse.
  Eigen::MatrixXd distinct = d;
  distinct.bottomRightCorner(2, 2) += 0.5 * Eigen::MatrixXd::Identity(2, 2);
  EXPECT_FALSE(ComputeEigenDecomposition(t * distinct * t.inverse()).left_from_inverse);
}

TEST(EigenDecomposition, EigenvaluesOnlyAgreeAndBadInputThrows) {
  const LinearModel m = LargeModel(40, 10, 3);
  const EigenDecomposition eig = ComputeEigenDecomposition(m.A);
  const Eigen::VectorXcd values = ComputeEigenvalues(m.A);
  ASSERT_EQ(values.size(), eig.values.size());
  EXPECT_MATRIX_NEAR(values, eig.values, 1e-12 * Norm1(m.A));
  EXPECT_THROW(ComputeEigenDecomposition(Eigen::MatrixXd::Zero(2, 3)), std::invalid_argument);
  Eigen::MatrixXd nan = Eigen::MatrixXd::Zero(2, 2);
  nan(0, 1) = std::nan("");
  EXPECT_THROW(ComputeEigenvalues(nan), std::invalid_argument);
  // A decomposition of another matrix is refused by the table and the margins.
  LinearModel other = m;
  other.A *= 1.01;
  EXPECT_THROW(ComputeEigenTable(other, eig), std::invalid_argument);
  MarginOptions o;
  o.open_loop_eigen = std::make_shared<const EigenDecomposition>(eig);
  EXPECT_THROW(ComputeLoopMargins(other, 0, 0, 1.0, o), std::invalid_argument);
}

// The eigenvalue conditions without A's eigenvectors (dgebal, dgehrd,
// dhseqr, dtrevc3 and dtrsna on T) are dgeevx's: the same eigenvalues bit
// for bit, s_i and the balanced norm to round-off; on a lightly damped
// 300-state model, its closed loop and the pitch loop's unstable airframe.
TEST(EigenDecomposition, EigenvalueConditionsAreThoseOfTheFullDecomposition) {
  const LinearModel big = LargeModel(140, 20, 7);
  const Eigen::MatrixXd closed = big.A - big.B.col(0) * big.C.row(0);
  for (const Eigen::MatrixXd& a : {big.A, closed, LargeModel(40, 10, 3).A}) {
    const EigenDecomposition eig = ComputeEigenDecomposition(a);
    const EigenvalueConditions c = ComputeEigenvalueConditions(a);
    ASSERT_EQ(c.values.size(), eig.values.size());
    EXPECT_EQ(c.values, eig.values);
    EXPECT_LT(((c.rcond - eig.value_rcond).array() / eig.value_rcond.array()).abs().maxCoeff(), 1e-12);
    EXPECT_NEAR(c.balanced_norm_1, eig.balanced_norm_1, 1e-14 * eig.balanced_norm_1);
  }
  EXPECT_EQ(ComputeEigenvalueConditions(Eigen::MatrixXd(0, 0)).values.size(), 0);
  EXPECT_THROW(ComputeEigenvalueConditions(Eigen::MatrixXd::Zero(2, 3)), std::invalid_argument);
}

void ExpectSameMargins(const LoopMargins& a, const LoopMargins& b) {
  ASSERT_EQ(a.gain_crossovers.size(), b.gain_crossovers.size());
  ASSERT_EQ(a.phase_crossovers.size(), b.phase_crossovers.size());
  for (size_t i = 0; i < a.gain_crossovers.size(); ++i) {
    EXPECT_EQ(a.gain_crossovers[i].freq_hz, b.gain_crossovers[i].freq_hz);
    EXPECT_EQ(a.gain_crossovers[i].phase_margin_deg, b.gain_crossovers[i].phase_margin_deg);
  }
  for (size_t i = 0; i < a.phase_crossovers.size(); ++i) {
    EXPECT_EQ(a.phase_crossovers[i].freq_hz, b.phase_crossovers[i].freq_hz);
    EXPECT_EQ(a.phase_crossovers[i].gain_margin_db, b.phase_crossovers[i].gain_margin_db);
  }
  EXPECT_EQ(a.nyquist_encirclements, b.nyquist_encirclements);
  EXPECT_EQ(a.nyquist_consistent, b.nyquist_consistent);
  EXPECT_EQ(a.closed_loop_stable, b.closed_loop_stable);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.note, b.note);
}

// The modal scan of a 300-state loop: the same margins from a shared
// decomposition and from the margins' own, and bit-identical on 1, 2 and 3
// threads.
TEST(EigenDecomposition, SharedDecompositionAndThreadCountsGiveIdenticalMargins) {
  LinearModel m = LargeModel(140, 20, 7);
  m.B *= 30.0;  // loop gain high enough for many crossings
  MarginOptions serial;
  serial.threads = 1;
  const LoopMargins base = ComputeLoopMargins(m, 0, 0, 1.0, serial);
  EXPECT_GT(base.gain_crossovers.size() + base.phase_crossovers.size(), 4u);
  MarginOptions shared = serial;
  shared.open_loop_eigen = std::make_shared<const EigenDecomposition>(ComputeEigenDecomposition(m.A));
  ExpectSameMargins(base, ComputeLoopMargins(m, 0, 0, 1.0, shared));
  for (int threads : {2, 3}) {
    SCOPED_TRACE(threads);
    MarginOptions parallel = shared;
    parallel.threads = threads;
    ExpectSameMargins(base, ComputeLoopMargins(m, 0, 0, 1.0, parallel));
  }
}

TEST(EigenDecomposition, BodeSweepIsBitIdenticalOnAnyThreadCountAndFactorsOncePerFrequency) {
  const LinearModel m = LargeModel(140, 20, 7);
  const std::vector<double> f = LogGridHz(0.1, 300.0, 400);
  for (FrequencyResponseMethod method :
       {FrequencyResponseMethod::kHessenberg, FrequencyResponseMethod::kSparse, FrequencyResponseMethod::kBordered}) {
    SCOPED_TRACE(std::string(ToString(method)));
    FrequencyResponseOptions one{.method = method, .threads = 1};
    const std::vector<BodeCurve> base = ComputeBodes(m, {}, f, one);
    ASSERT_EQ(base.size(), static_cast<size_t>(m.num_inputs() * m.num_outputs()));
    for (int threads : {2, 3}) {
      FrequencyResponseOptions many = one;
      many.threads = threads;
      const std::vector<BodeCurve> other = ComputeBodes(m, {}, f, many);
      for (size_t k = 0; k < base.size(); ++k) {
        EXPECT_EQ(base[k].response, other[k].response);
        EXPECT_EQ(base[k].phase_deg, other[k].phase_deg);
      }
    }
    // All inputs from one factorisation: the same as one input at a time.
    const FrequencyResponseEvaluator eval(m, one);
    double worst = 0.0;
    for (size_t k = 0; k < base.size(); ++k) {
      const int input = static_cast<int>(k) / m.num_outputs(), output = static_cast<int>(k) % m.num_outputs();
      for (size_t i = 0; i < f.size(); i += 7) {
        const cd g = eval.Evaluate({.input = input, .output = output}, 2.0 * std::numbers::pi * f[i]);
        worst = std::max(worst, std::abs(base[k].response[i] - g) / std::abs(g));
      }
    }
    EXPECT_LT(worst, 1e-12);
  }
}

}  // namespace
}  // namespace lvlin
