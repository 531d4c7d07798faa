#pragma once
// Coupled equations of motion of the launch-vehicle body (LV) and its K
// gimballed nozzles, by Kane's method.
//
// K + 1 rigid bodies: the LV body B and the nozzles N_1..N_K, each joined to
// B at its own pivot P_k (a body point, on or off the vehicle axis) by a
// Cardan joint with R_BN_k = Ry(delta_p,k) Rz(delta_y,k)
// (models/vehicle_params.h). Generalised speeds (6 + 2K):
//   u = [ v (3)  : inertial velocity of the body origin O (station 0), I axes
//         w (3)  : LV angular velocity, B axes
//         d_1' (2) ... d_K' (2) : nozzle k's pitch and yaw rates (rad/s) ]
// The formulas below are written for one nozzle (index k dropped): a nozzle's
// partial velocities are zero in the columns of every other nozzle, so the
// rigid mass matrix is an arrow: a dense 6 x 6 LV block, the 6 x 2 borders
// of each nozzle and a 2 x 2 block per nozzle, and no nozzle-nozzle terms.
// The nozzles couple with each other only through the LV's rigid motion and
// (with modes) through the elastic motion of their pivots, both of which come
// out of the one coupled solution: each nozzle's inertial reaction ("tail
// wags dog") acts on the LV, on the modes and through them on the others.
// Dimensions "8" below read 6 + 2K for the whole vehicle.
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
// With K nozzles every nozzle adds its own terms to the v and w rows of M_re
// and f_e, with the shapes at its own pivot P_k (LvModalState holds one pair
// of pivot shapes per nozzle), and owns the d_k rows.
//
// Solving M u' = f (r = 6 + 2K rigid speeds), two ways (MassMatrixFormulation):
//   kDense  assemble the (r + n)^2 matrix and factor it (Cholesky), O((r + n)^3);
//   kSchur  eliminate the identity block: (M_rr - M_re M_er) u_r' = f_r - M_re f_e,
//           eta'' = f_e - M_er u_r', then an r x r LDLT.
// Operation count of kSchur: assembling M_rr, f_r, M_re and f_e is O(n K)
// (each nozzle touches its own 8 columns of u and the n modes); the Gram
// block M_re M_er is O(n r^2) = O(n K^2): through the modes every nozzle
// couples with every other, so its 2K x 2K nozzle-nozzle part is dense; the
// r x r factorisation is O(K^3) with no n, and eta'' = f_e - M_er u_r' is
// O(n K). So the cost is linear in the modes at fixed K and quadratic in K
// at fixed n for large n (tests/bench/bench_nozzles.cpp measures it).
// With K = 1 the rigid block is factored as a fixed 8 x 8 (the single-nozzle
// vehicle's arithmetic); with n = 0 kSchur is the rigid r x r LDLT.
// Positive definiteness needs the nozzle rows' Schur complement, about
// J_pivot - sum_k (m l_n d_k(P) - J_pivot g_k(P))^2 for a pitch axis, to stay
// positive: true for modal data of a structure that carries the locked
// nozzle's inertia (the modes' completeness bounds the sum), not for
// arbitrary shapes with large slopes at the pivot (Solve throws).

#include <Eigen/Dense>
#include <vector>

