// Kane's equations of the LV body + gimballed nozzle against closed forms
// (docs/references.md, "Tail wags dog"; planar small-angle
// relations with thrust T at the pivot, l_c pivot to composite CG, l_n pivot
// to nozzle CG, J_n nozzle inertia about the pivot).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <utility>
#include <vector>

#include "models/lv_nozzle_dynamics.h"
#include "models/rotation.h"

namespace lvlin {
namespace {

// A VEGA-like vehicle at lift-off (docs/references.md section 3;
// inertia and CG chosen, see cases/liftoff.toml).
struct Planar {
  double M = 137000;       // composite mass (kg)
  double x_cg = 12.0;      // composite CG station (m)
  double Jc = 8.0e6;       // composite pitch inertia about its CG (kg m^2)
  double x_p = 2.0;        // pivot station (m)
  double m_n = 800;        // nozzle mass (kg)
  double l_n = 0.9;        // pivot to nozzle CG, aft (m)
  double Jn_pivot = 1400;  // nozzle pitch inertia about the pivot (kg m^2)
  double T = 2.2e6;        // thrust (N)

  // LV body = composite minus nozzle (parallel-axis theorem, planar).
  LvNozzleMassProperties Mass() const {
    LvNozzleMassProperties p;
    const double x_n = x_p - l_n;
    p.lv_mass = M - m_n;
    const double x_b = (M * x_cg - m_n * x_n) / p.lv_mass;
    const double I0 = Jn_pivot - m_n * l_n * l_n;  // about the nozzle CG
    const double Jb = Jc - I0 - m_n * (x_n - x_cg) * (x_n - x_cg) - p.lv_mass * (x_b - x_cg) * (x_b - x_cg);
    p.lv_cg = {x_b, 0, 0};
    p.lv_inertia = Eigen::Vector3d(1.2e5, Jb, Jb).asDiagonal();
    NozzleMassProperties& n = p.nozzles.emplace_back();
    n.pivot = {x_p, 0, 0};
    n.mass = m_n;
    n.cg_offset = l_n;
    n.inertia = Eigen::Vector3d(600, I0, I0).asDiagonal();
    return p;
  }
};

// Pitch angular acceleration of the LV (about +y_B) for an imposed nozzle
// pitch angle and angular acceleration, thrust at the pivot along the nozzle
// axis, no gravity or aerodynamics.
double PitchAcceleration(const LvNozzleMassProperties& mass, double T, double delta, double delta_ddot,
                         LvNozzleKane* out = nullptr) {
  LvNozzleMotion motion;
  motion.delta = Eigen::Vector2d(delta, 0);
  LvNozzleKane kane(mass, motion);
  kane.AddForceOnNozzle(Eigen::Vector3d::Zero(), kane.R_BN() * Eigen::Vector3d(T, 0, 0));
  const LvNozzleAcceleration acc = kane.SolvePrescribedNozzle(Eigen::Vector2d(delta_ddot, 0));
  if (out) *out = kane;
  return acc.omega_dot.y();
}

TEST(LvNozzleKane, RigidLimitThrustMomentOverInertia) {
  // Massless nozzle: theta'' = -T l_c delta / J (positive nozzle pitch turns
  // the thrust to -z_B, a negative moment about +y_B). Exact in the linear
  // limit: J is the composite inertia, l_c pivot to composite CG.
  Planar v;
  v.m_n = 0;
  v.l_n = 0;
  v.Jn_pivot = 0;
  const double delta = 1e-6;
  const double got = PitchAcceleration(v.Mass(), v.T, delta, 0.0);
  const double l_c = v.x_cg - v.x_p;
  EXPECT_NEAR(got, -v.T * l_c * delta / v.Jc, 1e-9 * std::abs(got));
}

TEST(LvNozzleKane, TailWagsDogZero) {
  // theta'' = -(T l_c delta + (J_n + m_n l_n l_c) delta'') / J + O(m_n/M):
  // the response vanishes at delta'' = -omega_twd^2 delta with
  // omega_twd = sqrt(T l_c / (J_n + m_n l_n l_c)) (moment form, J_n about the pivot).
  Planar v;
  const LvNozzleMassProperties mass = v.Mass();
  const double h = 1e-6;
  // theta'' is linear in (delta, delta''): read both coefficients.
  const double a_delta = PitchAcceleration(mass, v.T, h, 0.0) / h;
  const double a_ddot = PitchAcceleration(mass, v.T, 0.0, h) / h;
  const double omega_model = std::sqrt(a_delta / a_ddot);
  const double l_c = v.x_cg - v.x_p;
  const double omega_twd = std::sqrt(v.T * l_c / (v.Jn_pivot + v.m_n * v.l_n * l_c));
  EXPECT_NEAR(omega_model / omega_twd, 1.0, 0.01) << omega_model << " vs " << omega_twd;
  RecordProperty("omega_twd_ratio", std::to_string(omega_model / omega_twd));
  // The coefficients themselves (J composite): 0.1 %.
  EXPECT_NEAR(a_delta, -v.T * l_c / v.Jc, 1e-3 * v.T * l_c / v.Jc);
  EXPECT_NEAR(a_ddot, -(v.Jn_pivot + v.m_n * v.l_n * l_c) / v.Jc,
              1e-3 * (v.Jn_pivot + v.m_n * v.l_n * l_c) / v.Jc);
}

// A general 3D state: deflected nozzle, all rates non-zero, loads on both bodies.
struct General {
  LvNozzleMassProperties mass;
  LvNozzleMotion motion;
  Eigen::Vector2d joint{-870.0, 455.0};
  LvNozzleKane Build() const {
    LvNozzleKane k(mass, motion);
    k.AddForceOnNozzle(Eigen::Vector3d::Zero(), k.R_BN() * Eigen::Vector3d(2.2e6, 0, 0));
    k.AddForceOnNozzle(Eigen::Vector3d(0.1, 0.0, -1.35), Eigen::Vector3d(-3e4, 2e3, 1e3));
    k.AddForceOnLv(Eigen::Vector3d(3.2, 0.0, -1.35), Eigen::Vector3d(3e4, -2e3, -1e3));
    k.AddForceOnLv(Eigen::Vector3d(21.0, 0, 0), Eigen::Vector3d(-1e4, 5e3, -8e3));
    k.AddForceOnNozzle(Eigen::Vector3d(-0.9, 0, 0), Eigen::Vector3d(0, 0, -800 * 9.8));
    k.AddTorqueOnLv(Eigen::Vector3d(10, -20, 30));
    k.AddJointTorque(joint);
    return k;
  }
  General() {
    Planar v;
    mass = v.Mass();
    mass.lv_cg.y() = 0.02;  // a little asymmetry
    mass.lv_inertia(0, 1) = mass.lv_inertia(1, 0) = 2e3;
    mass.nozzles[0].inertia(1, 2) = mass.nozzles[0].inertia(2, 1) = 15;
    motion.R_IB = RotY(0.3) * RotZ(-0.1) * RotX(0.7);
    motion.velocity_I = {50, -3, 4};
    motion.omega = {0.4, -0.05, 0.08};
    motion.delta = Eigen::Vector2d(0.06, -0.04);
    motion.delta_rate = Eigen::Vector2d(0.3, -0.5);
  }
};

// The constructor's kinematics step, by hand: nozzle angles (p, y) give
// R_BN = Ry(p) Rz(y), G = [y_B, Ry(p) z_B] = [(0, 1, 0), (sin p, 0, cos p)],
// the relative rate G d' and the CG at pivot + R_BN (-l_n, 0, 0) =
// pivot - l_n (cos p cos y, sin y, -sin p cos y); an off-axis pivot moves it
// with it. The load sums start at zero.
TEST(LvNozzleKane, NozzleKinematicsByHand) {
  Planar v;
  LvNozzleMassProperties mass = v.Mass();
  mass.nozzles[0].pivot = {2.0, 0.3, -0.1};
  LvNozzleMotion motion;
  const double p = 0.05, y = -0.03;
  motion.delta = Eigen::Vector2d(p, y);
  motion.delta_rate = Eigen::Vector2d(0.2, 0.1);
  const LvNozzleKane k(mass, motion);
  EXPECT_LT((k.R_BN() - RotY(p) * RotZ(y)).norm(), 1e-16);
  EXPECT_EQ(k.G().col(0), Eigen::Vector3d(0, 1, 0));
  EXPECT_NEAR(k.G()(0, 1), std::sin(p), 1e-16);
  EXPECT_NEAR(k.G()(1, 1), 0.0, 1e-16);
  EXPECT_NEAR(k.G()(2, 1), std::cos(p), 1e-16);
  EXPECT_LT((k.omega_rel() - Eigen::Vector3d(0.1 * std::sin(p), 0.2, 0.1 * std::cos(p))).norm(), 1e-16);
  const Eigen::Vector3d cg = Eigen::Vector3d(2.0, 0.3, -0.1) -
                             v.l_n * Eigen::Vector3d(std::cos(p) * std::cos(y), std::sin(y), -std::sin(p) * std::cos(y));
  EXPECT_LT((k.nozzle_cg() - cg).norm(), 1e-15);
  EXPECT_EQ(k.pivot_deformed(), mass.nozzles[0].pivot);
  EXPECT_EQ(k.R_BN_deformed(), k.R_BN());
  EXPECT_EQ(k.nozzle_applied_force(), Eigen::Vector3d::Zero());
  EXPECT_EQ(k.lv_applied_force(), Eigen::Vector3d::Zero());
}

// The constructor's rigid inertia step at rest with the nozzle straight
// (R_IB = I): the translation block is the whole mass, the nozzle block its
// inertia about the pivot (J_n + m_n l_n^2 per gimbal axis), the nozzle's
// pitch couples with translation along z_B by m_n l_n (its CG l_n aft of the
// pivot moves +z for a positive pitch rate) and with the body's pitch rate by
// J_n - m_n l_n (x_p - l_n) (the body's pitch about the origin moves that CG
// at x_p - l_n to -z); at rest there is no velocity term.
TEST(LvNozzleKane, RigidMassMatrixAtRestByHand) {
  const Planar v;
  const LvNozzleMassProperties mass = v.Mass();
  const LvNozzleKane k(mass, LvNozzleMotion{});
  const Eigen::MatrixXd& M = k.mass_matrix();
  const double J_n = mass.nozzles[0].inertia(1, 1);
  EXPECT_LT((M.topLeftCorner<3, 3>() - v.M * Eigen::Matrix3d::Identity()).norm(), 1e-9 * v.M);
  EXPECT_NEAR(M(6, 6), v.Jn_pivot, 1e-9 * v.Jn_pivot);
  EXPECT_NEAR(M(7, 7), mass.nozzles[0].inertia(2, 2) + v.m_n * v.l_n * v.l_n, 1e-9 * v.Jn_pivot);
  EXPECT_NEAR(M(2, 6), v.m_n * v.l_n, 1e-12 * v.m_n * v.l_n);
  EXPECT_NEAR(M(6, 2), v.m_n * v.l_n, 1e-12 * v.m_n * v.l_n);
  EXPECT_NEAR(M(4, 6), J_n - v.m_n * v.l_n * (v.x_p - v.l_n), 1e-9 * v.Jn_pivot);
  EXPECT_NEAR(M(0, 6), 0.0, 1e-12);
  EXPECT_EQ(k.RightHandSide(), Eigen::VectorXd::Zero(8));
}

TEST(LvNozzleKane, MassMatrixSymmetricPositiveDefinite) {
  const General g;
  const LvNozzleKane k = g.Build();
  const auto& M = k.mass_matrix();
  EXPECT_LT((M - M.transpose()).norm(), 1e-9 * M.norm());
  Eigen::SelfAdjointEigenSolver<LvNozzleKane::Matrix8> eig(M);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
}

TEST(LvNozzleKane, HingeReactionBalancesTheLvBodyAndCarriesTheJointTorque) {
  // The reaction comes from Newton-Euler on the nozzle; check it against the
  // LV body's own Newton-Euler (independent) and its projection on the
  // gimbal axes against the joint torque.
  const General g;
  const LvNozzleKane k = g.Build();
  const LvNozzleAcceleration acc = k.Solve();
  const HingeReaction h = k.Reaction(acc);
  // LV: m a = F_applied - F_h
  const Eigen::Vector3d a_b = k.LvCgAcceleration(acc);
  const Eigen::Vector3d lhs_f = g.mass.lv_mass * a_b;
  const Eigen::Vector3d rhs_f = k.lv_applied_force() - h.force;
  EXPECT_LT((lhs_f - rhs_f).norm(), 1e-9 * rhs_f.norm() + 1e-6);
  // LV about its CG: J alpha + w x J w = M_applied - tau_h + (P - cg) x (-F_h)
  const Eigen::Vector3d& w = g.motion.omega;
  const Eigen::Matrix3d& J = g.mass.lv_inertia;
  const Eigen::Vector3d lhs_m = J * acc.omega_dot + w.cross(J * w);
  const Eigen::Vector3d rhs_m =
      k.lv_applied_moment_about_cg() - h.torque + (g.mass.nozzles[0].pivot - g.mass.lv_cg).cross(-h.force);
  EXPECT_LT((lhs_m - rhs_m).norm(), 1e-9 * rhs_m.norm() + 1e-6);
  // Along the gimbal axes the pivot transmits exactly the joint torque.
  EXPECT_LT((k.G().transpose() * h.torque - g.joint).norm(), 1e-6);
  // And the thrust really is carried by the pivot: |F_h| ~ T.
  EXPECT_GT(h.force.norm(), 2.0e6);
}

TEST(LvNozzleKane, FreeSystemConservesMomentum) {
  // No applied loads: total linear momentum is constant, so
  // m_b a_b + m_n a_n = 0 with a full 3D motion (velocity-dependent terms).
  General g;
  LvNozzleKane k(g.mass, g.motion);
  const LvNozzleAcceleration acc = k.Solve();
  const Eigen::Vector3d p_dot =
      g.mass.lv_mass * k.LvCgAcceleration(acc) + g.mass.nozzles[0].mass * k.NozzleCgAcceleration(acc);
  EXPECT_LT(p_dot.norm(), 1e-7 * g.mass.lv_mass);
}

TEST(LvNozzleKane, PrescribedNozzleMatchesFullSolve) {
  const General g;
  const LvNozzleKane k = g.Build();
  const LvNozzleAcceleration full = k.Solve();
  const LvNozzleAcceleration pres = k.SolvePrescribedNozzle(full.delta_ddot);
  EXPECT_LT((full.omega_dot - pres.omega_dot).norm(), 1e-9 * full.omega_dot.norm());
  EXPECT_LT((full.velocity_dot_I - pres.velocity_dot_I).norm(), 1e-9 * full.velocity_dot_I.norm());
}

}  // namespace
}  // namespace lvlin

