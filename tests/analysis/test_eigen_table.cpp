#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "analysis/eigen_table.h"
#include "tests/analysis/lti_builders.h"
#include "tests/analysis/test_math.h"

namespace lvlin {
namespace {

using testing::kPi;

// A launcher-like model with known modes, weakly coupled (upper block
// triangular, so every eigenvalue belongs to its own block and the
// participation of the other states is small):
//   body.pitch, body.rate.q   rigid pitch with divergence: s^2 - 3.75 (poles +-1.936)
//   mode01.eta, mode01.rate    bending, 2.5 Hz, zeta 0.005
//   nozzle.pitch, nozzle.rate  nozzle on its flexseal, 9 Hz, zeta 0.1
//   piston1.motor              first-order, time constant 0.02 s
LinearModel LauncherLike() {
  LinearModel m;
  m.A = Eigen::MatrixXd::Zero(7, 7);
  m.A(0, 1) = 1;
  m.A(1, 0) = 3.75;
  const double wb = 2 * kPi * 2.5, zb = 0.005;
  m.A(2, 3) = 1;
  m.A(3, 2) = -wb * wb;
  m.A(3, 3) = -2 * zb * wb;
  const double wn = 2 * kPi * 9.0, zn = 0.1;
  m.A(4, 5) = 1;
  m.A(5, 4) = -wn * wn;
  m.A(5, 5) = -2 * zn * wn;
  m.A(6, 6) = -50.0;
  // weak forward coupling: nozzle drives body and mode, motor drives nozzle
  m.A(1, 4) = 0.05;
  m.A(3, 4) = 0.1;
  m.A(5, 6) = 0.2;
  m.B = Eigen::MatrixXd::Zero(7, 1);
  m.C = Eigen::MatrixXd::Zero(1, 7);
  m.D = Eigen::MatrixXd::Zero(1, 1);
  m.state_names = {"body.pitch", "body.rate.q",  "mode01.eta",   "mode01.rate",
                   "nozzle.pitch", "nozzle.rate", "piston1.motor"};
  return testing::Named(m);
}

TEST(EigenTable, LauncherLikeModesWithFrequencyDampingAndDominantStates) {
  // Shuffle the states (a permutation similarity) so the order of A is not
  // the order of the table.
  LinearModel m = LauncherLike();
  const std::vector<int> perm = {3, 6, 0, 5, 1, 2, 4};
  LinearModel p = m;
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 7; ++j) p.A(i, j) = m.A(perm[i], perm[j]);
    p.state_names[i] = m.state_names[perm[i]];
  }
  const std::vector<EigenEntry> t = ComputeEigenTable(p, 3);
  ASSERT_EQ(t.size(), 7u);
  // Sorted by frequency: -1.936 and +1.936 (equal |lambda|; Im equal, real ascending),
  // then the bending pair, the nozzle pair, the motor pole.
  const double r = std::sqrt(3.75);
  EXPECT_NEAR(t[0].value.real(), -r, 1e-12);
  EXPECT_NEAR(t[1].value.real(), r, 1e-12);
  for (int i : {0, 1}) {
    EXPECT_NEAR(t[i].freq_hz, r / (2 * kPi), 1e-12);
    EXPECT_NEAR(t[i].time_constant_s, 1 / r, 1e-12);
    EXPECT_EQ(t[i].conjugate_index, -1);
    // Both rigid states share the divergence mode; nothing else takes part.
    ASSERT_EQ(t[i].dominant.size(), 2u);
    EXPECT_EQ(std::set<std::string>(t[i].dominant.begin(), t[i].dominant.end()),
              (std::set<std::string>{"body.pitch", "body.rate.q"}));
    EXPECT_NEAR(t[i].dominant_participation[0] + t[i].dominant_participation[1], 1.0, 1e-12);
  }
  EXPECT_EQ(t[0].damping, 1.0);
  EXPECT_TRUE(t[0].stable);
  EXPECT_EQ(t[1].damping, -1.0);
  EXPECT_FALSE(t[1].stable);

  // Bending: 2.5 Hz, zeta 0.005, both members listed, positive imaginary first.
  EXPECT_NEAR(t[2].freq_hz, 2.5, 1e-12);
  EXPECT_NEAR(t[2].damping, 0.005, 1e-12);
  EXPECT_GT(t[2].value.imag(), 0.0);
  EXPECT_EQ(t[3].value, std::conj(t[2].value));
  EXPECT_EQ(t[2].conjugate_index, 3);
  EXPECT_EQ(t[3].conjugate_index, 2);
  EXPECT_NEAR(t[2].time_constant_s, 1 / (0.005 * 2 * kPi * 2.5), 1e-9);
  EXPECT_TRUE(t[2].stable);
  EXPECT_EQ(std::set<std::string>(t[2].dominant.begin(), t[2].dominant.end()),
            (std::set<std::string>{"mode01.eta", "mode01.rate"}));

