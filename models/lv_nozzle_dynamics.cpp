#include "models/lv_nozzle_dynamics.h"

#include <stdexcept>
#include <string>

#include "models/rotation.h"

namespace lvlin {

LvNozzleKane::LvNozzleKane(const LvNozzleMassProperties& mass, const LvNozzleMotion& motion,
                           const LvModalState* modes)
    : mass_(mass), motion_(motion) {
  const Eigen::Matrix3d Ry = RotY(motion.delta(0));
  R_BN_ = Ry * RotZ(motion.delta(1));
  G_.col(0) = Eigen::Vector3d::UnitY();
  G_.col(1) = Ry * Eigen::Vector3d::UnitZ();
  omega_rel_ = G_ * motion.delta_rate;
  Gdot_ddelta_ = motion.delta_rate(0) * motion.delta_rate(1) * Eigen::Vector3d::UnitY().cross(G_.col(1));
  c_ = R_BN_ * Eigen::Vector3d(-mass.nozzle_cg_offset, 0, 0);
  r_n_ = mass.pivot + c_;
  J_n_B_ = R_BN_ * mass.nozzle_inertia * R_BN_.transpose();
  const Eigen::Vector3d& w = motion.omega;
  omega_n_ = w + omega_rel_;

  const Eigen::Matrix3d Rt = motion.R_IB.transpose();
  V_b_.setZero();
  V_b_.leftCols<3>() = Rt;
  V_b_.middleCols<3>(3) = -Skew(mass.lv_cg);
  W_b_.setZero();
  W_b_.middleCols<3>(3).setIdentity();
  V_n_.setZero();
  V_n_.leftCols<3>() = Rt;
  V_n_.middleCols<3>(3) = -Skew(r_n_);
  V_n_.rightCols<2>() = -Skew(c_) * G_;
  W_n_ = W_b_;
  W_n_.rightCols<2>() = G_;

  a_b_rem_ = w.cross(w.cross(mass.lv_cg));
  a_n_rem_ = w.cross(w.cross(r_n_)) + 2.0 * w.cross(omega_rel_.cross(c_)) +
             omega_rel_.cross(omega_rel_.cross(c_)) + Gdot_ddelta_.cross(c_);
  alpha_n_rem_ = Gdot_ddelta_ + w.cross(omega_rel_);

  const Eigen::Matrix3d& J_b = mass.lv_inertia;
  M_ = mass.lv_mass * V_b_.transpose() * V_b_ + W_b_.transpose() * J_b * W_b_ +
       mass.nozzle_mass * V_n_.transpose() * V_n_ + W_n_.transpose() * J_n_B_ * W_n_;
  f_ = -(mass.lv_mass * V_b_.transpose() * a_b_rem_ + W_b_.transpose() * (w.cross(J_b * w)) +
         mass.nozzle_mass * V_n_.transpose() * a_n_rem_ +
         W_n_.transpose() * (J_n_B_ * alpha_n_rem_ + omega_n_.cross(J_n_B_ * omega_n_)));
  nozzle_force_.setZero();
  nozzle_moment_pivot_.setZero();
  lv_force_.setZero();
  lv_moment_.setZero();

  pivot_app_ = mass.pivot;
  R_BN_app_ = R_BN_;
  R_el_.setIdentity();
  G_app_ = G_;
  n_ = modes ? modes->size() : 0;
  if (n_ == 0) return;

  // --- Bending modes (header: "Bending modes") ---
  const LvModalState& md = *modes;
  phi_u_ = md.pivot_displacement;
  phi_t_ = md.pivot_rotation;
  const Eigen::Vector3d theta_p = phi_t_ * md.eta;
  pivot_app_ = mass.pivot + phi_u_ * md.eta;
  R_el_ = QuaternionExp(theta_p).toRotationMatrix();
  R_BN_app_ = R_el_ * R_BN_;
  G_app_ = R_el_ * G_;

  const double m = mass.nozzle_mass;
  const Eigen::Vector3d c0(-mass.nozzle_cg_offset, 0, 0);
  const Eigen::Vector3d r_n0 = mass.pivot + c0;
  const Eigen::Matrix3d& J0 = mass.nozzle_inertia;  // N = B at zero deflection
  V_e_ = phi_u_ - Skew(c_) * phi_t_;
  V_e0_ = phi_u_ - Skew(c0) * phi_t_;
  const Eigen::Matrix<double, 3, Eigen::Dynamic> J_phi = J_n_B_ * phi_t_;
  const Eigen::Matrix<double, 3, Eigen::Dynamic> mcV = m * Skew(c_) * V_e_ + J_phi;
  M_re_.resize(8, n_);
  M_re_.topRows<3>() = (m * motion.R_IB) * (V_e_ - V_e0_);
  M_re_.middleRows<3>(3) = m * Skew(r_n_) * V_e_ + J_phi - (m * Skew(r_n0) * V_e0_ + J0 * phi_t_);
  M_re_.bottomRows<2>() = G_.transpose() * mcV;

  const Eigen::Vector3d inertial_n = J_n_B_ * alpha_n_rem_ + omega_n_.cross(J_n_B_ * omega_n_);
  const Eigen::Vector3d a_n0_rem = w.cross(w.cross(r_n0));
  const Eigen::Vector3d inertial_n0 = w.cross(J0 * w);
  f_e_ = -(V_e_.transpose() * (m * a_n_rem_) + phi_t_.transpose() * inertial_n) +
         (V_e0_.transpose() * (m * a_n0_rem) + phi_t_.transpose() * inertial_n0);
  f_e_ -= (2.0 * md.zeta.cwiseProduct(md.omega)).cwiseProduct(md.eta_rate) +
          md.omega.cwiseAbs2().cwiseProduct(md.eta);
}

Eigen::Vector3d LvNozzleKane::NozzlePointInBody(const Eigen::Vector3d& p_N) const {
  return mass_.pivot + R_BN_ * p_N;
}

Eigen::Vector3d LvNozzleKane::NozzlePointRelativeVelocity(const Eigen::Vector3d& p_N) const {
  return omega_rel_.cross(R_BN_ * p_N);
}

void LvNozzleKane::AddForceOnLv(const Eigen::Vector3d& body_point, const Eigen::Vector3d& force) {
  // Partial velocity of a body point: [R^T, -[r]x, 0]; V^T F = [R F, r x F, 0].
  f_.head<3>() += motion_.R_IB * force;
  f_.segment<3>(3) += body_point.cross(force);
  lv_force_ += force;
  lv_moment_ += (body_point - mass_.lv_cg).cross(force);
}

void LvNozzleKane::AddForceOnNozzle(const Eigen::Vector3d& p_N, const Eigen::Vector3d& force) {
  const Eigen::Vector3d c = R_BN_app_ * p_N;
  const Eigen::Vector3d r = pivot_app_ + c;
  const Eigen::Vector3d moment = c.cross(force);
  f_.head<3>() += motion_.R_IB * force;
  f_.segment<3>(3) += r.cross(force);
  f_.tail<2>() += G_app_.transpose() * moment;
  if (n_ > 0) f_e_ += phi_u_.transpose() * force + phi_t_.transpose() * moment;
  nozzle_force_ += force;
  nozzle_moment_pivot_ += moment;
}

void LvNozzleKane::AddForceAtPivot(const Eigen::Vector3d& force) {
  if (n_ == 0) {
    AddForceOnNozzle(Eigen::Vector3d::Zero(), force);
    return;
  }
  f_.head<3>() += motion_.R_IB * force;
  f_.segment<3>(3) += mass_.pivot.cross(force) + (pivot_app_ - mass_.pivot).cross(Eigen::Vector3d(force.x(), 0, 0));
  f_e_ += phi_u_.transpose() * force;
  nozzle_force_ += force;
}

void LvNozzleKane::AddNozzleWeight(const Eigen::Vector3d& force) {
  f_.head<3>() += motion_.R_IB * force;
  f_.segment<3>(3) += r_n_.cross(force);
  f_.tail<2>() += G_.transpose() * c_.cross(force);
  if (n_ > 0) f_e_ += (V_e_ - V_e0_).transpose() * force;
  nozzle_force_ += force;
  nozzle_moment_pivot_ += c_.cross(force);
}

void LvNozzleKane::AddModalForce(const Eigen::VectorXd& q) {
  if (q.size() != n_)
    throw std::logic_error("LvNozzleKane::AddModalForce: " + std::to_string(q.size()) + " entries for " +
                           std::to_string(n_) + " modes");
  if (n_ > 0) f_e_ += q;
}

void LvNozzleKane::AddTorqueOnLv(const Eigen::Vector3d& torque) {
  f_.segment<3>(3) += torque;
  lv_moment_ += torque;
}

void LvNozzleKane::AddTorqueOnNozzle(const Eigen::Vector3d& torque) {
  f_.segment<3>(3) += torque;
  f_.tail<2>() += G_app_.transpose() * torque;
  if (n_ > 0) f_e_ += phi_t_.transpose() * torque;
  nozzle_moment_pivot_ += torque;
}

void LvNozzleKane::AddJointTorque(const Eigen::Vector2d& tau) { f_.tail<2>() += tau; }

LvNozzleKane::Vector8 LvNozzleKane::Stack(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                          const Eigen::Vector2d& c) {
  Vector8 u;
  u << a, b, c;
  return u;
}

LvNozzleKane::Vector8 LvNozzleKane::UDot(const LvNozzleAcceleration& acc) const {
  return Stack(acc.velocity_dot_I, acc.omega_dot, acc.delta_ddot);
}

namespace {

[[noreturn]] void NotPositiveDefinite() {
  throw std::runtime_error(
      "LV-nozzle mass matrix is not positive definite (does the nozzle have inertia about "
      "both gimbal axes?)");
}

template <typename Ldlt>
void CheckLdlt(const Ldlt& ldlt) {
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      !(ldlt.vectorD().minCoeff() > 1e-15 * ldlt.vectorD().maxCoeff()))
    NotPositiveDefinite();
}

}  // namespace

