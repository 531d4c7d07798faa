// Kane's equations of the LV body + gimballed nozzle against closed forms
// (shared/reference/equations.md, "Tail wags dog"; planar small-angle
// relations with thrust T at the pivot, l_c pivot to composite CG, l_n pivot
// to nozzle CG, J_n nozzle inertia about the pivot).

#include <gtest/gtest.h>

#include <cmath>

#include "models/lv_nozzle_dynamics.h"
#include "models/rotation.h"

namespace lvlin {
namespace {

// A VEGA-like vehicle at lift-off (shared/reference/vehicles.md section 3;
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
    p.pivot = {x_p, 0, 0};
    p.nozzle_mass = m_n;
    p.nozzle_cg_offset = l_n;
    p.nozzle_inertia = Eigen::Vector3d(600, I0, I0).asDiagonal();
    return p;
  }
};

// Pitch angular acceleration of the LV (about +y_B) for an imposed nozzle
// pitch angle and angular acceleration, thrust at the pivot along the nozzle
// axis, no gravity or aerodynamics.
double PitchAcceleration(const LvNozzleMassProperties& mass, double T, double delta, double delta_ddot,
                         LvNozzleKane* out = nullptr) {
  LvNozzleMotion motion;
  motion.delta = {delta, 0};
  LvNozzleKane kane(mass, motion);
  kane.AddForceOnNozzle(Eigen::Vector3d::Zero(), kane.R_BN() * Eigen::Vector3d(T, 0, 0));
  const LvNozzleAcceleration acc = kane.SolvePrescribedNozzle({delta_ddot, 0});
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
    mass.nozzle_inertia(1, 2) = mass.nozzle_inertia(2, 1) = 15;
    motion.R_IB = RotY(0.3) * RotZ(-0.1) * RotX(0.7);
    motion.velocity_I = {50, -3, 4};
    motion.omega = {0.4, -0.05, 0.08};
    motion.delta = {0.06, -0.04};
    motion.delta_rate = {0.3, -0.5};
  }
};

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
      k.lv_applied_moment_about_cg() - h.torque + (g.mass.pivot - g.mass.lv_cg).cross(-h.force);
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
      g.mass.lv_mass * k.LvCgAcceleration(acc) + g.mass.nozzle_mass * k.NozzleCgAcceleration(acc);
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
