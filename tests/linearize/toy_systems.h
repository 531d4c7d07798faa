#pragma once
// Toy Systems with closed-form Jacobians, for the linearize/ tests.

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "lib/system.h"

namespace lvlin::testing {

/// xdot = A x + B u + c,  y = C x + D u, where u are the used values of the
/// signals "u1".."um" (computed as u_nominal) and y the signals "y1".."yp".
class AffineSystem : public System {
 public:
  AffineSystem(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXd C, Eigen::MatrixXd D,
               Eigen::VectorXd c, Eigen::VectorXd u_nominal, double scale = 0.5)
      : A_(std::move(A)), B_(std::move(B)), C_(std::move(C)), D_(std::move(D)), c_(std::move(c)),
        u_nominal_(std::move(u_nominal)), scale_(scale) {
    for (int i = 0; i < A_.rows(); ++i)
      specs_.push_back({"x" + std::to_string(i + 1), "m", "state"});
    for (int k = 0; k < B_.cols(); ++k) u_ids_.push_back(reg_.Add("u" + std::to_string(k + 1), "m"));
    for (int k = 0; k < C_.rows(); ++k) y_ids_.push_back(reg_.Add("y" + std::to_string(k + 1), "m"));
    reg_.AddGroup("u", u_ids_);
  }
  int num_states() const override { return static_cast<int>(A_.rows()); }
  int num_tangent() const override { return static_cast<int>(A_.rows()); }
  const std::vector<SignalSpec>& tangent_specs() const override { return specs_; }
  Eigen::VectorXd tangent_scale(const Eigen::VectorXd& x) const override {
    return Eigen::VectorXd::Constant(x.size(), scale_);
  }
  const SignalRegistry& signals() const override { return reg_; }
  void Evaluate(double, const Eigen::VectorXd& x, const SignalInjection* inj, SignalValues* v,
                Eigen::VectorXd* xdot) const override {
    v->Reset(reg_, inj);
    Eigen::VectorXd u(u_ids_.size());
    for (size_t k = 0; k < u_ids_.size(); ++k) u[k] = v->Route(u_ids_[k], u_nominal_[k]);
    *xdot = A_ * x + B_ * u + c_;
    const Eigen::VectorXd y = C_ * x + D_ * u;
    for (size_t k = 0; k < y_ids_.size(); ++k) v->Route(y_ids_[k], y[k]);
  }

 private:
  Eigen::MatrixXd A_, B_, C_, D_;
  Eigen::VectorXd c_, u_nominal_;
  double scale_;
  std::vector<SignalSpec> specs_;
  SignalRegistry reg_;
  std::vector<int> u_ids_, y_ids_;
};

/// Body-frame quaternion chart: Retract(q, dtheta) = q * exp(dtheta/2),
/// Local(q0, q) = 2 log(q0^-1 q) (shortest rotation; scale-invariant in q, so
/// it extends smoothly off the unit sphere).
inline Eigen::Vector3d QuaternionLocal(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q) {
  Eigen::Quaterniond d = q0.conjugate() * q;
  double w = d.w();
  Eigen::Vector3d v = d.vec();
  if (w < 0) {
    w = -w;
    v = -v;
  }
  const double n = v.norm();
  if (n < 1e-12 * std::abs(w)) return (2.0 / w) * v;
  return (2.0 * std::atan2(n, w) / n) * v;
}
inline Eigen::Quaterniond QuaternionRetract(const Eigen::Quaterniond& q, const Eigen::Vector3d& dth) {
  const double a = dth.norm();
  Eigen::Quaterniond e;
  if (a < 1e-12) {
    e = Eigen::Quaterniond(1.0, dth.x() / 2, dth.y() / 2, dth.z() / 2);
  } else {
    const Eigen::Vector3d ax = dth / a;
    e = Eigen::Quaterniond(std::cos(a / 2), std::sin(a / 2) * ax.x(), std::sin(a / 2) * ax.y(),
                           std::sin(a / 2) * ax.z());
  }
  return q * e;
}

/// Rigid body, quaternion attitude q (body to inertial) and body rate w:
///     qdot = q * (0, w) / 2,   J wdot = tau - w x (J w)
/// with a PD attitude controller tau = -kp * th - kd * w routed through the
/// signals "ctrl.torque.x/y/z" (group "ctrl.torque"), th = Local(q_ref, q)
/// ("body.att.x/y/z"), rate outputs "body.rate.x/y/z". State [qw qx qy qz wx
/// wy wz], tangent [th_x th_y th_z wx wy wz].
class RigidBodyPd : public System {
 public:
  RigidBodyPd(Eigen::Matrix3d J, double kp, double kd, Eigen::Quaterniond q_ref)
      : J_(std::move(J)), kp_(kp), kd_(kd), q_ref_(q_ref) {
    const char* ax[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i)
      specs_.push_back({std::string("body.att_err.") + ax[i], "rad", "attitude error"});
    for (int i = 0; i < 3; ++i)
      specs_.push_back({std::string("body.rate.") + ax[i], "rad/s", "body rate"});
    for (int i = 0; i < 3; ++i) tau_[i] = reg_.Add(std::string("ctrl.torque.") + ax[i], "N*m");
    for (int i = 0; i < 3; ++i) att_[i] = reg_.Add(std::string("body.att.") + ax[i], "rad");
    for (int i = 0; i < 3; ++i) rate_[i] = reg_.Add(std::string("body.rate.") + ax[i], "rad/s");
    reg_.AddGroup("ctrl.torque", {tau_[0], tau_[1], tau_[2]});
  }
  int num_states() const override { return 7; }
  int num_tangent() const override { return 6; }
  const std::vector<SignalSpec>& tangent_specs() const override { return specs_; }
  Eigen::VectorXd tangent_scale(const Eigen::VectorXd&) const override {
    Eigen::VectorXd s(6);
    s << 1e-2, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2;
    return s;
  }
  static Eigen::Quaterniond Q(const Eigen::VectorXd& x) { return {x[0], x[1], x[2], x[3]}; }
  Eigen::VectorXd Retract(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) const override {
    const Eigen::Quaterniond q = QuaternionRetract(Q(x), dx.head<3>());
    Eigen::VectorXd r(7);
    r << q.w(), q.x(), q.y(), q.z(), x.tail<3>() + dx.tail<3>();
    return r;
  }
  Eigen::VectorXd Local(const Eigen::VectorXd& x0, const Eigen::VectorXd& x1) const override {
    Eigen::VectorXd d(6);
    d << QuaternionLocal(Q(x0), Q(x1)), x1.tail<3>() - x0.tail<3>();
    return d;
  }
  const SignalRegistry& signals() const override { return reg_; }
  void Evaluate(double, const Eigen::VectorXd& x, const SignalInjection* inj, SignalValues* v,
                Eigen::VectorXd* xdot) const override {
    v->Reset(reg_, inj);
    const Eigen::Quaterniond q = Q(x);
    const Eigen::Vector3d w = x.tail<3>();
    const Eigen::Vector3d th = QuaternionLocal(q_ref_, q);
    Eigen::Vector3d th_used, w_used, tau;
    for (int i = 0; i < 3; ++i) th_used[i] = v->Route(att_[i], th[i]);
    for (int i = 0; i < 3; ++i) w_used[i] = v->Route(rate_[i], w[i]);
    const Eigen::Vector3d tau_c = -kp_ * th_used - kd_ * w_used;
    for (int i = 0; i < 3; ++i) tau[i] = v->Route(tau_[i], tau_c[i]);
    const Eigen::Quaterniond qd = q * Eigen::Quaterniond(0.0, w.x(), w.y(), w.z());
    xdot->resize(7);
    (*xdot) << qd.w() / 2, qd.x() / 2, qd.y() / 2, qd.z() / 2,
        J_.ldlt().solve(tau - w.cross(J_ * w));
  }

