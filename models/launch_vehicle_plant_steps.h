#pragma once
// The pure steps of LaunchVehiclePlant::Evaluate (models/launch_vehicle_plant.h,
// "Equations"): the point motions and the loads whose value depends on their
// arguments alone, each with its own tests
// (tests/models/test_launch_vehicle_plant_steps.cpp). Evaluate's other steps
// read the plant's parameters and route signals; they are its private members.
//
//   MotionAt                  elastic motion of a body point on a station's
//                             cross-section (step 1b, 2)
//   AxialNormalAeroForce      the whole-vehicle aerodynamic force (step 7)
//   NetThrust, ThrustInNozzleAxes   thrust at the ambient pressure, and its
//                             vector along the misaligned nozzle axis (step 8)
//   Gravity, GravityGradientTorque  the central field's acceleration and
//                             torque (the gravity step)
//   ModeDisplacementMoments   bending moments at a load station (step 10)
//
// Units SI; B the body axes, N the nozzle axes, I the launch-site inertial
// axes (models/vehicle_params.h).

#include <Eigen/Dense>

#include "lib/modal_data.h"
#include "models/bending_modes.h"

namespace lvlin::plant_steps {

/// Elastic motion of a body point on the cross-section at a station (B axes).
struct PointMotion {
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero();  ///< m
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();      ///< rad (of the cross-section)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< m/s, relative to B
  Eigen::Vector3d rotation_rate = Eigen::Vector3d::Zero(); ///< rad/s, relative to B
};

/// The motion of the body point at axis offset `offset` (m, B axes: the
/// point minus (station, 0, 0)) on the cross-section whose shapes are `shape`,
/// for modal coordinates eta (sqrt(kg) m) and rates eta_rate (sqrt(kg) m/s):
///   rotation = Phi_theta eta,  displacement = Phi_u eta + rotation x offset,
/// and the same with eta_rate for the rates.
PointMotion MotionAt(const StationModalShape& shape, const Eigen::Vector3d& offset, const Eigen::VectorXd& eta,
                     const Eigen::VectorXd& eta_rate);

/// Whole-vehicle aerodynamic force (B axes, N) of the axial-normal model
/// (vehicle_params.h AeroParams): with k = rho S |v_air| / 2,
///   F = -k (ca u, cn_alpha v, cn_alpha w),   v_air = (u, v, w) (m/s, B),
/// density (kg/m^3), reference area (m^2), airspeed |v_air| (m/s).
Eigen::Vector3d AxialNormalAeroForce(double density_kg_m3, double reference_area_m2, double airspeed_m_s,
                                     const Eigen::Vector3d& v_air_B, double ca, double cn_alpha);

/// Thrust at the ambient pressure (N): the vacuum thrust minus pressure (Pa)
/// times the nozzle exit area (m^2), never negative.
double NetThrust(double vacuum_thrust_N, double pressure_Pa, double exit_area_m2);

/// The thrust vector in nozzle axes (N): `thrust` along x_N turned by the
/// misalignment, Ry(pitch) Rz(yaw) (thrust, 0, 0) (rad).
Eigen::Vector3d ThrustInNozzleAxes(double thrust_N, double misalignment_pitch, double misalignment_yaw);

/// Gravity acceleration (m/s^2, I axes) of the central field mu (m^3/s^2)
/// at the Earth-centred position r_ec (m, I axes): -mu / |r|^3 r.
Eigen::Vector3d Gravity(double mu, const Eigen::Vector3d& r_ec);

/// Gravity-gradient torque (N m, B axes) on a body of central inertia J
/// (kg m^2, B axes) whose CG is at the Earth-centred position r_B (m, B
/// axes): 3 mu / |r|^5 r_B x J r_B.
Eigen::Vector3d GravityGradientTorque(double mu, const Eigen::Vector3d& r_B, const Eigen::Matrix3d& J);

/// Bending moments (N m) at load station `l` by the mode-displacement
/// method: the sums of bending_moment_i(l) eta_i over the pitch-plane modes
/// (.y) and over the yaw-plane modes (.z), eta in the condition's mode order;
/// a mode with no moment at `l` adds nothing.
Eigen::Vector2d ModeDisplacementMoments(const ModalCondition& condition, const Eigen::VectorXd& eta,
                                        std::size_t l);

}  // namespace lvlin::plant_steps