Eigen::MatrixXd LvNozzleKane::FullMassMatrix() const {
  Eigen::MatrixXd m(8 + n_, 8 + n_);
  m.topLeftCorner<8, 8>() = M_;
  if (n_ > 0) {
    m.topRightCorner(8, n_) = M_re_;
    m.bottomLeftCorner(n_, 8) = M_re_.transpose();
    m.bottomRightCorner(n_, n_).setIdentity();
  }
  return m;
}

Eigen::VectorXd LvNozzleKane::FullRightHandSide() const {
  Eigen::VectorXd f(8 + n_);
  f.head<8>() = f_;
  if (n_ > 0) f.tail(n_) = f_e_;
  return f;
}

LvNozzleAcceleration LvNozzleKane::Solve(MassMatrixFormulation formulation) const {
  Vector8 ud;
  LvNozzleAcceleration acc;
  if (n_ == 0) {
    const Eigen::LDLT<Matrix8> ldlt(M_);
    CheckLdlt(ldlt);
    ud = ldlt.solve(f_);
  } else if (formulation == MassMatrixFormulation::kSchur) {
    // Schur complement of the identity modal block, O(n).
    const Matrix8 S = M_ - M_re_ * M_re_.transpose();
    const Eigen::LDLT<Matrix8> ldlt(S);
    CheckLdlt(ldlt);
    ud = ldlt.solve(f_ - M_re_ * f_e_);
    acc.eta_ddot = f_e_ - M_re_.transpose() * ud;
  } else {
    // Whole bordered matrix, Cholesky, O(n^3).
    const Eigen::LLT<Eigen::MatrixXd> llt(FullMassMatrix());
    if (llt.info() != Eigen::Success) NotPositiveDefinite();
    const Eigen::VectorXd u = llt.solve(FullRightHandSide());
    ud = u.head<8>();
    acc.eta_ddot = u.tail(n_);
  }
  acc.velocity_dot_I = ud.head<3>();
  acc.omega_dot = ud.segment<3>(3);
  acc.delta_ddot = ud.tail<2>();
  return acc;
}

