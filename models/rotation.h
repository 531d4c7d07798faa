#pragma once
// Rotation helpers of the launcher model.
//
// Conventions: a rotation matrix R_AB maps B components to A components,
// v_A = R_AB v_B. Quaternions are Hamilton, scalar first in state vectors
// (w, x, y, z), q_IB mapping body to inertial components.
//
// Attitude error (tangent space of the unit quaternions), body side:
//   Retract(q, dtheta) = q * exp(dtheta / 2),  exp(a) = (cos|a|, sin|a| a/|a|)
//   Local(q0, q1)      = 2 log(q0^-1 q1)       (shortest rotation, |.| <= pi)
// so dtheta is a small rotation vector in B components.
//
// Euler angles of the launcher (pitch, yaw, roll) relative to a reference
// frame L: R_LB = Ry(pitch) Rz(yaw) Rx(roll), i.e. pitch about y first, then
// yaw about the once-rotated z, then roll about the body axis x_B (the
// launcher pitch-yaw-roll sequence; singular at yaw = +-90 deg).

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace lvlin {

/// [v]x: Skew(a) * b = a x b.
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

inline Eigen::Matrix3d RotX(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, c, -s, 0, s, c;
  return r;
}
inline Eigen::Matrix3d RotY(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d r;
  r << c, 0, s, 0, 1, 0, -s, 0, c;
  return r;
}
inline Eigen::Matrix3d RotZ(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

/// exp(a/2) for a rotation vector a (rad): the unit quaternion of rotation a.
inline Eigen::Quaterniond QuaternionExp(const Eigen::Vector3d& a) {
  const double angle = a.norm();
  const double half = 0.5 * angle;
  // sin(half)/angle with its series below 1e-8 (exact to round-off).
  const double k = angle < 1e-8 ? 0.5 - angle * angle / 48.0 : std::sin(half) / angle;
  return Eigen::Quaterniond(std::cos(half), k * a.x(), k * a.y(), k * a.z());
}

/// Rotation vector (rad) of a unit quaternion, angle in [0, pi].
inline Eigen::Vector3d QuaternionLog(Eigen::Quaterniond q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // same rotation, shortest path
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  const double angle = 2.0 * std::atan2(s, q.w());
  // angle/s -> 2/w as s -> 0.
  const double k = s < 1e-12 ? 2.0 / q.w() : angle / s;
  return k * v;
}

/// Quaternion from a state vector segment (w, x, y, z), not normalised.
inline Eigen::Quaterniond QuaternionFromWxyz(const Eigen::Vector4d& wxyz) {
  return Eigen::Quaterniond(wxyz(0), wxyz(1), wxyz(2), wxyz(3));
}
inline Eigen::Vector4d WxyzFromQuaternion(const Eigen::Quaterniond& q) {
  return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
}

/// (pitch, yaw, roll) of R_LB = Ry(pitch) Rz(yaw) Rx(roll), rad.
inline Eigen::Vector3d PitchYawRoll(const Eigen::Matrix3d& r) {
  // First column: (cos p cos y, sin y, -sin p cos y); row 1: (sin y, cos y cos r, -cos y sin r).
  const double yaw = std::asin(std::clamp(r(1, 0), -1.0, 1.0));
  const double pitch = std::atan2(-r(2, 0), r(0, 0));
  const double roll = std::atan2(-r(1, 2), r(1, 1));
  return {pitch, yaw, roll};
}

/// R_LB = Ry(pitch) Rz(yaw) Rx(roll).
inline Eigen::Matrix3d RotationFromPitchYawRoll(double pitch, double yaw, double roll) {
  return RotY(pitch) * RotZ(yaw) * RotX(roll);
}

}  // namespace lvlin
