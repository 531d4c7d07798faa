#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <string>
#include <vector>

#include "analysis/eigen_table.h"
#include "analysis/margins.h"
#include "analysis/pole_classification.h"
#include "app/report.h"
#include "app/case_file.h"
#include "app/run_case.h"
#include "models/case_loader.h"
#include "tests/analysis/lti_builders.h"
#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

using cd = std::complex<double>;

// A random orthogonal Q (fixed seed), so that LAPACK meets a full matrix
// instead of the block-diagonal one the test writes.
Eigen::MatrixXd RandomOrthogonal(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd x(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) x(i, j) = g(rng);
  return Eigen::HouseholderQR<Eigen::MatrixXd>(x).householderQ();
}

// Q blkdiag(blocks) Q^T.
Eigen::MatrixXd Rotated(const Eigen::MatrixXd& block_diagonal, unsigned seed) {
  const Eigen::MatrixXd q = RandomOrthogonal(static_cast<int>(block_diagonal.rows()), seed);
  return q * block_diagonal * q.transpose();
}

void SetPair(Eigen::MatrixXd& a, int k, double re, double im) {
  a(k, k) = re;
  a(k + 1, k + 1) = re;
  a(k, k + 1) = im;
  a(k + 1, k) = -im;
}

// D A D^-1 with D = diag(10^(e_k)), exponents spread over `decades`: not
// powers of 2, so the scaled entries are rounded.
Eigen::MatrixXd DiagonallyScaled(const Eigen::MatrixXd& a, double decades) {
  const int n = static_cast<int>(a.rows());
  Eigen::VectorXd d(n);
  for (int k = 0; k < n; ++k) d(k) = std::pow(10.0, decades * (k % 2 ? 1.0 : -1.0) * k / (2.0 * (n - 1)) + 0.3 * k);
  return d.asDiagonal() * a * d.cwiseInverse().asDiagonal();
}

std::vector<ClassifiedPole> SortedByValue(PoleClassification c) {
  std::sort(c.poles.begin(), c.poles.end(), [](const ClassifiedPole& x, const ClassifiedPole& y) {
    if (x.value.real() != y.value.real()) return x.value.real() < y.value.real();
    return x.value.imag() < y.value.imag();
  });
  return c.poles;
}

// A launcher-like A (10 states): a slow unstable pair at 0.0044 +- 0.0139j
// (the drift mode that the unbalanced model had), a rigid divergence
// +1.9, bending and nozzle pairs and a fast actuator pole.
Eigen::MatrixXd LauncherLikeA() {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(10, 10);
  SetPair(a, 0, 0.0044, 0.0139);
  a(2, 2) = 1.9;
  a(3, 3) = -1.9;
  SetPair(a, 4, -0.09, 28.4);
  SetPair(a, 6, -35.2, 35.9);
  a(8, 8) = -50.0;
  a(9, 9) = -400.0;
  return Rotated(a, 7);
}

// Regression for the unbalanced model of the lift-off analysis (column-sum
// norm 6.5e10): a tolerance from ||A||_1, 4 sqrt(eps ||A||_1) = 0.015, took
// the drift pair at 0.0044 +- 0.0139j for "on the imaginary axis". Balancing
// undoes the scaling: the scaled model classifies pole for pole like the
// unscaled one.
TEST(PoleClassification, DiagonalSimilarityScalingChangesNothing) {
  const Eigen::MatrixXd a = LauncherLikeA();
  const Eigen::MatrixXd scaled = DiagonallyScaled(a, 10.0);
  const double norm_scaled = scaled.cwiseAbs().colwise().sum().maxCoeff();
  ASSERT_GT(norm_scaled, 1e9);  // the old tolerance would exceed 0.0044
  ASSERT_GT(4.0 * std::sqrt(std::numeric_limits<double>::epsilon() * norm_scaled), 0.0044);

  const std::vector<ClassifiedPole> p = SortedByValue(ClassifyPoles(a));
  const std::vector<ClassifiedPole> q = SortedByValue(ClassifyPoles(scaled));
  ASSERT_EQ(p.size(), 10u);
  ASSERT_EQ(q.size(), 10u);
  int unstable = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(p[i].side, q[i].side) << p[i].value << " vs " << q[i].value;
    EXPECT_NEAR(std::abs(p[i].value - q[i].value), 0.0, 1e-9 * std::max(1.0, std::abs(p[i].value)));
    // Balanced, the eigenvalues are equally well conditioned (s_i within a
    // factor 10 of each other), and every radius is below 1e-10 rad/s.
    EXPECT_LT(q[i].roundoff_radius, 1e-10);
    EXPECT_LT(std::max(p[i].rcond, q[i].rcond) / std::min(p[i].rcond, q[i].rcond), 10.0);
    unstable += q[i].side == PoleSide::kUnstable ? 1 : 0;
  }
  EXPECT_EQ(unstable, 3);  // the drift pair and the divergence
  EXPECT_EQ(ClassifyPoles(scaled).Count(PoleSide::kNearAxis), 0);
  EXPECT_EQ(ClassifyPoles(scaled).Count(PoleSide::kStable), 7);
}