namespace lvlin {

/// How Kane's bordered mass matrix is solved (see the header comment).
enum class MassMatrixFormulation { kSchur, kDense };

/// Frozen-time mass properties of one nozzle body.
struct NozzleMassProperties {
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();  ///< body point of the pivot (m)
  double mass = 0;                                  ///< (kg)
  double cg_offset = 0;                             ///< pivot to nozzle CG, aft along x_N (m)
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the nozzle CG, N axes (kg m^2)
};

/// Frozen-time mass properties of the LV body and its K >= 1 nozzles.
struct LvNozzleMassProperties {
  double lv_mass = 0;                                     ///< LV body without the nozzles (kg)
  Eigen::Vector3d lv_cg = Eigen::Vector3d::Zero();        ///< body point of the LV CG (m)
  Eigen::Matrix3d lv_inertia = Eigen::Matrix3d::Zero();   ///< about lv_cg, B axes (kg m^2)
  std::vector<NozzleMassProperties> nozzles;              ///< K entries, in state order
};

/// Configuration and generalised speeds of the K + 1 bodies.
struct LvNozzleMotion {
  Eigen::Matrix3d R_IB = Eigen::Matrix3d::Identity();  ///< body to inertial
  Eigen::Vector3d velocity_I = Eigen::Vector3d::Zero(); ///< v of the body origin (m/s)
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();      ///< LV body rate, B axes (rad/s)
  /// Nozzle angles (pitch_1, yaw_1, ..., pitch_K, yaw_K) (rad), 2K; empty: all zero.
  Eigen::VectorXd delta;
  /// Their rates (rad/s), 2K; empty: all zero.
  Eigen::VectorXd delta_rate;
};

/// Bending modes at one instant, as Kane's equations need them (n modes,
/// mass-normalised; shapes at each nozzle's pivot in the convention of
/// models/bending_modes.h).
struct LvModalState {
  /// Phi_u(P_k), one 3 x n matrix per nozzle (1/sqrt(kg)).
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> pivot_displacement;
  /// Phi_theta(P_k), one 3 x n matrix per nozzle (rad/(sqrt(kg) m)).
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> pivot_rotation;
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
  Eigen::VectorXd delta_ddot;  ///< nozzle angular accelerations, 2K (rad/s^2), as LvNozzleMotion::delta
  Eigen::VectorXd eta_ddot;    ///< modal accelerations, n (empty: rigid)
  /// Pitch and yaw accelerations of nozzle k.
  Eigen::Vector2d nozzle_ddot(int k) const { return delta_ddot.segment<2>(2 * k); }
};

/// Force and torque the LV exerts on a nozzle at its pivot (B axes).
struct HingeReaction {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< (N)
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  ///< about the pivot (N m)
};

/// Kane's equations of one configuration: construct, add the applied loads,
/// then Solve(). A value type holding its own scratch. Every nozzle argument
/// `k` (0-based, the order of LvNozzleMassProperties::nozzles) defaults to
/// the first nozzle, so a single-nozzle vehicle reads as before.
class LvNozzleKane {
 public:
  using Matrix38 = Eigen::Matrix<double, 3, 8>;
  using Matrix8 = Eigen::Matrix<double, 8, 8>;
  using Vector8 = Eigen::Matrix<double, 8, 1>;

  /// `modes` null or empty: the rigid vehicle (6 + 2K generalised speeds).
  /// Throws std::invalid_argument for no nozzle or mis-sized angles/shapes.
  LvNozzleKane(const LvNozzleMassProperties& mass, const LvNozzleMotion& motion,
               const LvModalState* modes = nullptr);

  /// Number of nozzles K, of bending modes n, of rigid speeds 6 + 2K.
  int num_nozzles() const { return K_; }
  int num_modes() const { return n_; }
  int num_rigid() const { return r_; }

  /// R_BN of nozzle k's current angles.
  const Eigen::Matrix3d& R_BN(int k = 0) const { return nz_[k].R_BN; }
  /// Angular velocity of nozzle k relative to the LV, B axes (rad/s).
  const Eigen::Vector3d& omega_rel(int k = 0) const { return nz_[k].omega_rel; }
  /// G (3 x 2): nozzle-relative angular velocity per nozzle angle rate.
  const Eigen::Matrix<double, 3, 2>& G(int k = 0) const { return nz_[k].G; }
  /// Body point of a point of nozzle k given in N axes from its pivot (m).
  Eigen::Vector3d NozzlePointInBody(const Eigen::Vector3d& p_N, int k = 0) const;
  /// Velocity relative to the LV body of that nozzle point, B axes (m/s).
  Eigen::Vector3d NozzlePointRelativeVelocity(const Eigen::Vector3d& p_N, int k = 0) const;
  /// Body point of nozzle k's CG (m), undeformed geometry.
  const Eigen::Vector3d& nozzle_cg(int k = 0) const { return nz_[k].r_n; }
  /// Deformed geometry of the applied loads: pivot body point P + Phi_u(P)
  /// eta, nozzle axes R_el R_BN, and R_el (equal to P, R_BN, I when rigid).
  const Eigen::Vector3d& pivot_deformed(int k = 0) const { return nz_[k].pivot_app; }
  const Eigen::Matrix3d& R_BN_deformed(int k = 0) const { return nz_[k].R_BN_app; }
  const Eigen::Matrix3d& R_elastic_pivot(int k = 0) const { return nz_[k].R_el; }