  // The motor pole (50 rad/s = 7.96 Hz) sorts before the 9 Hz nozzle pair.
  EXPECT_NEAR(t[4].value.real(), -50.0, 1e-12);
  EXPECT_NEAR(t[4].freq_hz, 50 / (2 * kPi), 1e-12);
  EXPECT_NEAR(t[4].time_constant_s, 0.02, 1e-15);
  ASSERT_EQ(t[4].dominant.size(), 1u);  // a triangular block: participation exactly 1
  EXPECT_EQ(t[4].dominant[0], "piston1.motor");
  EXPECT_NEAR(t[4].dominant_participation[0], 1.0, 1e-12);

  EXPECT_NEAR(t[5].freq_hz, 9.0, 1e-12);
  EXPECT_NEAR(t[5].damping, 0.1, 1e-12);
  EXPECT_EQ(t[5].conjugate_index, 6);
  EXPECT_EQ(std::set<std::string>(t[5].dominant.begin(), t[5].dominant.end()),
            (std::set<std::string>{"nozzle.pitch", "nozzle.rate"}));
  for (const EigenEntry& e : t) EXPECT_FALSE(e.participation_from_right_only);
}

// Participation factors do not depend on the states' units: rescaling a
// state (a diagonal similarity) leaves them unchanged.
TEST(EigenTable, ParticipationIsScaleInvariant) {
  LinearModel m = LauncherLike();
  const std::vector<EigenEntry> a = ComputeEigenTable(m, 3);
  LinearModel s = testing::PowerOfTwoScaled(m, {10, -7, 3, 0, -12, 5, 8});
  const std::vector<EigenEntry> b = ComputeEigenTable(s, 3);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(std::abs(a[i].value - b[i].value), 0.0, 1e-9 * std::abs(a[i].value));
    // Equal shares (0.5, 0.5) may swap order: compare as sets.
    EXPECT_EQ(std::set<std::string>(a[i].dominant.begin(), a[i].dominant.end()),
              std::set<std::string>(b[i].dominant.begin(), b[i].dominant.end()));
    ASSERT_EQ(a[i].dominant_participation.size(), b[i].dominant_participation.size());
    for (size_t k = 0; k < a[i].dominant_participation.size(); ++k) {
      EXPECT_NEAR(a[i].dominant_participation[k], b[i].dominant_participation[k], 1e-9);
    }
  }
}

// A double integrator is defective (one eigenvector for two eigenvalues): the
// table still reports it, at 0 Hz, not stable, with right-eigenvector shares.
TEST(EigenTable, DoubleIntegratorIsReportedNotStable) {
  LinearModel m;
  m.A = Eigen::MatrixXd::Zero(2, 2);
  m.A(0, 1) = 1;
  m.B = Eigen::MatrixXd::Zero(2, 1);
  m.C = Eigen::MatrixXd::Zero(1, 2);
  m.D = Eigen::MatrixXd::Zero(1, 1);
  m.state_names = {"body.pitch", "body.rate.q"};
  m = testing::Named(m);
  const std::vector<EigenEntry> t = ComputeEigenTable(m, 2);
  ASSERT_EQ(t.size(), 2u);
  for (const EigenEntry& e : t) {
    EXPECT_EQ(e.freq_hz, 0.0);
    EXPECT_EQ(e.damping, 0.0);
    EXPECT_FALSE(e.stable);
    EXPECT_TRUE(std::isinf(e.time_constant_s));
    EXPECT_TRUE(e.participation_from_right_only);
    ASSERT_FALSE(e.dominant.empty());
    EXPECT_EQ(e.dominant[0], "body.pitch");
  }
}

TEST(EigenTable, MissingNamesDefaultAndBadMatrixThrows) {
  LinearModel m;
  m.A = Eigen::MatrixXd::Identity(2, 2) * -1.0;
  const std::vector<EigenEntry> t = ComputeEigenTable(m, 3);
  EXPECT_EQ(t[0].dominant[0], "x1");
  m.A(0, 0) = std::nan("");
  EXPECT_THROW(ComputeEigenTable(m), std::invalid_argument);
  m.A = Eigen::MatrixXd::Zero(2, 3);
  EXPECT_THROW(ComputeEigenTable(m), std::invalid_argument);
}

}  // namespace
}  // namespace lvlin