namespace lvlin {
namespace {

// ---------------------------------------------------------------- K nozzles
// A heavy lifter: a core nozzle on the axis and four booster nozzles on
// pivots 3 m off the axis at +y, -y, +z, -z (docs/references.md
// has no public numbers for it; masses and inertias of the order of
// cases/heavy_lift.toml).
struct HeavyLift {
  LvNozzleMassProperties mass;
  LvNozzleMotion motion;
  HeavyLift() {
    mass.lv_mass = 5.6e5;
    mass.lv_cg = {22.0, 0.0, 0.0};
    mass.lv_inertia = Eigen::Vector3d(6.0e6, 9.0e7, 9.0e7).asDiagonal();
    const std::vector<Eigen::Vector3d> pivots = {
        {2.0, 0, 0}, {1.5, 3.0, 0}, {1.5, -3.0, 0}, {1.5, 0, 3.0}, {1.5, 0, -3.0}};
    for (std::size_t k = 0; k < pivots.size(); ++k) {
      NozzleMassProperties& n = mass.nozzles.emplace_back();
      n.pivot = pivots[k];
      n.mass = k == 0 ? 1200 : 800;
      n.cg_offset = k == 0 ? 1.1 : 0.9;
      const double Jcg = k == 0 ? 1500 : 752;
      n.inertia = Eigen::Vector3d(0.5 * Jcg, Jcg, Jcg).asDiagonal();
    }
    motion.delta = Eigen::VectorXd::Zero(10);
    motion.delta_rate = Eigen::VectorXd::Zero(10);
  }
  int K() const { return static_cast<int>(mass.nozzles.size()); }
  double CompositeMass() const {
    double m = mass.lv_mass;
    for (const auto& n : mass.nozzles) m += n.mass;
    return m;
  }
  Eigen::Vector3d CompositeCg() const {
    Eigen::Vector3d s = mass.lv_mass * mass.lv_cg;
    for (const auto& n : mass.nozzles) s += n.mass * (n.pivot - Eigen::Vector3d(n.cg_offset, 0, 0));
    return s / CompositeMass();
  }
  // Composite pitch inertia about the composite CG (nozzles undeflected).
  double CompositePitchInertia() const {
    const Eigen::Vector3d c = CompositeCg();
    double J = mass.lv_inertia(1, 1) + mass.lv_mass * std::pow(mass.lv_cg.x() - c.x(), 2);
    for (const auto& n : mass.nozzles) {
      const Eigen::Vector3d r = n.pivot - Eigen::Vector3d(n.cg_offset, 0, 0) - c;
      J += n.inertia(1, 1) + n.mass * (r.x() * r.x() + r.z() * r.z());
    }
    return J;
  }
};

constexpr double kBoosterThrust = 4.0e6, kCoreThrust = 2.0e6;
double ThrustOf(int k) { return k == 0 ? kCoreThrust : kBoosterThrust; }

// Thrust of every nozzle at its pivot along its axis.
void AddThrusts(LvNozzleKane& kane) {
  for (int k = 0; k < kane.num_nozzles(); ++k)
    kane.AddForceAtPivot(kane.R_BN(k) * Eigen::Vector3d(ThrustOf(k), 0, 0), k);
}

TEST(LvNozzleKaneK, ArrowMassMatrixWithoutNozzleNozzleTerms) {
  HeavyLift h;
  h.motion.delta << 0.02, -0.01, 0.03, 0.01, -0.02, 0.04, 0.01, 0.0, -0.03, 0.02;
  const LvNozzleKane k(h.mass, h.motion);
  ASSERT_EQ(k.num_rigid(), 16);
  const Eigen::MatrixXd& M = k.mass_matrix();
  EXPECT_LT((M - M.transpose()).norm(), 1e-12 * M.norm());
  for (int a = 0; a < 5; ++a)
    for (int b = 0; b < 5; ++b)
      if (a != b) {
        EXPECT_EQ((M.block<2, 2>(6 + 2 * a, 6 + 2 * b).norm()), 0.0);
      }
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff(), 0.0);
}

// Random but physical bending modes: shapes at every pivot of the size of a
// 0.6 kt vehicle's mass-normalised modes.
LvModalState RandomModes(int K, int n, unsigned seed) {
  std::srand(seed);
  auto rnd = [] { return 2.0 * std::rand() / RAND_MAX - 1.0; };
  LvModalState ms;
  for (int k = 0; k < K; ++k) {
    Eigen::Matrix<double, 3, Eigen::Dynamic> u(3, n), t(3, n);
    for (int j = 0; j < n; ++j) {
      u.col(j) << 1e-4 * rnd(), 1.3e-3 * rnd(), 1.3e-3 * rnd();
      t.col(j) << 2e-5 * rnd(), 1.5e-4 * rnd(), 1.5e-4 * rnd();
    }
    ms.pivot_displacement.push_back(u);
    ms.pivot_rotation.push_back(t);
  }
  ms.omega.resize(n);
  ms.zeta = Eigen::VectorXd::Constant(n, 0.01);
  ms.eta.resize(n);
  ms.eta_rate.resize(n);
  for (int j = 0; j < n; ++j) {
    ms.omega(j) = 2 * M_PI * (2.0 + 1.5 * j);
    ms.eta(j) = 0.05 * rnd();
    ms.eta_rate(j) = 0.5 * rnd();
  }
  return ms;
}

// A general motion with loads on every body.
LvNozzleKane LoadedGeneral(const HeavyLift& h, const LvModalState* ms) {
  LvNozzleKane k(h.mass, h.motion, ms);
  AddThrusts(k);
  for (int j = 0; j < k.num_nozzles(); ++j) {
    k.AddForceOnNozzle(Eigen::Vector3d(0.1, 1.35, 0.0), Eigen::Vector3d(-3e4 + 1e3 * j, 2e3, 1e3), j);
    k.AddForceOnLv(h.mass.nozzles[static_cast<std::size_t>(j)].pivot + Eigen::Vector3d(1.2, 1.35, 0),
                   Eigen::Vector3d(3e4, -2e3, -1e3));
    k.AddNozzleWeight(Eigen::Vector3d(-800 * 9.8, 0, 0), j);
    k.AddTorqueOnNozzle(Eigen::Vector3d(5, -3, 2), j);
    k.AddJointTorque(Eigen::Vector2d(-870.0 + 10 * j, 455.0 - 20 * j), j);
  }
  k.AddForceOnLv(Eigen::Vector3d(41.0, 0, 0), Eigen::Vector3d(-1e4, 5e3, -8e3));
  k.AddTorqueOnLv(Eigen::Vector3d(10, -20, 30));
  if (ms) k.AddModalForce(Eigen::VectorXd::LinSpaced(ms->size(), -50.0, 80.0));
  return k;
}

HeavyLift MovingHeavyLift() {
  HeavyLift h;
  h.motion.R_IB = RotY(0.3) * RotZ(-0.1) * RotX(0.7);
  h.motion.velocity_I = {50, -3, 4};
  h.motion.omega = {0.04, -0.05, 0.08};
  h.motion.delta << 0.02, -0.01, 0.03, 0.01, -0.02, 0.04, 0.01, 0.0, -0.03, 0.02;
  h.motion.delta_rate << 0.3, -0.5, 0.1, 0.2, -0.3, 0.4, 0.2, -0.1, 0.05, 0.3;
  return h;
}

Eigen::VectorXd Stacked(const LvNozzleAcceleration& a) {
  Eigen::VectorXd u(6 + a.delta_ddot.size() + a.eta_ddot.size());
  u << a.velocity_dot_I, a.omega_dot, a.delta_ddot, a.eta_ddot;
  return u;
}

TEST(LvNozzleKaneK, DenseAndSchurAgreeWithFiveNozzlesAndModes) {
  const HeavyLift h = MovingHeavyLift();
  const LvModalState ms = RandomModes(5, 12, 7);
  const LvNozzleKane k = LoadedGeneral(h, &ms);
  ASSERT_EQ(k.FullMassMatrix().rows(), 16 + 12);
  const Eigen::VectorXd schur = Stacked(k.Solve(MassMatrixFormulation::kSchur));
  const Eigen::VectorXd dense = Stacked(k.Solve(MassMatrixFormulation::kDense));
  // Per block (translation, rotation, nozzles, modes), relative to its size.
  for (auto [b0, len] : {std::pair{0, 3}, {3, 3}, {6, 10}, {16, 12}})
    EXPECT_LT((schur.segment(b0, len) - dense.segment(b0, len)).norm(), 1e-10 * dense.segment(b0, len).norm())
        << "block at " << b0;
  // And the modes do couple the nozzles: the solution differs from the rigid one.
  const Eigen::VectorXd rigid = Stacked(LoadedGeneral(h, nullptr).Solve());
  EXPECT_GT((rigid.segment(6, 10) - schur.segment(6, 10)).norm(), 1e-6 * rigid.segment(6, 10).norm());
}

// Newton-Euler of the whole system from Kane's solution: the applied forces
// equal the rate of change of the total momentum, and their moments about
// any point Q equal sum r_Q x m a + J alpha + w x J w (the pivot forces,
// internal, cancel).
TEST(LvNozzleKaneK, MomentumAndAngularMomentumBalanceOfTheWholeSystem) {
  const HeavyLift h = MovingHeavyLift();
  const LvNozzleKane k = LoadedGeneral(h, nullptr);
  const LvNozzleAcceleration acc = k.Solve();
  Eigen::Vector3d force = k.lv_applied_force();
  Eigen::Vector3d p_dot = h.mass.lv_mass * k.LvCgAcceleration(acc);
  // Moments about the body origin (station 0 on the axis).
  const Eigen::Vector3d& w = h.motion.omega;
  const Eigen::Matrix3d& Jb = h.mass.lv_inertia;
  Eigen::Vector3d moment = k.lv_applied_moment_about_cg() + h.mass.lv_cg.cross(k.lv_applied_force());
  Eigen::Vector3d h_dot = h.mass.lv_cg.cross(p_dot) + Jb * acc.omega_dot + w.cross(Jb * w);
  for (int j = 0; j < k.num_nozzles(); ++j) {
    const NozzleMassProperties& n = h.mass.nozzles[static_cast<std::size_t>(j)];
    const Eigen::Vector3d a = k.NozzleCgAcceleration(acc, j);
    force += k.nozzle_applied_force(j);
    p_dot += n.mass * a;
    moment += k.nozzle_applied_moment_about_pivot(j) + n.pivot.cross(k.nozzle_applied_force(j));
    // Nozzle angular velocity and acceleration (B axes): w + G d', and
    // alpha = W u' + alpha_rem from the pivot reaction's Newton-Euler.
    const Eigen::Matrix3d J = k.R_BN(j) * n.inertia * k.R_BN(j).transpose();
    const Eigen::Vector3d wn = w + k.omega_rel(j);
    const Eigen::Vector2d dr = h.motion.delta_rate.segment<2>(2 * j);
    const Eigen::Vector3d alpha = acc.omega_dot + k.G(j) * acc.nozzle_ddot(j) +
                                  dr(0) * dr(1) * Eigen::Vector3d::UnitY().cross(k.G(j).col(1)) +
                                  w.cross(k.omega_rel(j));
    h_dot += k.nozzle_cg(j).cross(n.mass * a) + J * alpha + wn.cross(J * wn);
  }
  EXPECT_LT((force - p_dot).norm(), 1e-9 * force.norm()) << force.transpose() << " vs " << p_dot.transpose();
  EXPECT_LT((moment - h_dot).norm(), 1e-9 * moment.norm()) << moment.transpose() << " vs " << h_dot.transpose();
  // The LV alone balances with the K pivot reactions (F_h on each nozzle).
  Eigen::Vector3d lv_force = k.lv_applied_force();
  for (int j = 0; j < k.num_nozzles(); ++j) lv_force -= k.Reaction(acc, j).force;
  EXPECT_LT((lv_force - h.mass.lv_mass * k.LvCgAcceleration(acc)).norm(), 1e-9 * force.norm());
  // Along each nozzle's gimbal axes the pivot carries exactly its joint torque.
  for (int j = 0; j < k.num_nozzles(); ++j)
    EXPECT_LT((k.G(j).transpose() * k.Reaction(acc, j).torque - Eigen::Vector2d(-870.0 + 10 * j, 455.0 - 20 * j))
                  .norm(),
              1e-6);
}

// LV pitch acceleration for nozzle k alone pitched by delta with angular
// acceleration delta_ddot (every other nozzle undeflected), thrusts on.
double PitchAccelerationOfOne(const HeavyLift& base, int k, double delta, double delta_ddot) {
  HeavyLift h = base;
  h.motion.delta(2 * k) = delta;
  LvNozzleKane kane(h.mass, h.motion);
  AddThrusts(kane);
  Eigen::VectorXd dd = Eigen::VectorXd::Zero(2 * h.K());
  dd(2 * k) = delta_ddot;
  return kane.SolvePrescribedNozzle(dd).omega_dot.y();
}

TEST(LvNozzleKaneK, TailWagsDogZeroOfEveryNozzle) {
  // As LvNozzleKane.TailWagsDogZero, nozzle by nozzle: the LV's pitch
  // response to nozzle k vanishes at omega_k = sqrt(T_k l_c / (J_k + m_k l_k l_c)),
  // l_c its pivot to the composite CG along the axis, J_k about its pivot.
  const HeavyLift h;
  const double h_step = 1e-6;
  const double base = PitchAccelerationOfOne(h, 0, 0.0, 0.0);  // the undeflected vehicle (zero by symmetry)
  const Eigen::Vector3d cg = h.CompositeCg();
  for (int k = 0; k < h.K(); ++k) {
    const double a_delta = (PitchAccelerationOfOne(h, k, h_step, 0.0) - base) / h_step;
    const double a_ddot = (PitchAccelerationOfOne(h, k, 0.0, h_step) - base) / h_step;
    const double omega_model = std::sqrt(a_delta / a_ddot);
    const NozzleMassProperties& n = h.mass.nozzles[static_cast<std::size_t>(k)];
    const double l_c = cg.x() - n.pivot.x();
    const double Jp = n.inertia(1, 1) + n.mass * n.cg_offset * n.cg_offset;
    const double omega_twd = std::sqrt(ThrustOf(k) * l_c / (Jp + n.mass * n.cg_offset * l_c));
    // The closed form drops O(m_k / M) terms: 0.05 % here; 0.2 % allowed.
    EXPECT_NEAR(omega_model / omega_twd, 1.0, 2e-3) << "nozzle " << k << ": " << omega_model << " vs " << omega_twd;
    // The thrust-moment coefficient, with the composite inertia: T_k l_c
    // plus the moment of the total thrust F about the composite CG that
    // the nozzle's swing (m_k l_k delta along z_B) shifts: F m_k l_k / M,
    // 0.1 % for the core, whose thrust is a ninth of F. With it the
    // coefficient agrees to 1e-7 (the boosters on the z axis: their own
    // offset in pitch), 1e-12 for the others; 1e-6 allowed.
    double F = 0;
    for (int j = 0; j < h.K(); ++j) F += ThrustOf(j);
    const double want =
        -(ThrustOf(k) * l_c + F * n.mass * n.cg_offset / h.CompositeMass()) / h.CompositePitchInertia();
    EXPECT_NEAR(a_delta, want, 1e-6 * std::abs(want)) << "nozzle " << k;
  }
}

TEST(LvNozzleKaneK, FourBoostersPitchedTogetherMakeNoRollAndFourTimesOneBoostersPitch) {
  // Boosters at +y, -y, +z, -z: pitching all four by delta gives no roll;
  // the pitch response is four times that of one booster on the y axis
  // (the z-axis boosters' cos(delta) thrust offsets cancel in pairs).
  const HeavyLift h;
  const double delta = 1e-4;
  auto accel = [&](const std::vector<int>& pitched) {
    HeavyLift v = h;
    for (int k : pitched) v.motion.delta(2 * k) = delta;
    LvNozzleKane kane(v.mass, v.motion);
    AddThrusts(kane);
    return kane.SolvePrescribedNozzle(Eigen::VectorXd::Zero(10)).omega_dot;
  };
  const Eigen::Vector3d none = accel({});
  const Eigen::Vector3d four = accel({1, 2, 3, 4}) - none;
  const Eigen::Vector3d one = accel({1}) - none;
  EXPECT_LT(std::abs(four.x()), 1e-9 * std::abs(four.y())) << four.transpose();
  EXPECT_LT(std::abs(four.z()), 1e-9 * std::abs(four.y())) << four.transpose();
  EXPECT_NEAR(four.y() / one.y(), 4.0, 1e-8);
  // One booster alone does roll the vehicle: a positive pitch of the +y
  // booster turns its thrust to -z_B, a negative moment about x_B.
  EXPECT_LT(one.x(), 0.0);
}

}  // namespace
}  // namespace lvlin
