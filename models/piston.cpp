#include "models/piston.h"

#include <numbers>

#include "models/rotation.h"

namespace lvlin {
namespace {

Eigen::Matrix3d NozzleRotation(const Eigen::Vector2d& delta) { return RotY(delta(0)) * RotZ(delta(1)); }

Eigen::Matrix<double, 3, 2> GimbalAxes(const Eigen::Vector2d& delta) {
  Eigen::Matrix<double, 3, 2> g;
  g.col(0) = Eigen::Vector3d::UnitY();
  g.col(1) = RotY(delta(0)) * Eigen::Vector3d::UnitZ();
  return g;
}

}  // namespace

PistonKinematics ComputePistonKinematics(const PistonParams& piston, const Eigen::Vector3d& pivot,
                                         const Eigen::Vector2d& delta,
                                         const Eigen::Vector2d& delta_rate) {
  PistonKinematics k;
  k.attach_N = piston.attach - pivot;
  const Eigen::Vector3d c = NozzleRotation(delta) * k.attach_N;
  k.attach_B = pivot + c;
  const Eigen::Vector3d d = k.attach_B - piston.anchor;
  const double length = d.norm();
  k.unit = d / length;
  k.stroke = length - (piston.attach - piston.anchor).norm();
  const Eigen::Vector3d w_rel = GimbalAxes(delta) * delta_rate;
  k.stroke_rate = k.unit.dot(w_rel.cross(c));
  return k;
}

Eigen::Matrix2d StrokeJacobian(const std::array<PistonParams, 2>& pistons,
                               const Eigen::Vector3d& pivot, const Eigen::Vector2d& delta) {
  const Eigen::Matrix<double, 3, 2> g = GimbalAxes(delta);
  Eigen::Matrix2d j;
  for (int i = 0; i < 2; ++i) {
    const PistonKinematics k = ComputePistonKinematics(pistons[i], pivot, delta, Eigen::Vector2d::Zero());
    const Eigen::Vector3d c = k.attach_B - pivot;
    for (int col = 0; col < 2; ++col) j(i, col) = k.unit.dot(g.col(col).cross(c));
  }
  return j;
}

double MotorEquivalentMass(const MotorParams& motor) {
  const double k = 2.0 * std::numbers::pi * motor.gear_ratio / motor.screw_lead;
  return motor.rotor_inertia * k * k;
}

}  // namespace lvlin