  /// A force (B axes, N) at a body point of the LV (rigid coordinates only;
  /// pass the deformed point, and its modal part through AddModalForce).
  void AddForceOnLv(const Eigen::Vector3d& body_point, const Eigen::Vector3d& force);
  /// A force (B axes, N) at a point p_N of nozzle k (N axes from its pivot),
  /// deformed geometry; its modal force V_n,e(p)^T F is included.
  void AddForceOnNozzle(const Eigen::Vector3d& p_N, const Eigen::Vector3d& force, int k = 0);
  /// A force (B axes, N) on nozzle k at its pivot: the thrust. As
  /// AddForceOnNozzle(0, F), except that the pivot's elastic displacement u_P
  /// enters the moment to first order, u_P x (F . x_B) x_B: its product with
  /// the force's lateral components (elastic slope, nozzle deflection), of
  /// second order, is dropped, so a deflected nozzle on a bent vehicle makes
  /// no roll torque (which two pistons could not trim). Equal to
  /// AddForceOnNozzle(0, F) when rigid.
  void AddForceAtPivot(const Eigen::Vector3d& force, int k = 0);
  /// Nozzle k's weight (B axes, N) at its CG: undeformed geometry, modal
  /// force (V_n,e - V_n,e0)^T F (the nozzle's share relative to the locked
  /// vehicle). Equal to AddForceOnNozzle at the CG when rigid.
  void AddNozzleWeight(const Eigen::Vector3d& force, int k = 0);
  /// A generalised force on the modal coordinates (n, N m per unit eta...):
  /// loads on the LV body at stations, aerodynamic slices.
  void AddModalForce(const Eigen::VectorXd& q);
  /// A pure torque (B axes, N m) on the LV / on nozzle k. The LV version
  /// acts on the rigid coordinates only (modal part: AddModalForce).
  void AddTorqueOnLv(const Eigen::Vector3d& torque);
  void AddTorqueOnNozzle(const Eigen::Vector3d& torque, int k = 0);
  /// Generalised joint torques on nozzle k's (pitch, yaw) (N m): pivot
  /// spring/damper; equal and opposite on the two bodies by construction.
  void AddJointTorque(const Eigen::Vector2d& tau, int k = 0);

  /// Rigid block M_rr (r x r) and its right-hand side f_r (r) of M u' = f.
  const Eigen::MatrixXd& mass_matrix() const { return M_; }
  const Eigen::VectorXd& RightHandSide() const { return f_; }
  /// Coupling block M_re (r x n) and the modal right-hand side f_e (n).
  const Eigen::MatrixXd& coupling_matrix() const { return M_re_; }
  const Eigen::VectorXd& modal_right_hand_side() const { return f_e_; }
  /// The whole bordered mass matrix ((r + n)^2) and right-hand side (r + n).
  Eigen::MatrixXd FullMassMatrix() const;
  Eigen::VectorXd FullRightHandSide() const;

  /// u' from M u' = f. Throws std::runtime_error if M is not positive
  /// definite (e.g. a nozzle with no inertia about a gimbal axis).
  LvNozzleAcceleration Solve(MassMatrixFormulation formulation = MassMatrixFormulation::kSchur) const;
  /// The LV's (and the modes') accelerations for prescribed motions of all
  /// nozzles (angles and rates from the motion, angular accelerations
  /// `delta_ddot`, 2K): the Kane equations without the nozzle rows, the
  /// nozzle terms moved to the right-hand side (Schur complement of the
  /// modal block). Works for massless nozzles; with delta_ddot = 0 and
  /// delta_rate = 0 it is the clamped vehicle. The result carries delta_ddot.
  LvNozzleAcceleration SolvePrescribedNozzle(const Eigen::VectorXd& delta_ddot) const;

