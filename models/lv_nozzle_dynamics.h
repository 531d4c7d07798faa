#pragma once
// Coupled equations of motion of the launch-vehicle body (LV) and the
// gimballed nozzle, by Kane's method.
//
// Two rigid bodies: the LV body B and the nozzle N, joined at the pivot P by a
// Cardan joint with R_BN = Ry(delta_p) Rz(delta_y) (models/vehicle_params.h).
// Generalised speeds (8):
//   u = [ v (3)  : inertial velocity of the body origin O (station 0), I axes
//         w (3)  : LV angular velocity, B axes
//         d' (2) : nozzle pitch and yaw rates (rad/s) ]
// Angular velocity of N relative to B (B axes): w_rel = G d',
//   G = [ y_B , Ry(delta_p) z_B ]                                 (3 x 2).
// Every velocity below is linear in u, v_X = V_X u + (nothing: no
// time-explicit constraint), w_X = W_X u; V_X and W_X (3 x 8, B axes) are
// the partial velocities and partial angular velocities:
//   LV CG   (body point r_b):        V_b = [R^T, -[r_b]x,  0       ],  W_b = [0, 1, 0]
//   nozzle CG (r_n = P + c, c = R_BN c_N, c_N = (-l_n, 0, 0)):
//                                    V_n = [R^T, -[r_n]x, -[c]x G ],  W_n = [0, 1, G]
//   a nozzle point p_N (N axes from P): as V_n with c = R_BN p_N.
// Accelerations: a_X = V_X u' + a_X^rem, alpha_X = W_X u' + alpha_X^rem with
//   a_b^rem   = w x (w x r_b)
//   a_n^rem   = w x (w x r_n) + 2 w x (w_rel x c) + w_rel x (w_rel x c) + (G' d') x c
//   alpha_n^rem = G' d' + w x w_rel,     G' d' = delta_p' delta_y' (y_B x Ry z_B).
// Kane's equations  F_r + F*_r = 0  (r = 1..8) assemble to
//   M u' = f,
//   M = sum_bodies m V^T V + W^T J W                    (8 x 8, SPD)
//   f = sum_points V^T F + sum_bodies W^T tau + Q_joint
//       - sum_bodies [ m V^T a^rem + W^T (J alpha^rem + w_X x J w_X) ]
// with J the body's central inertia in B axes (the nozzle's turned by R_BN).
// Only applied forces enter f: the pivot's constraint forces do no work, and
// the thrust applied to the nozzle at P acts on the LV through them, which
// is how the thrust moment and the nozzle's inertial reaction ("tail wags
// dog") reach the vehicle. The joint's spring and damper enter as the
// generalised forces Q_joint on the nozzle coordinates.
//
// The constraint reaction at the pivot follows from Newton-Euler on the
// nozzle once u' is known (HingeReaction): the force F_h and the torque
// tau_h (about P) the LV exerts on the nozzle, B axes. tau_h includes the
// spring/damper torque: G^T tau_h = Q_joint.
//
// Units SI; all vectors of the interface are in B axes unless named _I.

#include <Eigen/Dense>

namespace lvlin {

/// Frozen-time mass properties of the two bodies.
struct LvNozzleMassProperties {
  double lv_mass = 0;                                     ///< LV body without nozzle (kg)
  Eigen::Vector3d lv_cg = Eigen::Vector3d::Zero();        ///< body point of the LV CG (m)
  Eigen::Matrix3d lv_inertia = Eigen::Matrix3d::Zero();   ///< about lv_cg, B axes (kg m^2)
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();        ///< body point of the pivot (m)
  double nozzle_mass = 0;                                 ///< (kg)
  double nozzle_cg_offset = 0;                            ///< pivot to nozzle CG, aft along x_N (m)
  Eigen::Matrix3d nozzle_inertia = Eigen::Matrix3d::Zero();  ///< about the nozzle CG, N axes (kg m^2)
};

/// Configuration and generalised speeds of the two bodies.
struct LvNozzleMotion {
  Eigen::Matrix3d R_IB = Eigen::Matrix3d::Identity();  ///< body to inertial
  Eigen::Vector3d velocity_I = Eigen::Vector3d::Zero(); ///< v of the body origin (m/s)
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();      ///< LV body rate, B axes (rad/s)
  Eigen::Vector2d delta = Eigen::Vector2d::Zero();      ///< nozzle pitch, yaw (rad)
  Eigen::Vector2d delta_rate = Eigen::Vector2d::Zero(); ///< (rad/s)
};

/// Time derivative of the generalised speeds.
struct LvNozzleAcceleration {
  Eigen::Vector3d velocity_dot_I = Eigen::Vector3d::Zero();  ///< dv/dt of the body origin, I (m/s^2)
  Eigen::Vector3d omega_dot = Eigen::Vector3d::Zero();       ///< B (rad/s^2)
  Eigen::Vector2d delta_ddot = Eigen::Vector2d::Zero();      ///< (rad/s^2)
};

/// Force and torque the LV exerts on the nozzle at the pivot (B axes).
struct HingeReaction {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< (N)
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  ///< about the pivot (N m)
};

/// Kane's equations of one configuration: construct, add the applied loads,
/// then Solve(). A value type holding its own scratch; cheap to build (no
/// allocation).
class LvNozzleKane {
 public:
  using Matrix38 = Eigen::Matrix<double, 3, 8>;
  using Matrix8 = Eigen::Matrix<double, 8, 8>;
  using Vector8 = Eigen::Matrix<double, 8, 1>;