// The margins of a loop on the scaled model: the closed loop keeps the
// drift pair (a weak loop leaves it alone) and is UNSTABLE with 2 + 1
// unstable poles, none on the axis, on both the scaled and the unscaled
// model, with the Nyquist count consistent.
TEST(PoleClassification, MarginsOfTheScaledModelCountTheDriftPair) {
  LinearModel m;
  m.A = LauncherLikeA();
  m.B = Eigen::MatrixXd::Zero(10, 1);
  m.C = Eigen::MatrixXd::Zero(1, 10);
  m.D = Eigen::MatrixXd::Zero(1, 1);
  const Eigen::MatrixXd q = RandomOrthogonal(10, 7);
  m.B = q.col(9) * 400.0;  // drives the actuator pole only: L = 1e-3 * 400 / (s + 400)
  m.C = 1e-3 * q.col(9).transpose();
  m = testing::Named(m);
  LinearModel s = m;
  s.A = DiagonallyScaled(m.A, 10.0);
  // x_s = D x: B_s = D B, C_s = C D^-1 (the same transfer function).
  const int n = 10;
  Eigen::VectorXd d(n);
  for (int k = 0; k < n; ++k) d(k) = std::pow(10.0, 10.0 * (k % 2 ? 1.0 : -1.0) * k / (2.0 * (n - 1)) + 0.3 * k);
  s.B = d.asDiagonal() * m.B;
  s.C = m.C * d.cwiseInverse().asDiagonal();
  for (const LinearModel* model : {&m, &s}) {
    const LoopMargins r = ComputeLoopMargins(*model, 0, 0);
    EXPECT_FALSE(r.closed_loop_stable);
    EXPECT_EQ(r.closed_loop_unstable_poles, 3) << r.note;
    EXPECT_EQ(r.open_loop_unstable_poles, 3) << r.note;
    EXPECT_EQ(r.closed_loop_imaginary_axis_poles, 0) << r.note;
    EXPECT_EQ(r.open_loop_imaginary_axis_poles, 0) << r.note;
    EXPECT_TRUE(r.nyquist_consistent) << r.note;
  }
}