  /// Newton-Euler on nozzle k for accelerations `acc`: its pivot reaction.
  HingeReaction Reaction(const LvNozzleAcceleration& acc, int k = 0) const;
  /// Inertial acceleration (B axes) of the LV CG / nozzle k's CG for `acc`.
  Eigen::Vector3d LvCgAcceleration(const LvNozzleAcceleration& acc) const;
  Eigen::Vector3d NozzleCgAcceleration(const LvNozzleAcceleration& acc, int k = 0) const;
  /// Sum of the applied forces (B) and of their moments about the LV CG
  /// (B, N m) on the LV body (for the LV-side balance check in tests).
  const Eigen::Vector3d& lv_applied_force() const { return lv_force_; }
  const Eigen::Vector3d& lv_applied_moment_about_cg() const { return lv_moment_; }
  /// Sum of the applied forces (B) on nozzle k and of their moments about
  /// its pivot (B, N m).
  const Eigen::Vector3d& nozzle_applied_force(int k = 0) const { return nz_[k].force; }
  const Eigen::Vector3d& nozzle_applied_moment_about_pivot(int k = 0) const { return nz_[k].moment_pivot; }

 private:
  // One nozzle's kinematics, partial velocities (compact: the columns
  // [v, w, d_k] of u) and applied-load sums.
  struct Nozzle {
    Eigen::Matrix3d R_BN, J_B;
    Eigen::Matrix<double, 3, 2> G;
    Eigen::Vector3d omega_rel, c, r_n, omega_n, Gdot_ddelta;
    Matrix38 V, W;
    Eigen::Vector3d a_rem, alpha_rem;
    Eigen::Matrix<double, 3, Eigen::Dynamic> phi_u, phi_t, V_e, V_e0;
    Eigen::Vector3d pivot_app;
    Eigen::Matrix3d R_BN_app, R_el;
    Eigen::Matrix<double, 3, 2> G_app;
    Eigen::Vector3d force, moment_pivot;
  };
  // The constructor's steps, in its order (lv_nozzle_dynamics.cpp).
  // The LV body's partial velocity V_b_ and remainder a_b_rem_; M_, f_ zeroed.
  void SetUpLvBody();
  // W_b = [0, 1, 0] (3 x 8): the LV body's partial angular velocities.
  static Matrix38 LvAngularPartials();
  // Nozzle k's R_BN, G, relative rates, CG, inertia in B, partial velocities
  // V, W and remainders a_rem, alpha_rem; no loads, undeformed load geometry.
  void SetUpNozzleKinematics(int k);
  // Adds nozzle k's m V^T V + W^T J W into M_ and its velocity terms into f_
  // (for k = 0 with the LV body's in the same expression).
  void AddRigidInertia(int k);
  // With modes: nozzle k's deformed load geometry, V_e, V_e0 and its share
  // of M_re_ and f_e_ (throws for shapes with the wrong number of modes).
  void AddModalCoupling(int k, const LvModalState& md);
  // f_e_ -= 2 zeta omega eta' + omega^2 eta.
  void AddModalDampingAndStiffness(const LvModalState& md);
  // u' restricted to the columns [v, w, d_k] of nozzle k.
  Vector8 CompactUDot(const LvNozzleAcceleration& acc, int k) const;
  // Adds an 8 x 8 compact block of nozzle k into M_ (rows and columns [v, w, d_k]).
  void ScatterAddMass(const Matrix8& block, int k);
  // Adds an 8-vector of nozzle k into f_ (entries [v, w, d_k]).
  void ScatterAddRhs(const Vector8& f, int k);
  int d(int k) const { return 6 + 2 * k; }  // first index of d_k in u

  LvNozzleMassProperties mass_;
  LvNozzleMotion motion_;
  int K_ = 0, r_ = 0;
  std::vector<Nozzle> nz_;
  Matrix38 V_b_;  // LV CG partial velocity over [v, w, d_1] (zero d columns)
  Eigen::Vector3d a_b_rem_;
  Eigen::MatrixXd M_;
  Eigen::VectorXd f_;
  // Bending modes (n_ = 0: rigid; the matrices are then empty).
  int n_ = 0;
  Eigen::MatrixXd M_re_;
  Eigen::VectorXd f_e_;
  // Applied loads on the LV: force sum and moment about its CG.
  Eigen::Vector3d lv_force_, lv_moment_;
};

}  // namespace lvlin
