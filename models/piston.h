#pragma once
// Piston (electromechanical actuator) geometry between an LV anchor and a
// nozzle attach point, and the motor-screw's reflected mass.
//
// Geometry is exact: with the attach point b_N fixed in the nozzle (N axes
// from the pivot P, equal to attach - P at zero deflection) and the anchor a
// fixed in the LV (body point),
//   d(delta) = P + R_BN(delta) b_N - a,  L = |d|,  e = d / L  (anchor -> attach),
//   stroke s = L - L0 (L0 = |attach - anchor|, extension positive),
//   stroke rate s' = e . (w_rel x R_BN b_N),   w_rel = G(delta) delta'.
// The stroke Jacobian ds_i/d(delta_j) = e_i . (G_j x R_BN b_N,i), so two
// pistons 90 deg apart are coupled only through the geometry away from zero
// deflection (and through the nozzle dynamics).
//
// Units: m, rad, m/s; vectors in B axes.

#include <Eigen/Dense>
#include <array>

#include "models/vehicle_params.h"

namespace lvlin {

struct PistonKinematics {
  double stroke = 0;       ///< geometric stroke s (m), extension positive
  double stroke_rate = 0;  ///< s' (m/s)
  Eigen::Vector3d unit = Eigen::Vector3d::UnitX();  ///< e, anchor -> attach, B axes
  Eigen::Vector3d attach_N = Eigen::Vector3d::Zero();  ///< attach point, N axes from the pivot (m)
  Eigen::Vector3d attach_B = Eigen::Vector3d::Zero();  ///< attach point, body point (m)
};

/// Kinematics of a piston for nozzle angles `delta` = (pitch, yaw) and
/// rates `delta_rate` (rad, rad/s); `pivot` is the pivot's body point.
PistonKinematics ComputePistonKinematics(const PistonParams& piston, const Eigen::Vector3d& pivot,
                                         const Eigen::Vector2d& delta,
                                         const Eigen::Vector2d& delta_rate);

/// ds_i / d(pitch, yaw) (m/rad), 2 x 2, rows = pistons, at `delta`.
Eigen::Matrix2d StrokeJacobian(const std::array<PistonParams, 2>& pistons,
                               const Eigen::Vector3d& pivot, const Eigen::Vector2d& delta);

/// Motor-screw mass reflected to the actuator axis (kg):
/// rotor_inertia * (2 pi gear_ratio / screw_lead)^2.
double MotorEquivalentMass(const MotorParams& motor);

}  // namespace lvlin
