#include "models/lv_nozzle_dynamics.h"

#include <stdexcept>

#include "models/rotation.h"

namespace lvlin {

LvNozzleKane::LvNozzleKane(const LvNozzleMassProperties& mass, const LvNozzleMotion& motion)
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
  const Eigen::Vector3d c = R_BN_ * p_N;
  const Eigen::Vector3d r = mass_.pivot + c;
  f_.head<3>() += motion_.R_IB * force;
  f_.segment<3>(3) += r.cross(force);
  f_.tail<2>() += G_.transpose() * c.cross(force);
  nozzle_force_ += force;
  nozzle_moment_pivot_ += c.cross(force);
}

void LvNozzleKane::AddTorqueOnLv(const Eigen::Vector3d& torque) {
  f_.segment<3>(3) += torque;
  lv_moment_ += torque;
}

void LvNozzleKane::AddTorqueOnNozzle(const Eigen::Vector3d& torque) {
  f_.segment<3>(3) += torque;
  f_.tail<2>() += G_.transpose() * torque;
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

LvNozzleAcceleration LvNozzleKane::Solve() const {
  const Eigen::LDLT<Matrix8> ldlt(M_);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      !(ldlt.vectorD().minCoeff() > 1e-15 * ldlt.vectorD().maxCoeff()))
    throw std::runtime_error(
        "LV-nozzle mass matrix is not positive definite (does the nozzle have inertia about "
        "both gimbal axes?)");
  const Vector8 ud = ldlt.solve(f_);
  LvNozzleAcceleration acc;
  acc.velocity_dot_I = ud.head<3>();
  acc.omega_dot = ud.segment<3>(3);
  acc.delta_ddot = ud.tail<2>();
  return acc;
}

LvNozzleAcceleration LvNozzleKane::SolvePrescribedNozzle(const Eigen::Vector2d& delta_ddot) const {
  const Eigen::Matrix<double, 6, 6> Maa = M_.topLeftCorner<6, 6>();
  const Eigen::Matrix<double, 6, 1> rhs = f_.head<6>() - M_.topRightCorner<6, 2>() * delta_ddot;
  const Eigen::Matrix<double, 6, 1> a = Maa.ldlt().solve(rhs);
  LvNozzleAcceleration acc;
  acc.velocity_dot_I = a.head<3>();
  acc.omega_dot = a.tail<3>();
  acc.delta_ddot = delta_ddot;
  return acc;
}

Eigen::Vector3d LvNozzleKane::LvCgAcceleration(const LvNozzleAcceleration& acc) const {
  return V_b_ * UDot(acc) + a_b_rem_;
}

Eigen::Vector3d LvNozzleKane::NozzleCgAcceleration(const LvNozzleAcceleration& acc) const {
  return V_n_ * UDot(acc) + a_n_rem_;
}

HingeReaction LvNozzleKane::Reaction(const LvNozzleAcceleration& acc) const {
  const Vector8 ud = UDot(acc);
  const Eigen::Vector3d a_n = V_n_ * ud + a_n_rem_;
  const Eigen::Vector3d alpha_n = W_n_ * ud + alpha_n_rem_;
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
