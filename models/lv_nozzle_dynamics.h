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
//
// ## Bending modes (n mass-normalised modal coordinates eta)
// With modes the generalised speeds become u = [v, w, d', eta'] (8 + n).
// The modal data are the free-free modes of the WHOLE vehicle with the nozzle
// locked at zero deflection (the usual structural model, the nozzle's mass
// and inertia in the FEM), mass-normalised and orthogonal to the rigid
// motions of that vehicle (mean axes): for the locked vehicle the modal mass
// block is the identity and the rigid-elastic coupling vanishes. What they
// do not contain is the nozzle's motion relative to its locked position, so
// the nozzle enters exactly as in the rigid case (LV = whole vehicle minus
// the nozzle at zero deflection): as its actual contribution minus its
// locked one. The nozzle rides on the pivot's cross-section, whose elastic
// displacement and small rotation are Phi_u(P) eta and Phi_theta(P) eta
// (models/bending_modes.h), so its partial velocities gain the columns
//   V_n,e = Phi_u(P) - [c]x Phi_theta(P),  W_n,e = Phi_theta(P)      (3 x n)
// and the mass matrix is the bordered
//   M = [ M_rr  M_re ]      M_re (8 x n):
//       [ M_er  I    ]        v rows  m R_IB (V_n,e - V_n,e0)
//                             w rows  m [r_n]x V_n,e + J_n Phi_theta - (same at zero deflection)
//                             d rows  G^T (m [c]x V_n,e + J_n Phi_theta)
// (index 0: the nozzle at zero deflection). The d rows carry the coupling
// that matters: the nozzle's inertial reaction on the modes (G7's
// m_n l_n delta'' / M_i forcing) and the modes' on the nozzle. The modal
// block is kept at I: the change of the nozzle's share of the modal mass
// with the deflection, m_n (c - c0) and (J_n - J_n0) times Phi_theta^2, is of
// second order (below 1e-3 of the modal mass at 5.7 deg with the lift-off
// data) and is neglected, as are the velocity terms that are products of
// elastic rates with rigid or nozzle rates (they vanish at a trim point and
// do not enter the linear model there). The velocity terms of the modal rows
// are the nozzle's relative ones,
//   f_e = -(m V_n,e^T a_n^rem + Phi_theta^T (J alpha_n^rem + w_n x J w_n))
//         + (the same for the locked nozzle: m V_n,e0^T w x (w x r_n0) + Phi_theta^T w x J_n0 w)
//         - 2 zeta omega eta' - omega^2 eta + Q_applied.
// Geometry of the applied loads on the nozzle is the deformed one: pivot at
// P + Phi_u(P) eta, nozzle axes R_el R_BN with R_el = exp([Phi_theta(P) eta]x),
// so thrust follows the elastic slope at the pivot; a nozzle load's modal
// generalised force is V_n,e(point)^T F + Phi_theta^T tau. The inertia
// geometry (mass matrix, velocity terms) and the nozzle weight use the
// undeformed one (AddNozzleWeight: in a uniform field the locked vehicle's
// weight does no modal work, so only the nozzle's relative share enters).
// Loads on the LV body reach the modes through AddModalForce (the caller
// knows the station shapes).
//
// Solving M u' = f, two ways (MassMatrixFormulation):
//   kDense  assemble the (8 + n)^2 matrix and factor it (Cholesky), O(n^3);
//   kSchur  eliminate the identity block: (M_rr - M_re M_er) u_r' = f_r - M_re f_e,
//           eta'' = f_e - M_er u_r', O(n) (an 8 x 8 factorisation).
// With n = 0 kSchur is the rigid 8 x 8 LDLT bit for bit.
// Positive definiteness needs the nozzle rows' Schur complement, about
// J_pivot - sum_k (m l_n d_k(P) - J_pivot g_k(P))^2 for a pitch axis, to stay
// positive: true for modal data of a structure that carries the locked
// nozzle's inertia (the modes' completeness bounds the sum), not for
// arbitrary shapes with large slopes at the pivot (Solve throws).

#include <Eigen/Dense>

namespace lvlin {

/// How Kane's bordered mass matrix is solved (see the header comment).
enum class MassMatrixFormulation { kSchur, kDense };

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

/// Bending modes at one instant, as Kane's equations need them (n modes,
/// mass-normalised; shapes at the pivot in the convention of
/// models/bending_modes.h).
struct LvModalState {
  Eigen::Matrix<double, 3, Eigen::Dynamic> pivot_displacement;  ///< Phi_u(P), 3 x n (1/sqrt(kg))
  Eigen::Matrix<double, 3, Eigen::Dynamic> pivot_rotation;      ///< Phi_theta(P), 3 x n (rad/(sqrt(kg) m))
  Eigen::VectorXd omega;     ///< natural frequencies (rad/s), n
  Eigen::VectorXd zeta;      ///< damping ratios, n
  Eigen::VectorXd eta;       ///< modal coordinates (sqrt(kg) m), n
  Eigen::VectorXd eta_rate;  ///< (sqrt(kg) m/s), n
  int size() const { return static_cast<int>(eta.size()); }
};

/// Time derivative of the generalised speeds.
struct LvNozzleAcceleration {
  Eigen::Vector3d velocity_dot_I = Eigen::Vector3d::Zero();  ///< dv/dt of the body origin, I (m/s^2)
  Eigen::Vector3d omega_dot = Eigen::Vector3d::Zero();       ///< B (rad/s^2)
  Eigen::Vector2d delta_ddot = Eigen::Vector2d::Zero();      ///< (rad/s^2)
  Eigen::VectorXd eta_ddot;                                  ///< modal accelerations, n (empty: rigid)
};

/// Force and torque the LV exerts on the nozzle at the pivot (B axes).
struct HingeReaction {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< (N)
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  ///< about the pivot (N m)
};

/// Kane's equations of one configuration: construct, add the applied loads,
/// then Solve(). A value type holding its own scratch; cheap to build (no
/// allocation for the rigid vehicle, O(n) with n modes).
class LvNozzleKane {
 public:
  using Matrix38 = Eigen::Matrix<double, 3, 8>;
  using Matrix8 = Eigen::Matrix<double, 8, 8>;
  using Vector8 = Eigen::Matrix<double, 8, 1>;