// A rigid body's position, velocity, attitude and rate in one plane with no
// restoring force is a Jordan block of order 4 at the origin, and a roll
// angle and rate one of order 2; in a full (rotated) basis the QR algorithm
// splits them into clusters of radius (eps ||A||)^(1/4) = 1e-4 and
// (eps ||A||)^(1/2) = 1e-7, some right of the axis. They are reported within
// round-off of the axis (and of the origin), never unstable, while the
// well-conditioned modes beside them keep their sides.
TEST(PoleClassification, JordanClusterAtTheOriginIsWithinRoundoffNotUnstable) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(10, 10);
  a(0, 1) = 1.0;   // pos' = vel
  a(1, 2) = 16.8;  // vel' = (T/m) att
  a(2, 3) = 1.0;   // att' = rate
  a(4, 5) = 1.0;   // roll' = p
  SetPair(a, 6, -0.09, 28.4);
  a(8, 8) = -50.0;
  a(9, 9) = 3.0;  // a real divergence, well conditioned
  const PoleClassification c = ClassifyPoles(Rotated(a, 11));
  int cluster = 0, unstable = 0, stable = 0;
  double largest_split = 0.0;
  for (const ClassifiedPole& p : c.poles) {
    if (std::abs(p.value) < 1e-2) {
      ++cluster;
      largest_split = std::max(largest_split, std::abs(p.value));
      EXPECT_EQ(p.side, PoleSide::kNearAxis) << p.value << " r " << p.roundoff_radius;
      EXPECT_TRUE(p.near_origin) << p.value << " r " << p.roundoff_radius;
    } else {
      unstable += p.side == PoleSide::kUnstable ? 1 : 0;
      stable += p.side == PoleSide::kStable ? 1 : 0;
    }
  }
  EXPECT_EQ(cluster, 6);
  EXPECT_GT(largest_split, 1e-6);  // rounding did split the cluster
  EXPECT_EQ(unstable, 1);
  EXPECT_EQ(stable, 3);
  EXPECT_EQ(c.Count(PoleSide::kUnstable), 1);
  EXPECT_EQ(c.Count(PoleSide::kNearAxis), 6);

  // The eigen table says the same, pole for pole.
  LinearModel m;
  m.A = Rotated(a, 11);
  m.B = Eigen::MatrixXd::Zero(10, 1);
  m.C = Eigen::MatrixXd::Zero(1, 10);
  m.D = Eigen::MatrixXd::Zero(1, 1);
  int table_near = 0, table_unstable = 0;
  for (const EigenEntry& e : ComputeEigenTable(testing::Named(m))) {
    table_near += e.side == PoleSide::kNearAxis ? 1 : 0;
    table_unstable += e.side == PoleSide::kUnstable ? 1 : 0;
    EXPECT_EQ(e.stable, e.side == PoleSide::kStable);
  }
  EXPECT_EQ(table_near, 6);
  EXPECT_EQ(table_unstable, 1);
}

// A well-conditioned unstable pole of 1e-3 rad/s next to modes up to
// 400 rad/s (||A||_1 ~ 1e3) is clearly right of the axis: its round-off
// radius is below 1e-10, and it is counted.
TEST(PoleClassification, SlowWellConditionedUnstablePoleIsCounted) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(6, 6);
  a(0, 0) = 1e-3;
  a(1, 1) = -1e-3;
  SetPair(a, 2, -0.5, 80.0);
  a(4, 4) = -50.0;
  a(5, 5) = -400.0;
  const PoleClassification c = ClassifyPoles(Rotated(a, 5));
  EXPECT_EQ(c.Count(PoleSide::kUnstable), 1);
  EXPECT_EQ(c.Count(PoleSide::kStable), 5);
  for (const ClassifiedPole& p : c.poles) {
    EXPECT_GT(p.rcond, 0.5);
    EXPECT_LT(p.roundoff_radius, 1e-10);
    if (p.side == PoleSide::kUnstable) {
      EXPECT_NEAR(p.value.real(), 1e-3, 1e-12);
    }
  }
  // The slow-pole limit of the margins sets it apart from the count.
  EXPECT_EQ(c.Count(PoleSide::kUnstable, 2e-3), 0);
}

TEST(PoleClassification, CriterionAndBadInput) {
  // r = 100 eps ||B||_1 / s exactly.
  const PoleClassification c = ClassifyPoles(Eigen::Vector3cd(cd(1e-9, 0), cd(-1e-9, 1), cd(1e-12, 0)),
                                             Eigen::Vector3d(1.0, 1.0, 0.0), 1e3);
  const double r = 100.0 * std::numeric_limits<double>::epsilon() * 1e3;
  EXPECT_DOUBLE_EQ(c.poles[0].roundoff_radius, r);
  EXPECT_EQ(c.poles[0].side, PoleSide::kUnstable);
  EXPECT_EQ(c.poles[1].side, PoleSide::kStable);
  EXPECT_TRUE(std::isinf(c.poles[2].roundoff_radius));  // s = 0: a defective eigenvalue
  EXPECT_EQ(c.poles[2].side, PoleSide::kNearAxis);
  EXPECT_TRUE(c.poles[2].near_origin);
  EXPECT_EQ(ToString(PoleSide::kNearAxis), "within round-off of the imaginary axis");
  EXPECT_EQ(testing::InvalidArgumentOf(
                [] { ClassifyPoles(Eigen::Vector2cd(cd(1, 0), cd(2, 0)), Eigen::Vector3d(1, 1, 1), 1.0); }),
            "ClassifyPoles: 2 eigenvalues but 3 condition numbers");
  EXPECT_THROW(ClassifyPoles(Eigen::MatrixXd::Zero(2, 3)), std::invalid_argument);
  // A double integrator exactly: s = 0, within round-off of the origin.
  Eigen::Matrix2d di;
  di << 0, 1, 0, 0;
  for (const ClassifiedPole& p : ClassifyPoles(Eigen::MatrixXd(di)).poles) {
    EXPECT_EQ(p.side, PoleSide::kNearAxis);
    EXPECT_TRUE(p.near_origin);
  }
}

