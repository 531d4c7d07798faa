// The sparse (KLU) and bordered (Schur complement) frequency-response paths
// against the dense paths, on a bordered modal model like a flexible
// launcher's, right at the resonances of its lowest, most lightly damped
// modes; detection of the bordered structure; automatic method choice; poles.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <thread>

#include <Eigen/Eigenvalues>

#include "analysis/bordered_shifted_solve.h"
#include "analysis/frequency_response.h"
#include "analysis/large_models.h"
#include "tests/analysis/lti_builders.h"
#include "analysis/sparse_shifted_lu.h"
#include "lib/errors.h"
#include "tests/utilities/input_error.h"
#include "tests/utilities/matrix_near.h"
#include "tests/analysis/test_math.h"

namespace lvlin {
namespace {

using testing::cd;
using testing::kPi;

double MaxRelDiff(const Eigen::MatrixXcd& a, const Eigen::MatrixXcd& ref) {
  return (a - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
}

const FrequencyResponseOptions kSparse{.method = FrequencyResponseMethod::kSparse};
const FrequencyResponseOptions kDense{.method = FrequencyResponseMethod::kHessenberg};
const FrequencyResponseOptions kBordered{.method = FrequencyResponseMethod::kBordered};

struct Fixture {
  testing::BorderedModal bm = testing::MakeBorderedModal({});
  LinearModel dense = testing::ToDense(bm.model);
  Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(dense.A, false).eigenvalues();
};

const Fixture& F() {
  static const Fixture f;
  return f;
}

// Frequencies (rad/s) where the response is hardest: the damped natural
// frequencies of the lightest-damped coupled modes among the lowest ones.
std::vector<double> ResonancesOfLowLightModes(const Eigen::VectorXcd& eig, int count) {
  std::vector<std::pair<double, double>> modes;  // (zeta, w_d)
  for (const cd& l : eig) {
    if (l.imag() > 0 && l.imag() < 2 * kPi * 5.0) modes.push_back({-l.real() / std::abs(l), l.imag()});
  }
  std::sort(modes.begin(), modes.end());
  std::vector<double> w;
  for (int i = 0; i < count && i < static_cast<int>(modes.size()); ++i) w.push_back(modes[i].second);
  return w;
}

TEST(SparseFrequencyResponse, TestModelIsStableLightlyDampedAndSparse) {
  const Fixture& f = F();
  EXPECT_EQ(f.dense.num_states(), 300);
  double zeta_min = 1.0;
  for (const cd& l : f.eig) {
    EXPECT_LT(l.real(), 0.0);
    if (l.imag() > 0) zeta_min = std::min(zeta_min, -l.real() / std::abs(l));
  }
  EXPECT_LT(zeta_min, 0.0012);  // coupling leaves the lightest mode near zeta = 0.001
  const double density = static_cast<double>(f.bm.model.A.nonZeros()) / (300.0 * 300.0);
  EXPECT_LT(density, 0.15);
  EXPECT_EQ(FrequencyResponseEvaluator(f.dense).method(), FrequencyResponseMethod::kBordered);
}

TEST(SparseFrequencyResponse, AgreesWithDenseLuToOneInABillionIncludingLightlyDampedResonances) {
  const Fixture& f = F();
  const FrequencyResponseEvaluator sparse(f.bm.model, kSparse);
  const FrequencyResponseEvaluator hess(f.dense, kDense);
  ASSERT_EQ(sparse.method(), FrequencyResponseMethod::kSparse);
  std::vector<double> omegas = ResonancesOfLowLightModes(f.eig, 6);
  ASSERT_EQ(omegas.size(), 6u);
  for (double fhz : LogGridHz(0.05, 2000.0, 40)) omegas.push_back(2 * kPi * fhz);
  double worst_sparse = 0, worst_hess = 0;
  for (double w : omegas) {
    const Eigen::MatrixXcd ref = testing::DenseLuResponse(f.dense, cd(0, w));
    worst_sparse = std::max(worst_sparse, MaxRelDiff(sparse.Evaluate(w), ref));
    worst_hess = std::max(worst_hess, MaxRelDiff(hess.Evaluate(w), ref));
  }
  EXPECT_LT(worst_sparse, 1e-9);
  EXPECT_LT(worst_hess, 1e-9);
  // The resonances were hit, not skirted: 1% off the lightest mode (10
  // half-power bandwidths) the response is several times smaller.
  const double w0 = omegas.front();
  EXPECT_GT(sparse.Evaluate(w0).cwiseAbs().maxCoeff(),
            4.0 * sparse.Evaluate(1.01 * w0).cwiseAbs().maxCoeff());
  // The column and single-pair forms agree with the matrix form.
  const double w = omegas.front();
  const Eigen::MatrixXcd g = sparse.Evaluate(w);
  EXPECT_LT(std::abs(sparse.Evaluate({.input = 1, .output = 2}, w) - g(2, 1)), 1e-14 * std::abs(g(2, 1)));
  // Largest entry within 5.7e-15 of the column's: over 3 outputs the 2-norm
  // of the difference stays below 1e-14 of the column's 2-norm.
  EXPECT_MATRIX_RELATIVE_NEAR(sparse.EvaluateInput(1, w), g.col(1), 5.7e-15);
}

TEST(SparseFrequencyResponse, SameAnswerFromALinearModelAndASparseStateSpace) {
  const Fixture& f = F();
  const FrequencyResponseEvaluator from_dense(f.dense, kSparse);
  const FrequencyResponseEvaluator from_sparse(f.bm.model, kSparse);
  const FrequencyResponseEvaluator densified(f.bm.model, kDense);
  EXPECT_EQ(densified.method(), FrequencyResponseMethod::kHessenberg);
  for (double w : {0.3, 7.0, 300.0}) {
    EXPECT_EQ(from_dense.Evaluate(w), from_sparse.Evaluate(w));
    EXPECT_MATRIX_RELATIVE_NEAR(densified.Evaluate(w), from_sparse.Evaluate(w), 1e-9);
  }
}

TEST(SparseFrequencyResponse, MemoryIsOrderNnz) {
  const Fixture& f = F();
  const FrequencyResponseEvaluator sparse(f.bm.model, kSparse);
  const FrequencyResponseEvaluator hess(f.dense, kDense);
  const long nnz = f.bm.model.A.nonZeros();
  ASSERT_NE(sparse.sparse_lu(), nullptr);
  EXPECT_EQ(hess.sparse_lu(), nullptr);
  // The fill stays in the dense border: nnz(L + U) a small multiple of nnz(A).
  const ShiftedSparseLu::Factor lu = sparse.sparse_lu()->FactorAt(cd(0, 10.0));
  EXPECT_LT(lu.lu_nonzeros(), 3 * nnz);
  EXPECT_LT(sparse.sparse_lu()->estimated_lu_nonzeros(), 3.0 * nnz);
  EXPECT_LT(sparse.memory_bytes(), 40 * static_cast<size_t>(nnz));
  EXPECT_GT(hess.memory_bytes(), 2 * 300u * 300u * sizeof(double));
}

TEST(SparseFrequencyResponse, AutomaticChoiceBySizeAndDensityAndOverride) {
  const FrequencyResponseOptions opt;
  EXPECT_EQ(ChooseFrequencyResponseMethod(30, 900, opt), FrequencyResponseMethod::kHessenberg);
  EXPECT_EQ(ChooseFrequencyResponseMethod(1000, 80'000, opt), FrequencyResponseMethod::kSparse);
  EXPECT_EQ(ChooseFrequencyResponseMethod(1000, 500'000, opt), FrequencyResponseMethod::kHessenberg);
  EXPECT_EQ(ChooseFrequencyResponseMethod(30, 60, kSparse), FrequencyResponseMethod::kSparse);
  EXPECT_EQ(ChooseFrequencyResponseMethod(1000, 2000, kDense), FrequencyResponseMethod::kHessenberg);
  // A small model is dense by default.
  EXPECT_EQ(FrequencyResponseEvaluator(testing::SecondOrder(3.0, 0.1)).method(),
            FrequencyResponseMethod::kHessenberg);
}

TEST(SparseFrequencyResponse, ParsesTheMethodOption) {
  EXPECT_EQ(ParseFrequencyResponseMethod("auto"), FrequencyResponseMethod::kAuto);
  EXPECT_EQ(ParseFrequencyResponseMethod("dense"), FrequencyResponseMethod::kHessenberg);
  EXPECT_EQ(ParseFrequencyResponseMethod("sparse"), FrequencyResponseMethod::kSparse);
  EXPECT_EQ(ToString(FrequencyResponseMethod::kHessenberg), "dense");
  EXPECT_EQ(testing::InputErrorOf([] { ParseFrequencyResponseMethod("klu"); }),
            "--method: expected auto, dense, sparse or bordered, got 'klu'");
  EXPECT_EQ(ParseFrequencyResponseMethod("bordered"), FrequencyResponseMethod::kBordered);
  EXPECT_EQ(ToString(FrequencyResponseMethod::kBordered), "bordered");
}

TEST(SparseFrequencyResponse, SmallModelsMatchClosedFormsOnTheSparsePath) {
  const double wn = 2 * kPi * 3.0, zeta = 0.001;
  const FrequencyResponseEvaluator eval(testing::ModalSecondOrder(wn, zeta), kSparse);
  ASSERT_EQ(eval.method(), FrequencyResponseMethod::kSparse);
  for (double w : {0.1 * wn, wn * std::sqrt(1 - 2 * zeta * zeta), wn, 10 * wn}) {
    const cd exact = testing::SecondOrderResponse(wn, zeta, cd(0, w));
    EXPECT_LT(testing::RelErr(eval.Evaluate({.input = 0, .output = 0}, w), exact), 1e-12) << w;
  }
}

TEST(SparseFrequencyResponse, PolesOnTheAxisAreTheSameClearErrors) {
  const LinearModel integrator = testing::FromPolynomials({2.0}, {1.0, 0.0});
  const FrequencyResponseEvaluator eval(integrator, kSparse);
  EXPECT_LT(testing::RelErr(eval.Evaluate({.input = 0, .output = 0}, 0.5), cd(0, -4.0)), 1e-15);
  EXPECT_EQ(testing::PoleErrorOf([&] { eval.Evaluate({.input = 0, .output = 0}, 0.0); }),
            "the model has a pole on the imaginary axis at 0 Hz (integrator); the frequency "
            "response is infinite there");
  const double w0 = 2 * kPi * 2.0;
  const LinearModel m = testing::Transformed(testing::SecondOrder(w0, 0.0), testing::RandomSimilarity(2, 5));
  const FrequencyResponseEvaluator undamped(m, kSparse);
  EXPECT_EQ(testing::PoleErrorOf([&] { undamped.Evaluate(w0); }),
            "the model has a pole on the imaginary axis at 2 Hz (undamped mode); the frequency "
            "response is infinite there");
  EXPECT_TRUE(undamped.Evaluate(0.999 * w0).allFinite());
}

TEST(SparseFrequencyResponse, BodesThroughTheOptionsAgree) {
  const Fixture& f = F();
  const std::vector<double> hz = LogGridHz(0.1, 100.0, 30);
  const auto sparse = ComputeBodes(f.dense, {{0, 1}, {1, 2}}, hz, kSparse);
  const auto dense = ComputeBodes(f.dense, {{0, 1}, {1, 2}}, hz, kDense);
  for (size_t k = 0; k < sparse.size(); ++k) {
    for (size_t i = 0; i < hz.size(); ++i) {
      EXPECT_LT(testing::RelErr(sparse[k].response[i], dense[k].response[i]), 1e-9);
      EXPECT_NEAR(sparse[k].phase_deg[i], dense[k].phase_deg[i], 1e-6);
    }
  }
}

// --- Bordered block-diagonal path (Schur complement of the border) -------

// The model with mode k replaced by (w, zeta); `coupled` false removes its
// coupling to the border (an isolated block).
SparseStateSpace WithMode(const SparseStateSpace& in, int k, double w, double zeta, bool coupled) {
  const int e = 2 * k, ed = 2 * k + 1;
  std::vector<Eigen::Triplet<double>> t;
  for (int j = 0; j < in.A.outerSize(); ++j) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(in.A, j); it; ++it) {
      const int i = static_cast<int>(it.row());
      const bool in_mode = i == e || i == ed, col_in_mode = j == e || j == ed;
      if (in_mode && col_in_mode) continue;  // replaced below
      if (!coupled && in_mode != col_in_mode) continue;
      t.emplace_back(i, j, it.value());
    }
  }
  t.emplace_back(e, ed, 1.0);
  t.emplace_back(ed, e, -w * w);
  if (zeta != 0.0) t.emplace_back(ed, ed, -2.0 * zeta * w);
  SparseStateSpace out = in;
  out.A.setZero();
  out.A.setFromTriplets(t.begin(), t.end());
  return out;
}

SparseStateSpace RandomDense(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  SparseStateSpace m;
  Eigen::MatrixXd a(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) a(i, j) = g(rng) / std::sqrt(n);
  a.diagonal().array() -= 2.0;  // stable
  m.A = a.sparseView(0.0, 0.0);
  m.B = Eigen::MatrixXd::Ones(n, 1).sparseView();
  m.C = Eigen::MatrixXd::Ones(1, n).sparseView();
  m.D = Eigen::MatrixXd::Zero(1, 1);
  return m;
}

TEST(BorderedFrequencyResponse, DetectionFindsExactlyTheBorderAndTheModalBlocks) {
  const Fixture& f = F();
  const int n = 300, nm = 140;
  EXPECT_EQ(DefaultMaxBorder(n), 70);     // min(300 / 4, ceil(4 sqrt(300) = 69.3))
  EXPECT_EQ(DefaultMaxBorder(1000), 127);
  const auto st = FindBorderedStructure(f.bm.model.A, {8, DefaultMaxBorder(n)});
  ASSERT_TRUE(st.has_value());
  std::vector<int> border;
  for (int i = 2 * nm; i < n; ++i) border.push_back(i);
  EXPECT_EQ(st->border, border);
  ASSERT_EQ(st->blocks.size(), static_cast<size_t>(nm));
  for (int k = 0; k < nm; ++k) EXPECT_EQ(st->blocks[k], (std::vector<int>{2 * k, 2 * k + 1}));
  EXPECT_EQ(st->max_block_size(), 2);

  // From the pattern alone: the same structure under a random renumbering.
  std::vector<int> perm(n);
  for (int i = 0; i < n; ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), std::mt19937(3));
  std::vector<Eigen::Triplet<double>> t;
  for (int j = 0; j < n; ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(f.bm.model.A, j); it; ++it)
      t.emplace_back(perm[it.row()], perm[j], it.value());
  Eigen::SparseMatrix<double> pa(n, n);
  pa.setFromTriplets(t.begin(), t.end());
  const auto pst = FindBorderedStructure(pa, {8, DefaultMaxBorder(n)});
  ASSERT_TRUE(pst.has_value());
  std::vector<int> pborder;
  for (int i : border) pborder.push_back(perm[i]);
  std::sort(pborder.begin(), pborder.end());
  EXPECT_EQ(pst->border, pborder);
  EXPECT_EQ(pst->blocks.size(), static_cast<size_t>(nm));
  EXPECT_EQ(pst->max_block_size(), 2);

  // Too small a border limit, a dense matrix, a long chain: no structure.
  EXPECT_FALSE(FindBorderedStructure(f.bm.model.A, {8, 19}).has_value());
  EXPECT_FALSE(FindBorderedStructure(RandomDense(n, 1).A, {8, DefaultMaxBorder(n)}).has_value());
  Eigen::SparseMatrix<double> chain(n, n);
  for (int i = 0; i + 1 < n; ++i) chain.insert(i + 1, i) = 1.0;
  EXPECT_FALSE(FindBorderedStructure(chain, {8, DefaultMaxBorder(n)}).has_value());
  // A block-diagonal matrix needs no border.
  const auto diag = FindBorderedStructure(testing::ToDense(f.bm.model).A.topLeftCorner(20, 20).sparseView(), {8, 0});
  ASSERT_TRUE(diag.has_value());
  EXPECT_TRUE(diag->border.empty());
  EXPECT_EQ(diag->blocks.size(), 10u);
}

TEST(BorderedFrequencyResponse, AgreesWithDenseLuToOneInABillionIncludingLightlyDampedResonances) {
  const Fixture& f = F();
  const FrequencyResponseEvaluator bordered(f.bm.model);
  ASSERT_EQ(bordered.method(), FrequencyResponseMethod::kBordered);
  ASSERT_NE(bordered.bordered_schur(), nullptr);
  EXPECT_EQ(bordered.bordered_schur()->border_size(), 20);
  std::vector<double> omegas = ResonancesOfLowLightModes(f.eig, 6);
  ASSERT_EQ(omegas.size(), 6u);
  for (double fhz : LogGridHz(0.05, 2000.0, 60)) omegas.push_back(2 * kPi * fhz);
  double worst = 0, worst_unrefined = 0;
  const FrequencyResponseEvaluator plain(f.bm.model, {.iterative_refinement = false,
                                                      .method = FrequencyResponseMethod::kBordered});
  for (double w : omegas) {
    const Eigen::MatrixXcd ref = testing::DenseLuResponse(f.dense, cd(0, w));
    worst = std::max(worst, MaxRelDiff(bordered.Evaluate(w), ref));
    worst_unrefined = std::max(worst_unrefined, MaxRelDiff(plain.Evaluate(w), ref));
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_unrefined, 1e-6);  // the elimination itself is sound
  // The lightest resonance was hit: the response is several times larger there.
  const double w0 = omegas.front();
  EXPECT_GT(bordered.Evaluate(w0).cwiseAbs().maxCoeff(),
            4.0 * bordered.Evaluate(1.01 * w0).cwiseAbs().maxCoeff());
  // The column, single-pair and complex-s forms agree with the matrix form
  // (to rounding: one right-hand side or two change the products' order).
  const Eigen::MatrixXcd g = bordered.Evaluate(w0);
  EXPECT_LT(std::abs(bordered.Evaluate({.input = 1, .output = 2}, w0) - g(2, 1)), 1e-11 * std::abs(g(2, 1)));
  EXPECT_MATRIX_RELATIVE_NEAR(bordered.EvaluateInput(1, w0), g.col(1), 5.7e-12);  // 2-norm below 1e-11, as above
  const cd s(-0.3, 5.0);
  EXPECT_MATRIX_RELATIVE_NEAR(bordered.EvaluateAt(s), testing::DenseLuResponse(f.dense, s), 1e-9);
  // Same answer from the LinearModel (dense storage) constructor.
  const FrequencyResponseEvaluator from_dense(f.dense);
  EXPECT_EQ(from_dense.method(), FrequencyResponseMethod::kBordered);
  EXPECT_EQ(from_dense.Evaluate(w0), g);
}

TEST(BorderedFrequencyResponse, ConstEvaluationFromSeveralThreads) {
  const Fixture& f = F();
  const FrequencyResponseEvaluator bordered(f.bm.model);
  const std::vector<double> hz = LogGridHz(0.1, 100.0, 24);
  std::vector<Eigen::MatrixXcd> serial, par(hz.size());
  for (double fh : hz) serial.push_back(bordered.Evaluate(2 * kPi * fh));
  std::thread a([&] { for (size_t i = 0; i < hz.size(); i += 2) par[i] = bordered.Evaluate(2 * kPi * hz[i]); });
  std::thread b([&] { for (size_t i = 1; i < hz.size(); i += 2) par[i] = bordered.Evaluate(2 * kPi * hz[i]); });
  a.join();
  b.join();
  for (size_t i = 0; i < hz.size(); ++i) EXPECT_EQ(par[i], serial[i]) << i;
}

TEST(BorderedFrequencyResponse, MemoryIsOrderNnzPlusBorderTimesN) {
  const Fixture& f = F();
  const FrequencyResponseEvaluator bordered(f.bm.model);
  const FrequencyResponseEvaluator hess(f.dense, kDense);
  const size_t nnz = static_cast<size_t>(f.bm.model.A.nonZeros()), n = 300, m = 20;
  EXPECT_LT(bordered.memory_bytes(), 40 * nnz + 2 * n * m * sizeof(double));
  EXPECT_LT(bordered.bordered_schur()->factor_bytes(), 2 * n * m * sizeof(cd));
  EXPECT_LT(4 * bordered.memory_bytes(), hess.memory_bytes());
}

TEST(BorderedFrequencyResponse, PolesAreClearErrorsAndSingularBlocksAreNot) {
  const Fixture& f = F();
  const double w0 = 2 * kPi * 2.0;
  // An isolated undamped mode at 2 Hz: a block singular at s = j w0 that is
  // a pole of the model.
  const SparseStateSpace isolated = WithMode(f.bm.model, 3, w0, 0.0, false);
  const FrequencyResponseEvaluator iso(isolated);
  ASSERT_EQ(iso.method(), FrequencyResponseMethod::kBordered);
  EXPECT_EQ(iso.bordered_schur()->FactorAt(cd(0, w0)).status(),
            ShiftedBorderedSchur::Factor::Status::kSingularBlock);
  EXPECT_EQ(testing::PoleErrorOf([&] { iso.Evaluate(w0); }),
            "the model has a pole on the imaginary axis at 2 Hz (undamped mode); the frequency "
            "response is infinite there");
  EXPECT_TRUE(iso.Evaluate(0.999 * w0).allFinite());

  // The same undamped mode coupled to the border: its block is singular at
  // j w0 but s I - A is not (the coupling moves the pole off the axis); the
  // answer is the dense LU's.
  const SparseStateSpace coupled = WithMode(f.bm.model, 3, w0, 0.0, true);
  const FrequencyResponseEvaluator cpl(coupled);
  ASSERT_EQ(cpl.method(), FrequencyResponseMethod::kBordered);
  EXPECT_EQ(cpl.bordered_schur()->FactorAt(cd(0, w0)).status(),
            ShiftedBorderedSchur::Factor::Status::kSingularBlock);  // KLU answers there
  EXPECT_TRUE(cpl.bordered_schur()->FactorAt(cd(0, 0.999 * w0)).ok());
  const LinearModel coupled_dense = testing::ToDense(coupled);
  for (double w : {w0, 0.999 * w0, 1.001 * w0}) {
    EXPECT_MATRIX_RELATIVE_NEAR(cpl.Evaluate(w), testing::DenseLuResponse(coupled_dense, cd(0, w)), 1e-9) << w;
  }

  // A border state that integrates the others (its column of A is zero):
  // every block is regular at s = 0, the Schur complement is singular.
  SparseStateSpace integ = f.bm.model;
  const int r0 = 280;
  Eigen::SparseMatrix<double> a_int(300, 300);
  {
    std::vector<Eigen::Triplet<double>> t;
    for (int j = 0; j < 300; ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator it(f.bm.model.A, j); it; ++it)
        if (j != r0) t.emplace_back(static_cast<int>(it.row()), j, it.value());
    a_int.setFromTriplets(t.begin(), t.end());
  }
  integ.A = a_int;
  const FrequencyResponseEvaluator in(integ);
  ASSERT_EQ(in.method(), FrequencyResponseMethod::kBordered);
  EXPECT_EQ(in.bordered_schur()->border_size(), 20);
  EXPECT_EQ(in.bordered_schur()->FactorAt(0.0).status(),
            ShiftedBorderedSchur::Factor::Status::kSingularBorder);
  EXPECT_EQ(testing::PoleErrorOf([&] { in.Evaluate(0.0); }),
            "the model has a pole on the imaginary axis at 0 Hz (integrator); the frequency "
            "response is infinite there");
  EXPECT_MATRIX_RELATIVE_NEAR(in.Evaluate(0.7), testing::DenseLuResponse(testing::ToDense(integ), cd(0, 0.7)),
                              1e-9);
}

TEST(BorderedFrequencyResponse, AutomaticChoiceFindsTheStructureOrNot) {
  const FrequencyResponseOptions opt;
  EXPECT_EQ(ChooseFrequencyResponseMethod(1000, 80'000, opt, 40), FrequencyResponseMethod::kBordered);
  EXPECT_EQ(ChooseFrequencyResponseMethod(100, 2'000, opt, 10), FrequencyResponseMethod::kHessenberg);
  EXPECT_EQ(ChooseFrequencyResponseMethod(1000, 80'000, kSparse, 40), FrequencyResponseMethod::kSparse);
  EXPECT_EQ(ChooseFrequencyResponseMethod(1000, 80'000, kBordered, -1),
            FrequencyResponseMethod::kBordered);
  // The bordered model is recognised; a dense one of the same size is not.
  EXPECT_EQ(FrequencyResponseEvaluator(F().dense).method(), FrequencyResponseMethod::kBordered);
  const SparseStateSpace dense = RandomDense(300, 2);
  const LinearModel dense_lm = testing::ToDense(dense);
  EXPECT_EQ(FrequencyResponseEvaluator(dense_lm).method(), FrequencyResponseMethod::kHessenberg);
  EXPECT_EQ(FrequencyResponseEvaluator(dense).method(), FrequencyResponseMethod::kSparse);
  // Asking for it where it does not apply is a clear error.
  EXPECT_EQ(testing::InputErrorOf([&] { FrequencyResponseEvaluator e(dense_lm, kBordered); }),
            "--method: bordered: the state matrix is not bordered block diagonal (blocks of at "
            "most 8 states once at most 70 of its 300 states are set apart as the border); use "
            "auto, dense or sparse");
  // Small models can use it when asked (4 border states of 16).
  const testing::BorderedModal small = testing::MakeBorderedModal({.num_modes = 6, .num_border = 4});
  const FrequencyResponseEvaluator se(small.model, kBordered);
  ASSERT_EQ(se.method(), FrequencyResponseMethod::kBordered);
  const LinearModel small_dense = testing::ToDense(small.model);
  for (double w : {0.1, 3.0, 40.0}) {
    EXPECT_MATRIX_RELATIVE_NEAR(se.Evaluate(w), testing::DenseLuResponse(small_dense, cd(0, w)), 1e-12);
  }
}

}  // namespace
}  // namespace lvlin

namespace lvlin {
namespace {

// A fifth-order companion form, the lift-off attitude channel's
// denominator (a PD's filter, an 8 Hz low-pass and a 15 Hz notch): its last
// row spans nine decades (a_5 = 1.1e9). G(s) = 1 / den(s) from x_1. KLU's pivot test
// (min |U_kk| / max |U_kk| of the row-scaled LU) read it as singular at
// 0.01 Hz; the sparse path now balances A first and gives the closed form.
TEST(SparseFrequencyResponse, ABadlyScaledCompanionFormIsBalancedFirst) {
  const double tau = 0.02, w1 = 2 * kPi * 8.0, z1 = 0.7, w2 = 2 * kPi * 15.0, z2 = 0.35;
  // den(s) = (tau s + 1)(s^2 + 2 z1 w1 s + w1^2)(s^2 + 2 z2 w2 s + w2^2) / tau, monic.
  auto conv = [](const std::vector<double>& p, const std::vector<double>& q) {
    std::vector<double> r(p.size() + q.size() - 1, 0.0);
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = 0; j < q.size(); ++j) r[i + j] += p[i] * q[j];
    return r;
  };
  std::vector<double> den = conv(conv({1.0, 1.0 / tau}, {1.0, 2 * z1 * w1, w1 * w1}), {1.0, 2 * z2 * w2, w2 * w2});
  LinearModel m;
  m.A = Eigen::MatrixXd::Zero(5, 5);
  for (int i = 0; i < 4; ++i) m.A(i, i + 1) = 1.0;
  for (int j = 0; j < 5; ++j) m.A(4, j) = -den[static_cast<std::size_t>(5 - j)];
  m.B = Eigen::MatrixXd::Zero(5, 1);
  m.B(4, 0) = 1.0;
  m.C = Eigen::MatrixXd::Zero(1, 5);
  m.C(0, 0) = 1.0;
  m.D = Eigen::MatrixXd::Zero(1, 1);
  ASSERT_GT(m.A.cwiseAbs().maxCoeff(), 1e9);
  const FrequencyResponseEvaluator sparse(ToSparseStateSpace(m), kSparse);
  for (double w : {2 * kPi * 0.01, 1.0, 50.0, w2, 900.0}) {
    cd d = 0.0;
    for (double c : den) d = d * cd(0, w) + c;
    const cd g = 1.0 / d;
    EXPECT_LT(std::abs(sparse.Evaluate(w)(0, 0) - g), 1e-12 * std::abs(g)) << "omega " << w;
  }
}

}  // namespace
}  // namespace lvlin