LvNozzleAcceleration LvNozzleKane::SolvePrescribedNozzle(const Eigen::Vector2d& delta_ddot) const {
  const Eigen::Matrix<double, 6, 6> Maa = M_.topLeftCorner<6, 6>();
  Eigen::Matrix<double, 6, 1> rhs = f_.head<6>() - M_.topRightCorner<6, 2>() * delta_ddot;
  LvNozzleAcceleration acc;
  if (n_ == 0) {
    const Eigen::Matrix<double, 6, 1> a = Maa.ldlt().solve(rhs);
    acc.velocity_dot_I = a.head<3>();
    acc.omega_dot = a.tail<3>();
    acc.delta_ddot = delta_ddot;
    return acc;
  }
  const auto B = M_re_.topRows<6>();
  const Eigen::VectorXd g = f_e_ - M_re_.bottomRows<2>().transpose() * delta_ddot;
  const Eigen::Matrix<double, 6, 6> S = Maa - B * B.transpose();
  rhs -= B * g;
  const Eigen::Matrix<double, 6, 1> a = S.ldlt().solve(rhs);
  acc.velocity_dot_I = a.head<3>();
  acc.omega_dot = a.tail<3>();
  acc.delta_ddot = delta_ddot;
  acc.eta_ddot = g - B.transpose() * a;
  return acc;
}

Eigen::Vector3d LvNozzleKane::LvCgAcceleration(const LvNozzleAcceleration& acc) const {
  return V_b_ * UDot(acc) + a_b_rem_;
}

Eigen::Vector3d LvNozzleKane::NozzleCgAcceleration(const LvNozzleAcceleration& acc) const {
  Eigen::Vector3d a = V_n_ * UDot(acc) + a_n_rem_;
  if (n_ > 0 && acc.eta_ddot.size() == n_) a += V_e_ * acc.eta_ddot;
  return a;
}

HingeReaction LvNozzleKane::Reaction(const LvNozzleAcceleration& acc) const {
  const Vector8 ud = UDot(acc);
  Eigen::Vector3d a_n = V_n_ * ud + a_n_rem_;
  Eigen::Vector3d alpha_n = W_n_ * ud + alpha_n_rem_;
  if (n_ > 0 && acc.eta_ddot.size() == n_) {
    a_n += V_e_ * acc.eta_ddot;
    alpha_n += phi_t_ * acc.eta_ddot;
  }
  const double m = mass_.nozzle_mass;
  HingeReaction h;
  // m a = F_applied + F_h;   about the pivot:
  // J alpha + w x J w + c x m a = M_applied(P) + tau_h.
  h.force = m * a_n - nozzle_force_;
  h.torque = J_n_B_ * alpha_n + omega_n_.cross(J_n_B_ * omega_n_) + c_.cross(m * a_n) -
             nozzle_moment_pivot_;
  return h;
}

}  // namespace lvlin
