// The sparse (KLU) frequency-response path against the dense paths, on a
// bordered modal model like a flexible launcher's, right at the resonances
// of its lowest, most lightly damped modes; automatic method choice; poles.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "analysis/frequency_response.h"
#include "analysis/large_models.h"
#include "analysis/lti_builders.h"
#include "analysis/sparse_shifted_lu.h"
#include "lib/errors.h"

namespace lvlin {
namespace {

using testing::cd;
constexpr double kPi = std::numbers::pi;

std::string InputErrorText(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

double MaxRelDiff(const Eigen::MatrixXcd& a, const Eigen::MatrixXcd& ref) {
  return (a - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
}

const FrequencyResponseOptions kSparse{.method = FrequencyResponseMethod::kSparse};
const FrequencyResponseOptions kDense{.method = FrequencyResponseMethod::kHessenberg};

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
  EXPECT_EQ(FrequencyResponseEvaluator(f.dense).method(), FrequencyResponseMethod::kSparse);
}

TEST(SparseFrequencyResponse, AgreesWithDenseLuToOneInABillionIncludingLightlyDampedResonances) {
  const Fixture& f = F();
  const FrequencyResponseEvaluator sparse(f.bm.model);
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
  EXPECT_LT(std::abs(sparse.Evaluate(2, 1, w) - g(2, 1)), 1e-14 * std::abs(g(2, 1)));
  EXPECT_LT((sparse.EvaluateInput(1, w) - g.col(1)).norm(), 1e-14 * g.col(1).norm());
}

TEST(SparseFrequencyResponse, SameAnswerFromALinearModelAndASparseStateSpace) {
  const Fixture& f = F();
  const FrequencyResponseEvaluator from_dense(f.dense, kSparse);
  const FrequencyResponseEvaluator from_sparse(f.bm.model);
  const FrequencyResponseEvaluator densified(f.bm.model, kDense);
  EXPECT_EQ(densified.method(), FrequencyResponseMethod::kHessenberg);
  for (double w : {0.3, 7.0, 300.0}) {
    EXPECT_EQ(from_dense.Evaluate(w), from_sparse.Evaluate(w));
    EXPECT_LT(MaxRelDiff(densified.Evaluate(w), from_sparse.Evaluate(w)), 1e-9);
  }
}

TEST(SparseFrequencyResponse, MemoryIsOrderNnz) {
  const Fixture& f = F();
  const FrequencyResponseEvaluator sparse(f.bm.model);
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
  EXPECT_EQ(InputErrorText([] { ParseFrequencyResponseMethod("klu"); }),
            "--method: expected auto, dense or sparse, got 'klu'");
}

TEST(SparseFrequencyResponse, SmallModelsMatchClosedFormsOnTheSparsePath) {
  const double wn = 2 * kPi * 3.0, zeta = 0.001;
  const FrequencyResponseEvaluator eval(testing::ModalSecondOrder(wn, zeta), kSparse);
  ASSERT_EQ(eval.method(), FrequencyResponseMethod::kSparse);
  for (double w : {0.1 * wn, wn * std::sqrt(1 - 2 * zeta * zeta), wn, 10 * wn}) {
    const cd exact = testing::SecondOrderResponse(wn, zeta, cd(0, w));
    EXPECT_LT(testing::RelErr(eval.Evaluate(0, 0, w), exact), 1e-12) << w;
  }
}

TEST(SparseFrequencyResponse, PolesOnTheAxisAreTheSameClearErrors) {
  const LinearModel integrator = testing::FromPolynomials({2.0}, {1.0, 0.0});
  const FrequencyResponseEvaluator eval(integrator, kSparse);
  EXPECT_LT(testing::RelErr(eval.Evaluate(0, 0, 0.5), cd(0, -4.0)), 1e-15);
  EXPECT_EQ(InputErrorText([&] { eval.Evaluate(0, 0, 0.0); }),
            "the model has a pole on the imaginary axis at 0 Hz (integrator); the frequency "
            "response is infinite there");
  const double w0 = 2 * kPi * 2.0;
  const LinearModel m = testing::Transformed(testing::SecondOrder(w0, 0.0), testing::RandomSimilarity(2, 5));
  const FrequencyResponseEvaluator undamped(m, kSparse);
  EXPECT_EQ(InputErrorText([&] { undamped.Evaluate(w0); }),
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

}  // namespace
}  // namespace lvlin
