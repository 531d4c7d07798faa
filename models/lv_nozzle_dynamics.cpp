#include "models/lv_nozzle_dynamics.h"

#include <stdexcept>
#include <string>

#include "models/rotation.h"

namespace lvlin {

// The constructor checks the sizes, then runs the named steps below: the LV
// body's partial velocities, per nozzle its kinematics and partial
// velocities and its rigid inertia terms, then (with modes) per nozzle its
// modal coupling and last the modes' own damping and stiffness. The order
// of the sums into M and f is the arithmetic's, so it is kept.
LvNozzleKane::LvNozzleKane(const LvNozzleMassProperties& mass, const LvNozzleMotion& motion,
                           const LvModalState* modes)
    : mass_(mass), motion_(motion) {
  K_ = static_cast<int>(mass.nozzles.size());
  if (K_ < 1) throw std::invalid_argument("LvNozzleKane: the vehicle needs at least one nozzle");
  r_ = 6 + 2 * K_;
  if (motion_.delta.size() == 0) motion_.delta = Eigen::VectorXd::Zero(2 * K_);
  if (motion_.delta_rate.size() == 0) motion_.delta_rate = Eigen::VectorXd::Zero(2 * K_);
  if (motion_.delta.size() != 2 * K_ || motion_.delta_rate.size() != 2 * K_)
    throw std::invalid_argument("LvNozzleKane: nozzle angles and rates need 2 entries per nozzle (" +
                                std::to_string(2 * K_) + "), got " + std::to_string(motion_.delta.size()) +
                                " and " + std::to_string(motion_.delta_rate.size()));
  n_ = modes ? modes->size() : 0;
  if (n_ > 0 && (static_cast<int>(modes->pivot_displacement.size()) != K_ ||
                 static_cast<int>(modes->pivot_rotation.size()) != K_))
    throw std::invalid_argument("LvNozzleKane: one pair of pivot mode shapes per nozzle needed");

  SetUpLvBody();
  nz_.resize(static_cast<std::size_t>(K_));
  for (int k = 0; k < K_; ++k) {
    SetUpNozzleKinematics(k);
    AddRigidInertia(k);
  }
  lv_force_.setZero();
  lv_moment_.setZero();
  if (n_ == 0) return;

  // --- Bending modes (header: "Bending modes"), each nozzle on its pivot ---
  M_re_ = Eigen::MatrixXd::Zero(r_, n_);
  f_e_ = Eigen::VectorXd::Zero(n_);
  for (int k = 0; k < K_; ++k) AddModalCoupling(k, *modes);
  AddModalDampingAndStiffness(*modes);
}

// --- LV body: V_b = [R^T, -[r_b]x, 0] over [v, w, d_1]; M and f zeroed ---
void LvNozzleKane::SetUpLvBody() {
  const Eigen::Vector3d& w = motion_.omega;
  V_b_.setZero();
  V_b_.leftCols<3>() = motion_.R_IB.transpose();
  V_b_.middleCols<3>(3) = -Skew(mass_.lv_cg);
  a_b_rem_ = w.cross(w.cross(mass_.lv_cg));
  M_ = Eigen::MatrixXd::Zero(r_, r_);
  f_ = Eigen::VectorXd::Zero(r_);
}

LvNozzleKane::Matrix38 LvNozzleKane::LvAngularPartials() {
  Matrix38 W_b;
  W_b.setZero();
  W_b.middleCols<3>(3).setIdentity();
  return W_b;
}

// --- Nozzle k: kinematics and compact partial velocities over [v, w, d_k] ---
void LvNozzleKane::SetUpNozzleKinematics(int k) {
  Nozzle& z = nz_[static_cast<std::size_t>(k)];
  const NozzleMassProperties& nm = mass_.nozzles[static_cast<std::size_t>(k)];
  const Eigen::Vector3d& w = motion_.omega;
  const Eigen::Vector2d delta = motion_.delta.segment<2>(2 * k);
  const Eigen::Vector2d delta_rate = motion_.delta_rate.segment<2>(2 * k);
  const Eigen::Matrix3d Ry = RotY(delta(0));
  z.R_BN = Ry * RotZ(delta(1));
  z.G.col(0) = Eigen::Vector3d::UnitY();
  z.G.col(1) = Ry * Eigen::Vector3d::UnitZ();
  z.omega_rel = z.G * delta_rate;
  z.Gdot_ddelta = delta_rate(0) * delta_rate(1) * Eigen::Vector3d::UnitY().cross(z.G.col(1));
  z.c = z.R_BN * Eigen::Vector3d(-nm.cg_offset, 0, 0);
  z.r_n = nm.pivot + z.c;
  z.J_B = z.R_BN * nm.inertia * z.R_BN.transpose();
  z.omega_n = w + z.omega_rel;
  z.V.setZero();
  z.V.leftCols<3>() = motion_.R_IB.transpose();
  z.V.middleCols<3>(3) = -Skew(z.r_n);
  z.V.rightCols<2>() = -Skew(z.c) * z.G;
  z.W.setZero();
  z.W.middleCols<3>(3).setIdentity();
  z.W.rightCols<2>() = z.G;
  z.a_rem = w.cross(w.cross(z.r_n)) + 2.0 * w.cross(z.omega_rel.cross(z.c)) +
            z.omega_rel.cross(z.omega_rel.cross(z.c)) + z.Gdot_ddelta.cross(z.c);
  z.alpha_rem = z.Gdot_ddelta + w.cross(z.omega_rel);
  // No applied load yet; the loads' geometry is the undeformed one until
  // AddModalCoupling deforms it.
  z.force.setZero();
  z.moment_pivot.setZero();
  z.pivot_app = nm.pivot;
  z.R_BN_app = z.R_BN;
  z.R_el.setIdentity();
  z.G_app = z.G;
}

// --- Nozzle k's rigid inertia terms (the LV body's with the first nozzle's) ---
void LvNozzleKane::AddRigidInertia(int k) {
  const Nozzle& z = nz_[static_cast<std::size_t>(k)];
  const NozzleMassProperties& nm = mass_.nozzles[static_cast<std::size_t>(k)];
  // M = sum m V^T V + W^T J W, f = -sum (m V^T a_rem + W^T (J alpha_rem + w x J w)).
  // The LV body's terms join the first nozzle's in one 8 x 8 expression
  // (the single-nozzle vehicle's arithmetic, bit for bit).
  if (k == 0) {
    const Eigen::Vector3d& w = motion_.omega;
    const Matrix38 W_b = LvAngularPartials();
    const Eigen::Matrix3d& J_b = mass_.lv_inertia;
    ScatterAddMass(mass_.lv_mass * V_b_.transpose() * V_b_ + W_b.transpose() * J_b * W_b +
                       nm.mass * z.V.transpose() * z.V + z.W.transpose() * z.J_B * z.W,
                   k);
    ScatterAddRhs(-(mass_.lv_mass * V_b_.transpose() * a_b_rem_ + W_b.transpose() * (w.cross(J_b * w)) +
                    nm.mass * z.V.transpose() * z.a_rem +
                    z.W.transpose() * (z.J_B * z.alpha_rem + z.omega_n.cross(z.J_B * z.omega_n))),
                  k);
  } else {
    ScatterAddMass(nm.mass * z.V.transpose() * z.V + z.W.transpose() * z.J_B * z.W, k);
    ScatterAddRhs(-(nm.mass * z.V.transpose() * z.a_rem +
                    z.W.transpose() * (z.J_B * z.alpha_rem + z.omega_n.cross(z.J_B * z.omega_n))),
                  k);
  }
}

// --- Nozzle k on its pivot's cross-section: deformed load geometry, its
// columns V_n,e, its share of M_re and f_e (header, "Bending modes") ---
void LvNozzleKane::AddModalCoupling(int k, const LvModalState& md) {
  Nozzle& z = nz_[static_cast<std::size_t>(k)];
  const NozzleMassProperties& nm = mass_.nozzles[static_cast<std::size_t>(k)];
  const Eigen::Vector3d& w = motion_.omega;
  z.phi_u = md.pivot_displacement[static_cast<std::size_t>(k)];
  z.phi_t = md.pivot_rotation[static_cast<std::size_t>(k)];
  if (z.phi_u.cols() != n_ || z.phi_t.cols() != n_)
    throw std::invalid_argument("LvNozzleKane: pivot mode shapes of nozzle " + std::to_string(k + 1) +
                                " have the wrong number of modes");
  const Eigen::Vector3d theta_p = z.phi_t * md.eta;
  z.pivot_app = nm.pivot + z.phi_u * md.eta;
  z.R_el = QuaternionExp(theta_p).toRotationMatrix();
  z.R_BN_app = z.R_el * z.R_BN;
  z.G_app = z.R_el * z.G;

  const double m = nm.mass;
  const Eigen::Vector3d c0(-nm.cg_offset, 0, 0);
  const Eigen::Vector3d r_n0 = nm.pivot + c0;
  const Eigen::Matrix3d& J0 = nm.inertia;  // N = B at zero deflection
  z.V_e = z.phi_u - Skew(z.c) * z.phi_t;
  z.V_e0 = z.phi_u - Skew(c0) * z.phi_t;
  const Eigen::Matrix<double, 3, Eigen::Dynamic> J_phi = z.J_B * z.phi_t;
  const Eigen::Matrix<double, 3, Eigen::Dynamic> mcV = m * Skew(z.c) * z.V_e + J_phi;
  M_re_.topRows<3>() += (m * motion_.R_IB) * (z.V_e - z.V_e0);
  M_re_.middleRows<3>(3) += m * Skew(z.r_n) * z.V_e + J_phi - (m * Skew(r_n0) * z.V_e0 + J0 * z.phi_t);
  M_re_.middleRows<2>(d(k)) = z.G.transpose() * mcV;

  const Eigen::Vector3d inertial_n = z.J_B * z.alpha_rem + z.omega_n.cross(z.J_B * z.omega_n);
  const Eigen::Vector3d a_n0_rem = w.cross(w.cross(r_n0));
  const Eigen::Vector3d inertial_n0 = w.cross(J0 * w);
  f_e_ += -(z.V_e.transpose() * (m * z.a_rem) + z.phi_t.transpose() * inertial_n) +
          (z.V_e0.transpose() * (m * a_n0_rem) + z.phi_t.transpose() * inertial_n0);
}

// --- The modes' own damping and stiffness: f_e -= 2 zeta omega eta' + omega^2 eta ---
void LvNozzleKane::AddModalDampingAndStiffness(const LvModalState& md) {
  f_e_ -= (2.0 * md.zeta.cwiseProduct(md.omega)).cwiseProduct(md.eta_rate) +
          md.omega.cwiseAbs2().cwiseProduct(md.eta);
}

void LvNozzleKane::ScatterAddMass(const Matrix8& block, int k) {
  const int j = d(k);
  M_.topLeftCorner<6, 6>() += block.topLeftCorner<6, 6>();
  M_.block<6, 2>(0, j) += block.topRightCorner<6, 2>();
  M_.block<2, 6>(j, 0) += block.bottomLeftCorner<2, 6>();
  M_.block<2, 2>(j, j) += block.bottomRightCorner<2, 2>();
}

void LvNozzleKane::ScatterAddRhs(const Vector8& f, int k) {
  f_.head<6>() += f.head<6>();
  f_.segment<2>(d(k)) += f.tail<2>();
}

Eigen::Vector3d LvNozzleKane::NozzlePointInBody(const Eigen::Vector3d& p_N, int k) const {
  return mass_.nozzles[static_cast<std::size_t>(k)].pivot + nz_[static_cast<std::size_t>(k)].R_BN * p_N;
}

Eigen::Vector3d LvNozzleKane::NozzlePointRelativeVelocity(const Eigen::Vector3d& p_N, int k) const {
  const Nozzle& z = nz_[static_cast<std::size_t>(k)];
  return z.omega_rel.cross(z.R_BN * p_N);
}

void LvNozzleKane::AddForceOnLv(const Eigen::Vector3d& body_point, const Eigen::Vector3d& force) {
  // Partial velocity of a body point: [R^T, -[r]x, 0]; V^T F = [R F, r x F, 0].
  f_.head<3>() += motion_.R_IB * force;
  f_.segment<3>(3) += body_point.cross(force);
  lv_force_ += force;
  lv_moment_ += (body_point - mass_.lv_cg).cross(force);
}

void LvNozzleKane::AddForceOnNozzle(const Eigen::Vector3d& p_N, const Eigen::Vector3d& force, int k) {
  Nozzle& z = nz_[static_cast<std::size_t>(k)];
  const Eigen::Vector3d c = z.R_BN_app * p_N;
  const Eigen::Vector3d r = z.pivot_app + c;
  const Eigen::Vector3d moment = c.cross(force);
  f_.head<3>() += motion_.R_IB * force;
  f_.segment<3>(3) += r.cross(force);
  f_.segment<2>(d(k)) += z.G_app.transpose() * moment;
  if (n_ > 0) f_e_ += z.phi_u.transpose() * force + z.phi_t.transpose() * moment;
  z.force += force;
  z.moment_pivot += moment;
}

void LvNozzleKane::AddForceAtPivot(const Eigen::Vector3d& force, int k) {
  if (n_ == 0) {
    AddForceOnNozzle(Eigen::Vector3d::Zero(), force, k);
    return;
  }
  Nozzle& z = nz_[static_cast<std::size_t>(k)];
  const Eigen::Vector3d& pivot = mass_.nozzles[static_cast<std::size_t>(k)].pivot;
  f_.head<3>() += motion_.R_IB * force;
  f_.segment<3>(3) += pivot.cross(force) + (z.pivot_app - pivot).cross(Eigen::Vector3d(force.x(), 0, 0));
  f_e_ += z.phi_u.transpose() * force;
  z.force += force;
}

void LvNozzleKane::AddNozzleWeight(const Eigen::Vector3d& force, int k) {
  Nozzle& z = nz_[static_cast<std::size_t>(k)];
  f_.head<3>() += motion_.R_IB * force;
  f_.segment<3>(3) += z.r_n.cross(force);
  f_.segment<2>(d(k)) += z.G.transpose() * z.c.cross(force);
  if (n_ > 0) f_e_ += (z.V_e - z.V_e0).transpose() * force;
  z.force += force;
  z.moment_pivot += z.c.cross(force);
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

void LvNozzleKane::AddTorqueOnNozzle(const Eigen::Vector3d& torque, int k) {
  Nozzle& z = nz_[static_cast<std::size_t>(k)];
  f_.segment<3>(3) += torque;
  f_.segment<2>(d(k)) += z.G_app.transpose() * torque;
  if (n_ > 0) f_e_ += z.phi_t.transpose() * torque;
  z.moment_pivot += torque;
}

void LvNozzleKane::AddJointTorque(const Eigen::Vector2d& tau, int k) { f_.segment<2>(d(k)) += tau; }

LvNozzleKane::Vector8 LvNozzleKane::CompactUDot(const LvNozzleAcceleration& acc, int k) const {
  Vector8 u;
  u << acc.velocity_dot_I, acc.omega_dot, acc.delta_ddot.segment<2>(2 * k);
  return u;
}

namespace {

[[noreturn]] void NotPositiveDefinite() {
  throw std::runtime_error(
      "LV-nozzle mass matrix is not positive definite (does every nozzle have inertia about "
      "both gimbal axes?)");
}

template <typename Ldlt>
void CheckLdlt(const Ldlt& ldlt) {
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      !(ldlt.vectorD().minCoeff() > 1e-15 * ldlt.vectorD().maxCoeff()))
    NotPositiveDefinite();
}

// LDLT solve of the rigid (Schur-complemented) block S u = b. K = 1 uses the
// fixed 8 x 8 types (the single-nozzle vehicle's arithmetic, and faster).
template <typename Rhs>
Eigen::VectorXd SolveRigid(const Eigen::MatrixXd& S, const Rhs& b) {
  if (S.rows() == 8) {
    const LvNozzleKane::Matrix8 S8 = S;
    const LvNozzleKane::Vector8 b8 = b;
    const Eigen::LDLT<LvNozzleKane::Matrix8> ldlt(S8);
    CheckLdlt(ldlt);
    const LvNozzleKane::Vector8 u = ldlt.solve(b8);  // fixed-size triangular solves
    return u;
  }
  const Eigen::VectorXd bx = b;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
  CheckLdlt(ldlt);
  return ldlt.solve(bx);
}

}  // namespace

Eigen::MatrixXd LvNozzleKane::FullMassMatrix() const {
  Eigen::MatrixXd m(r_ + n_, r_ + n_);
  m.topLeftCorner(r_, r_) = M_;
  if (n_ > 0) {
    m.topRightCorner(r_, n_) = M_re_;
    m.bottomLeftCorner(n_, r_) = M_re_.transpose();
    m.bottomRightCorner(n_, n_).setIdentity();
  }
  return m;
}

Eigen::VectorXd LvNozzleKane::FullRightHandSide() const {
  Eigen::VectorXd f(r_ + n_);
  f.head(r_) = f_;
  if (n_ > 0) f.tail(n_) = f_e_;
  return f;
}

LvNozzleAcceleration LvNozzleKane::Solve(MassMatrixFormulation formulation) const {
  Eigen::VectorXd ud;
  LvNozzleAcceleration acc;
  if (n_ == 0) {
    ud = SolveRigid(M_, f_);
  } else if (formulation == MassMatrixFormulation::kSchur) {
    // Schur complement of the identity modal block: O(n r^2) for the Gram
    // block, O(n r) for the rest (header).
    if (r_ == 8) {
      const Eigen::Matrix<double, 8, Eigen::Dynamic> B = M_re_;
      const Matrix8 S = Matrix8(M_) - B * B.transpose();
      ud = SolveRigid(S, Vector8(f_) - B * f_e_);
      acc.eta_ddot = f_e_ - B.transpose() * Vector8(ud);
    } else {
      Eigen::MatrixXd S = M_;
      S.noalias() -= M_re_ * M_re_.transpose();
      ud = SolveRigid(S, f_ - M_re_ * f_e_);
      acc.eta_ddot = f_e_ - M_re_.transpose() * ud;
    }
  } else {
    // Whole bordered matrix, Cholesky, O((r + n)^3).
    const Eigen::LLT<Eigen::MatrixXd> llt(FullMassMatrix());
    if (llt.info() != Eigen::Success) NotPositiveDefinite();
    const Eigen::VectorXd u = llt.solve(FullRightHandSide());
    ud = u.head(r_);
    acc.eta_ddot = u.tail(n_);
  }
  acc.velocity_dot_I = ud.head<3>();
  acc.omega_dot = ud.segment<3>(3);
  acc.delta_ddot = ud.tail(2 * K_);
  return acc;
}

LvNozzleAcceleration LvNozzleKane::SolvePrescribedNozzle(const Eigen::VectorXd& delta_ddot) const {
  if (delta_ddot.size() != 2 * K_)
    throw std::invalid_argument("LvNozzleKane::SolvePrescribedNozzle: " + std::to_string(delta_ddot.size()) +
                                " nozzle accelerations for " + std::to_string(K_) + " nozzles");
  const Eigen::Matrix<double, 6, 6> Maa = M_.topLeftCorner<6, 6>();
  Eigen::Matrix<double, 6, 1> rhs = f_.head<6>() - M_.topRightCorner(6, 2 * K_) * delta_ddot;
  LvNozzleAcceleration acc;
  acc.delta_ddot = delta_ddot;
  if (n_ == 0) {
    const Eigen::Matrix<double, 6, 1> a = Maa.ldlt().solve(rhs);
    acc.velocity_dot_I = a.head<3>();
    acc.omega_dot = a.tail<3>();
    return acc;
  }
  const auto B = M_re_.topRows<6>();
  const Eigen::VectorXd g = f_e_ - M_re_.bottomRows(2 * K_).transpose() * delta_ddot;
  const Eigen::Matrix<double, 6, 6> S = Maa - B * B.transpose();
  rhs -= B * g;
  const Eigen::Matrix<double, 6, 1> a = S.ldlt().solve(rhs);
  acc.velocity_dot_I = a.head<3>();
  acc.omega_dot = a.tail<3>();
  acc.eta_ddot = g - B.transpose() * a;
  return acc;
}

Eigen::Vector3d LvNozzleKane::LvCgAcceleration(const LvNozzleAcceleration& acc) const {
  return V_b_ * CompactUDot(acc, 0) + a_b_rem_;
}

Eigen::Vector3d LvNozzleKane::NozzleCgAcceleration(const LvNozzleAcceleration& acc, int k) const {
  const Nozzle& z = nz_[static_cast<std::size_t>(k)];
  Eigen::Vector3d a = z.V * CompactUDot(acc, k) + z.a_rem;
  if (n_ > 0 && acc.eta_ddot.size() == n_) a += z.V_e * acc.eta_ddot;
  return a;
}

HingeReaction LvNozzleKane::Reaction(const LvNozzleAcceleration& acc, int k) const {
  const Nozzle& z = nz_[static_cast<std::size_t>(k)];
  const Vector8 ud = CompactUDot(acc, k);
  Eigen::Vector3d a_n = z.V * ud + z.a_rem;
  Eigen::Vector3d alpha_n = z.W * ud + z.alpha_rem;
  if (n_ > 0 && acc.eta_ddot.size() == n_) {
    a_n += z.V_e * acc.eta_ddot;
    alpha_n += z.phi_t * acc.eta_ddot;
  }
  const double m = mass_.nozzles[static_cast<std::size_t>(k)].mass;
  HingeReaction h;
  // m a = F_applied + F_h;   about the pivot:
  // J alpha + w x J w + c x m a = M_applied(P) + tau_h.
  h.force = m * a_n - z.force;
  h.torque = z.J_B * alpha_n + z.omega_n.cross(z.J_B * z.omega_n) + z.c.cross(m * a_n) - z.moment_pivot;
  return h;
}

}  // namespace lvlin