  LvNozzleKane(const LvNozzleMassProperties& mass, const LvNozzleMotion& motion);

  /// R_BN of the current nozzle angles.
  const Eigen::Matrix3d& R_BN() const { return R_BN_; }
  /// Angular velocity of the nozzle relative to the LV, B axes (rad/s).
  const Eigen::Vector3d& omega_rel() const { return omega_rel_; }
  /// G (3 x 2): nozzle-relative angular velocity per nozzle angle rate.
  const Eigen::Matrix<double, 3, 2>& G() const { return G_; }
  /// Body point of a nozzle point given in N axes from the pivot (m).
  Eigen::Vector3d NozzlePointInBody(const Eigen::Vector3d& p_N) const;
  /// Velocity relative to the LV body of that nozzle point, B axes (m/s).
  Eigen::Vector3d NozzlePointRelativeVelocity(const Eigen::Vector3d& p_N) const;
  /// Body point of the nozzle CG (m).
  const Eigen::Vector3d& nozzle_cg() const { return r_n_; }

  /// A force (B axes, N) at a body point of the LV.
  void AddForceOnLv(const Eigen::Vector3d& body_point, const Eigen::Vector3d& force);
  /// A force (B axes, N) at a nozzle point p_N (N axes from the pivot).
  void AddForceOnNozzle(const Eigen::Vector3d& p_N, const Eigen::Vector3d& force);
  /// A pure torque (B axes, N m) on the LV / on the nozzle.
  void AddTorqueOnLv(const Eigen::Vector3d& torque);
  void AddTorqueOnNozzle(const Eigen::Vector3d& torque);
  /// Generalised joint torques on (pitch, yaw) (N m): pivot spring/damper;
  /// equal and opposite on the two bodies by construction.
  void AddJointTorque(const Eigen::Vector2d& tau);

  /// Mass matrix M (8 x 8) and right-hand side f (8) of M u' = f.
  const Matrix8& mass_matrix() const { return M_; }
  Vector8 RightHandSide() const { return f_; }

  /// u' from M u' = f (LDLT). Throws std::runtime_error if M is not
  /// positive definite (e.g. a nozzle with no inertia about a gimbal axis).
  LvNozzleAcceleration Solve() const;
  /// The LV's accelerations for a prescribed nozzle motion (angles and
  /// rates from the motion, angular accelerations `delta_ddot`): the first
  /// six Kane equations with the nozzle terms moved to the right-hand side.
  /// Works for a massless nozzle. The result carries delta_ddot.
  LvNozzleAcceleration SolvePrescribedNozzle(const Eigen::Vector2d& delta_ddot) const;

  /// Newton-Euler on the nozzle for accelerations `acc`: the pivot reaction.
  HingeReaction Reaction(const LvNozzleAcceleration& acc) const;
  /// Inertial acceleration (B axes) of the LV CG / nozzle CG for `acc`.
  Eigen::Vector3d LvCgAcceleration(const LvNozzleAcceleration& acc) const;
  Eigen::Vector3d NozzleCgAcceleration(const LvNozzleAcceleration& acc) const;
  /// Sum of the applied forces (B) and of their moments about the LV CG
  /// (B, N m) on the LV body (for the LV-side balance check in tests).
  const Eigen::Vector3d& lv_applied_force() const { return lv_force_; }
  const Eigen::Vector3d& lv_applied_moment_about_cg() const { return lv_moment_; }

 private:
  static Vector8 Stack(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector2d& c);
  Vector8 UDot(const LvNozzleAcceleration& acc) const;

  LvNozzleMassProperties mass_;
  LvNozzleMotion motion_;
  Eigen::Matrix3d R_BN_, J_n_B_;
  Eigen::Matrix<double, 3, 2> G_;
  Eigen::Vector3d omega_rel_, c_, r_n_, omega_n_, Gdot_ddelta_;
  Matrix38 V_b_, W_b_, V_n_, W_n_;
  Eigen::Vector3d a_b_rem_, a_n_rem_, alpha_n_rem_;
  Matrix8 M_;
  Vector8 f_;
  // Applied loads on the nozzle (for the reaction): force sum (B) and moment
  // about the pivot (B); on the LV: force sum and moment about its CG.
  Eigen::Vector3d nozzle_force_, nozzle_moment_pivot_, lv_force_, lv_moment_;
};

}  // namespace lvlin