// The lift-off model (TVC closed, GNC open), whose eigen table said "38
// eigenvalues, 7 unstable" (40 with the pistons' integral states: the same
// slow poles). Its rigid-body slow poles are:
//   - two drift/attitude triples, one per lateral plane: the lateral
//     velocity tilts the vehicle (an aerodynamic/jet moment, the A entries
//     d q'/d vel.z = -2.3e-5, d r'/d vel.y = 4.0e-5) and the attitude drives
//     the lateral velocity through the thrust (16.8 m/s^2), a loop of three
//     integrators: s^3 = -3.9e-4 and -6.7e-4, roots -0.071, 0.035 +- 0.061j
//     and -0.090, 0.044 +- 0.077j. The two complex pairs diverge with
//     time constants of 28 s and 23 s (the uncontrolled airframe): 4
//     unstable poles, well conditioned (s_i ~ 0.06), counted;
//   - a gravity-gradient oscillation of the positions at 1.21e-3 rad/s
//     (sqrt(g / R) = 1.24e-3), whose real part 1.2e-8 is the model's (it
//     stays when the Jacobian's entries below 1e-10 are zeroed) and 330
//     round-off radii right of the axis (s_i = 0.07): counted unstable,
//     with a time constant of 2.6 years (the margins set it apart as slow);
//   - the roll angle and rate (no roll moment: a double integrator) and the
//     two lateral position roots: a Jordan-like cluster at the origin with
//     s_i ~ 1e-5, which rounding splits to |lambda| ~ 1e-6, one of them at
//     +1.2e-6. Zeroing entries below 1e-14 moves it by 6%: its sign is
//     round-off. Within round-off of the axis, not counted.
// So 6 unstable and 4 within round-off of the axis, where the old count
// took the cluster's +1.2e-6 as a seventh unstable pole.
TEST(PoleClassification, LiftoffHeadlineCountsTheDivergentModesOnly) {
  const CaseFile liftoff = LoadCaseFile(std::string(LVLIN_SOURCE_DIR) + "/cases/liftoff.toml");
  const RunCaseResult r = RunCase(liftoff.vehicle, liftoff.analysis);
  const std::vector<EigenEntry>& eigen = r.report.eigen;
  ASSERT_GE(eigen.size(), 38u);  // 12 rigid-body states, nozzle, pistons, GNC filters, 6 modes
  int unstable = 0, near_axis = 0, drift = 0;
  for (const EigenEntry& e : eigen) {
    if (e.side == PoleSide::kUnstable) {
      ++unstable;
      if (std::abs(e.value) > 0.05 && std::abs(e.value) < 0.1) {
        ++drift;
      } else {
        EXPECT_NEAR(std::abs(e.value), 1.21e-3, 1e-5) << e.value;
      }
    }
    if (e.side == PoleSide::kNearAxis) {
      ++near_axis;
      EXPECT_LT(std::abs(e.value), 1e-5) << e.value;
      EXPECT_LT(std::abs(e.value.real()), e.roundoff_radius);
    }
  }
  EXPECT_EQ(unstable, 6);
  EXPECT_EQ(drift, 4);
  EXPECT_EQ(near_axis, 4);
  const std::string md = ReportMarkdown(r.report);
  EXPECT_NE(md.find(std::to_string(eigen.size()) +
                    " eigenvalues, 6 unstable, 4 pole(s) within round-off of the imaginary axis"),
            std::string::npos);
}

}  // namespace
}  // namespace lvlin