 private:
  Eigen::Matrix3d J_;
  double kp_, kd_;
  Eigen::Quaterniond q_ref_;
  std::vector<SignalSpec> specs_;
  SignalRegistry reg_;
  int tau_[3], att_[3], rate_[3];
};

/// Planar launcher pitch with a first-order nozzle servo and thrust T:
///     theta' = q
///     q'     = (M_d - T l sin(delta)) / I - c q
///     delta' = w_a (cmd - delta),  cmd = -k_theta theta - k_q q   ("gnc.cmd")
///     v'     = T cos(delta) / m - g   (never trimmed: the vehicle accelerates)
/// State [theta q delta v] (all vector-space). Signals "gnc.cmd" (rad),
/// "nozzle.angle" (rad), "body.pitch" (rad).
class PitchTvcToy : public System {
 public:
  double Md = 2.0e5, T = 1.0e6, l = 8.0, I = 2.0e6, c = 0.1, wa = 20.0, ktheta = 2.0, kq = 0.5,
         m = 5.0e4, g = 9.81;
  PitchTvcToy() {
    specs_ = {{"body.pitch", "rad", ""}, {"body.rate.q", "rad/s", ""},
              {"nozzle.pitch", "rad", ""}, {"body.speed", "m/s", ""}};
    cmd_ = reg_.Add("gnc.cmd", "rad");
    noz_ = reg_.Add("nozzle.angle", "rad");
    pitch_ = reg_.Add("body.pitch", "rad");
  }
  int num_states() const override { return 4; }
  int num_tangent() const override { return 4; }
  const std::vector<SignalSpec>& tangent_specs() const override { return specs_; }
  Eigen::VectorXd tangent_scale(const Eigen::VectorXd&) const override {
    return Eigen::Vector4d(1e-2, 1e-2, 1e-2, 1.0);
  }
  const SignalRegistry& signals() const override { return reg_; }
  void Evaluate(double, const Eigen::VectorXd& x, const SignalInjection* inj, SignalValues* v,
                Eigen::VectorXd* xdot) const override {
    v->Reset(reg_, inj);
    const double theta = v->Route(pitch_, x[0]);
    const double cmd = v->Route(cmd_, -ktheta * theta - kq * x[1]);
    const double delta = v->Route(noz_, x[2]);
    xdot->resize(4);
    (*xdot) << x[1], (Md - T * l * std::sin(delta)) / I - c * x[1], wa * (cmd - delta),
        T * std::cos(delta) / m - g;
  }

 private:
  std::vector<SignalSpec> specs_;
  SignalRegistry reg_;
  int cmd_, noz_, pitch_;
};

inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

}  // namespace lvlin::testing