  /// `modes` null or empty: the rigid vehicle (8 generalised speeds).
  LvNozzleKane(const LvNozzleMassProperties& mass, const LvNozzleMotion& motion,
               const LvModalState* modes = nullptr);

  /// Number of bending modes n.
  int num_modes() const { return n_; }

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
  /// Body point of the nozzle CG (m), undeformed geometry.
  const Eigen::Vector3d& nozzle_cg() const { return r_n_; }
  /// Deformed geometry of the applied loads: pivot body point P + Phi_u(P)
  /// eta, nozzle axes R_el R_BN, and R_el (equal to P, R_BN, I when rigid).
  const Eigen::Vector3d& pivot_deformed() const { return pivot_app_; }
  const Eigen::Matrix3d& R_BN_deformed() const { return R_BN_app_; }
  const Eigen::Matrix3d& R_elastic_pivot() const { return R_el_; }

  /// A force (B axes, N) at a body point of the LV (rigid coordinates only;
  /// pass the deformed point, and its modal part through AddModalForce).
  void AddForceOnLv(const Eigen::Vector3d& body_point, const Eigen::Vector3d& force);
  /// A force (B axes, N) at a nozzle point p_N (N axes from the pivot),
  /// deformed geometry; its modal force V_n,e(p)^T F is included.
  void AddForceOnNozzle(const Eigen::Vector3d& p_N, const Eigen::Vector3d& force);
  /// A force (B axes, N) on the nozzle at the pivot: the thrust. As
  /// AddForceOnNozzle(0, F), except that the pivot's elastic displacement u_P
  /// enters the moment to first order, u_P x (F . x_B) x_B: its product with
  /// the force's lateral components (elastic slope, nozzle deflection), of
  /// second order, is dropped, so a deflected nozzle on a bent vehicle makes
  /// no roll torque (which two pistons could not trim). Equal to
  /// AddForceOnNozzle(0, F) when rigid.
  void AddForceAtPivot(const Eigen::Vector3d& force);
  /// The nozzle's weight (B axes, N) at its CG: undeformed geometry, modal
  /// force (V_n,e - V_n,e0)^T F (the nozzle's share relative to the locked
  /// vehicle). Equal to AddForceOnNozzle at the CG when rigid.
  void AddNozzleWeight(const Eigen::Vector3d& force);
  /// A generalised force on the modal coordinates (n, N m per unit eta...):
  /// loads on the LV body at stations, aerodynamic slices.
  void AddModalForce(const Eigen::VectorXd& q);
  /// A pure torque (B axes, N m) on the LV / on the nozzle. The LV version
  /// acts on the rigid coordinates only (modal part: AddModalForce).
  void AddTorqueOnLv(const Eigen::Vector3d& torque);
  void AddTorqueOnNozzle(const Eigen::Vector3d& torque);
  /// Generalised joint torques on (pitch, yaw) (N m): pivot spring/damper;
  /// equal and opposite on the two bodies by construction.
  void AddJointTorque(const Eigen::Vector2d& tau);

  /// Rigid block M_rr (8 x 8) and its right-hand side f_r (8) of M u' = f.
  const Matrix8& mass_matrix() const { return M_; }
  Vector8 RightHandSide() const { return f_; }
  /// Coupling block M_re (8 x n) and the modal right-hand side f_e (n).
  const Eigen::Matrix<double, 8, Eigen::Dynamic>& coupling_matrix() const { return M_re_; }
  const Eigen::VectorXd& modal_right_hand_side() const { return f_e_; }
  /// The whole bordered mass matrix ((8 + n)^2) and right-hand side (8 + n).
  Eigen::MatrixXd FullMassMatrix() const;
  Eigen::VectorXd FullRightHandSide() const;

  /// u' from M u' = f. Throws std::runtime_error if M is not positive
  /// definite (e.g. a nozzle with no inertia about a gimbal axis).
  LvNozzleAcceleration Solve(MassMatrixFormulation formulation = MassMatrixFormulation::kSchur) const;
  /// The LV's (and the modes') accelerations for a prescribed nozzle motion
  /// (angles and rates from the motion, angular accelerations `delta_ddot`):
  /// the Kane equations without the nozzle rows, the nozzle terms moved to
  /// the right-hand side (Schur complement of the modal block). Works for a
  /// massless nozzle; with delta_ddot = 0 and delta_rate = 0 it is the
  /// clamped nozzle. The result carries delta_ddot.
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
  // Bending modes (n_ = 0: rigid; the matrices are then empty).
  int n_ = 0;
  Eigen::Matrix<double, 3, Eigen::Dynamic> phi_u_, phi_t_, V_e_, V_e0_;
  Eigen::Matrix<double, 8, Eigen::Dynamic> M_re_;
  Eigen::VectorXd f_e_;
  // Deformed geometry of the applied loads.
  Eigen::Vector3d pivot_app_;
  Eigen::Matrix3d R_BN_app_, R_el_;
  Eigen::Matrix<double, 3, 2> G_app_;
  // Applied loads on the nozzle (for the reaction): force sum (B) and moment
  // about the pivot (B); on the LV: force sum and moment about its CG.
  Eigen::Vector3d nozzle_force_, nozzle_moment_pivot_, lv_force_, lv_moment_;
};

}  // namespace lvlin
