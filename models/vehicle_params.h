#pragma once
// Parameters of the launch vehicle, its TVC and its environment: plain,
// immutable data that the case loader (models/case_loader.h) fills and the
// nonlinear plant (models/launch_vehicle_plant.h) reads. Nothing here
// computes; every field carries its SI unit in its comment, and a default
// where one is physical (otherwise 0 or an empty table, which the plant
// rejects with an InputError naming the key).
//
// Frames I (inertial), L (launch), B (body, stations along x_B) and N
// (nozzle), and the signs of nozzle angles and piston quantities:
// docs/design.md, "Frames and conventions".
//
// Angles are in radians, frequencies in rad/s: the case file may use degrees
// and Hz (keys ending in _deg / _hz) and the loader converts at the edge.

#include <Eigen/Dense>
#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "lib/table.h"
#include "models/atmosphere.h"
#include "models/gnc_channel.h"
#include "models/transfer_function.h"
#include "models/wind.h"

namespace lvlin {

struct ModalData;  // lib/modal_data.h (bending modes); null = rigid vehicle

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Mass properties of the WHOLE vehicle (LV structure, propellant and the
/// movable nozzle in its undeflected position) against flight time. The
/// plant removes the nozzle body (NozzleParams) to obtain the LV body that
/// carries the nozzle on its pivot. Variable-mass (jet damping) terms are not
/// modelled: the properties are frozen at each instant.
struct MassPropertiesParams {
  Table1D mass;        ///< total mass (kg) vs flight time (s); > 0
  Table1D cg_station;  ///< composite CG station (m) vs flight time (s)
  Table1D cg_y = Table1D::Constant(0);  ///< CG lateral offset along y_B (m) vs time (s)
  Table1D cg_z = Table1D::Constant(0);  ///< CG lateral offset along z_B (m) vs time (s)
  /// Inertia tensor about the composite CG in B axes (kg m^2) vs flight time
  /// (s): 6 columns Jxx, Jyy, Jzz, Jxy, Jxz, Jyz, the TENSOR entries (so
  /// Jxy = -integral(x y dm)); positive definite at every time.
  TableVec inertia;
};

/// Thrust of the gimballed motor, applied to the nozzle body at the pivot
/// along the nozzle axis (N frame +x), turned by the misalignment angles.
struct ThrustParams {
  Table1D thrust;  ///< delivered thrust (N) vs flight time (s), >= 0
  /// Nozzle exit area (m^2); when > 0 the thrust table is vacuum thrust and
  /// the plant delivers thrust - p_atm * exit_area.
  double exit_area = 0;
  /// Misalignment of the thrust line in the nozzle frame (rad): the thrust
  /// direction is Ry(misalignment_pitch) * Rz(misalignment_yaw) * x_N.
  double misalignment_pitch = 0;
  double misalignment_yaw = 0;
};

/// Movable nozzle: a rigid body on a 2-DOF (Cardan) pivot with rotational
/// stiffness and damping per axis (flexseal).
struct NozzleParams {
  double pivot_station = 0;  ///< station of the pivot (m)
  /// Lateral offset of the pivot from the vehicle axis along y_B, z_B (m):
  /// the pivot is the body point (pivot_station, pivot_y, pivot_z). 0 for a
  /// single central nozzle; a strap-on booster's nozzle sits off the axis.
  double pivot_y = 0;
  double pivot_z = 0;
  double mass = 0;           ///< nozzle mass (kg), >= 0
  /// Distance from the pivot to the nozzle CG along the nozzle axis (m),
  /// positive AFT of the pivot (towards -x_N).
  double cg_offset = 0;
  /// Inertia tensor about the nozzle's own CG in N axes (kg m^2), 3 x 3,
  /// symmetric positive semi-definite. The inertia about the pivot in pitch
  /// is inertia_cg(1,1) + mass * cg_offset^2.
  Eigen::Matrix3d inertia_cg = Eigen::Matrix3d::Zero();
  double stiffness_pitch = 0;  ///< pivot rotational stiffness about the pitch axis (N m/rad)
  double stiffness_yaw = 0;    ///< pivot rotational stiffness about the yaw axis (N m/rad)
  double damping_pitch = 0;    ///< pivot rotational damping, pitch (N m s/rad)
  double damping_yaw = 0;      ///< pivot rotational damping, yaw (N m s/rad)
  /// Nozzle angles at zero pivot spring torque (rad): the neutral position.
  double neutral_pitch = 0;
  double neutral_yaw = 0;
  /// true: the nozzle is locked to the LV at its initial angles (its angles
  /// and rates stay states with zero derivative; the pistons push on a fixed
  /// nozzle). For structural checks against locked-nozzle modal data.
  bool clamped = false;
};

/// Electric motor and screw of an electromechanical actuator, reflected to a
/// translating motor-screw position s_m (m) along the actuator:
///   m_eq s_m'' = F_motor - F_rod - viscous * s_m',
///   m_eq = rotor_inertia * (2 pi gear_ratio / screw_lead)^2.
struct MotorParams {
  double rotor_inertia = 2.0e-3;  ///< rotor (+ gear) inertia at the motor shaft (kg m^2)
  double screw_lead = 0.010;      ///< roller-screw lead, travel per screw turn (m)
  double gear_ratio = 1.0;        ///< motor turns per screw turn (1)
  double viscous = 0.0;           ///< viscous friction reflected to the screw (N s/m)
  double force_limit = kInfinity; ///< |F_motor| limit (N)
};

/// TVC small loop of one actuator (cascaded position and rate loops, the
/// position loop proportional-integral):
///   stroke error e   = sat_stroke(cmd) - pos
///   rate demand  v_d = sat_rate( position_gain * e + integral_gain * xi ),  xi' = e
///   motor force  F_motor = sat_force( rate_gain * (v_d - s_m') )
/// where pos is the measured actuator stroke (`pistonN.pos`), s_m' the
/// motor-screw rate and xi the integrated stroke error (state
/// `pistonN.integral`, present when integral_gain > 0; it is held while the
/// rate demand or the motor force is at its limit and e would drive it
/// further: conditional-integration anti-windup). With a rigid rod and the
/// nozzle load reflected to the actuator (mass M = m_eq + m_L, m_L =
/// J_pivot / arm^2, stiffness k_L = K_pivot / arm^2, damping c_L) the
/// closed loop is
///   M s^3 + (rate_gain + c_L) s^2 + (rate_gain position_gain + k_L) s
///     + rate_gain integral_gain,
/// and without the integral (integral_gain = 0) the second order
///   M s^2 + (rate_gain + c_L) s + (rate_gain position_gain + k_L),
/// whose static stroke error against the flexseal spring is
/// k_L / (rate_gain position_gain + k_L) of the command (19 % for the
/// shipped lift-off loop): the integral holds the commanded stroke.
/// DesignTvcLoop (models/tvc_loop_design.h) places the poles.
struct TvcLoopParams {
  double position_gain = 0;  ///< rate demand per stroke error (1/s)
  double rate_gain = 0;      ///< motor force per rate error (N s/m)
  double integral_gain = 0;  ///< rate demand per integrated stroke error (1/s^2); 0: proportional
  double rate_limit = kInfinity;    ///< |v_d| limit (m/s)
  double stroke_limit = kInfinity;  ///< |cmd| limit (m), stroke from neutral
};

/// One electromechanical actuator between an LV anchor and a nozzle attach
/// point. Its force acts along the actual line between the two points:
///   F = rod_stiffness (s_m - s) + rod_damping (s_m' - s'),
/// s = |attach - anchor| - L0 the geometric stroke (extension positive, 0
/// at the undeflected nozzle), s_m the motor-screw position. F > 0 pushes
/// the points apart (on the nozzle along +e, on the LV along -e, e the unit
/// vector anchor -> attach).
struct PistonParams {
  /// Anchor on the LV (body point: station, y_B, z_B), m.
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
  /// Attach point on the nozzle at zero deflection (body point), m; it moves
  /// with the nozzle.
  Eigen::Vector3d attach = Eigen::Vector3d::Zero();
  double rod_stiffness = 0;  ///< rod + structure stiffness in series with the screw (N/m), > 0
  double rod_damping = 0;    ///< rod damping (N s/m), >= 0
  MotorParams motor;
  TvcLoopParams loop;
};

/// One gimballed motor of a vehicle with several (core stage and strap-on
/// boosters): its nozzle body on its own pivot, its own thrust table and its
/// own two pistons with their TVC small loops. Signals, tangent states and
/// modal-data stations of the motor are prefixed with `name.`
/// (models/launch_vehicle_plant.h).
struct NozzleAssemblyParams {
  std::string name;  ///< lowercase identifier, unique in the vehicle (e.g. "core", "booster1")
  NozzleParams nozzle;
  ThrustParams thrust;
  std::array<PistonParams, 2> pistons;  ///< piston1, piston2, about 90 deg apart
};

/// One aerodynamic slice (models/slice_aerodynamics.h); unused while empty.
struct AeroSliceParams {
  std::string name;        ///< e.g. "slice07"
  double station = 0;      ///< slice centre station (m)
  double length = 0;       ///< slice length (m)
  double reference_area = 0;  ///< (m^2)
  Table2D cn;  ///< normal-force coefficient (1) vs local alpha (rad) and Mach
  Table2D ca;  ///< axial-force coefficient (1) vs local alpha (rad) and Mach
  Table2D cm;  ///< pitching-moment coefficient about the slice centre (1)
};

/// Aerodynamics. Whole-vehicle model (used while `slices` is empty), with
/// (u, v, w) the air-relative velocity of the composite CG in B and
/// |V| its norm:
///   normal force (y_B, z_B) = -1/2 rho S CN_alpha(M) |V| (v, w)
///   axial force  (x_B)      = -1/2 rho S CA(M) |V| u
/// applied at the centre of pressure on the axis: q S CN_alpha alpha for
/// small alpha, and smooth (C^1) at zero airspeed, so lift-off linearises.
struct AeroParams {
  bool enabled = true;
  double reference_area = 0;  ///< S (m^2)
  Table1D cn_alpha;           ///< normal-force slope (1/rad) vs Mach (1)
  Table1D ca;                 ///< axial-force coefficient (1) vs Mach (1)
  Table1D cp_station;         ///< centre-of-pressure station (m) vs Mach (1)
  std::vector<AeroSliceParams> slices;  ///< empty: whole-vehicle model
};

/// Inertial measurement unit (rigid vehicle: it sees the body attitude and
/// rates; with bending modes it adds the modal slope at its station).
struct ImuParams {
  double station = 0;  ///< IMU station (m); modal data station "imu"
  /// Optional second rate-gyro station (m), modal data station "gyro2";
  /// NaN: none. Signals gyro2.rate.p/q/r.
  double gyro2_station = std::numeric_limits<double>::quiet_NaN();
};

/// How the model is built and solved.
struct ModelParams {
  /// Solution of Kane's bordered mass matrix (models/lv_nozzle_dynamics.h):
  /// "schur" (O(n) in the number of modes, the default) or "dense" (O(n^3)).
  enum class Formulation { kSchur, kDense };
  Formulation formulation = Formulation::kSchur;
};

/// GNC: attitude controllers per channel, a mixing matrix to the piston
/// commands and the open-loop pitch programme.
///   error_ch   = measured_ch - reference_ch        (rad; measured: imu.att.*)
///   gnc.ch_cmd = C_ch(s) error_ch                  (rad, nozzle-angle demand,
///                                                   same sign as nozzle.ch)
///   [piston1.cmd, piston2.cmd] = mixing * [pitch_cmd, yaw_cmd, roll_cmd] (m)
/// A positive C_ch gain is a stabilising (negative-feedback) controller with
/// the nozzle sign convention above.
struct GncParams {
  bool enabled = true;         ///< false: piston commands held at 0 (open loop)
  /// C_ch(s; t): each channel's controller and filters, their numbers
  /// optionally scheduled in flight time (models/gnc_channel.h).
  GncChannel pitch = Gain(0);
  GncChannel yaw = Gain(0);
  /// Roll: one central nozzle cannot steer roll; nozzles off the axis can.
  GncChannel roll = Gain(0);
  /// Channel 0 pitch, 1 yaw, 2 roll.
  const GncChannel& channel(int c) const { return c == 0 ? pitch : c == 1 ? yaw : roll; }
  /// 2K x 3 (m/rad), K nozzles: piston commands (nozzle order, piston1 then
  /// piston2) per channel command. Empty: derived from each nozzle's piston
  /// geometry at zero deflection, its stroke Jacobian J_k = d(stroke_i)/
  /// d(nozzle pitch, yaw) (so a channel command is a nozzle-angle demand)
  /// applied to the angle demand of the channel: pitch and yaw channels
  /// deflect every nozzle by the command; the roll channel deflects a nozzle
  /// whose pivot is off the axis by (pitch, yaw) = (y_k, z_k) / r_k per rad,
  /// r_k = |(y_k, z_k)|, which makes a negative roll moment (as a positive
  /// nozzle angle makes a negative pitch/yaw moment); on-axis nozzles get no
  /// roll. With one nozzle 2 x 2 is also accepted (roll column zero).
  Eigen::MatrixXd mixing;
  Table1D pitch_programme = Table1D::Constant(0);  ///< reference pitch (rad) vs flight time (s)
  Table1D yaw_programme = Table1D::Constant(0);    ///< reference yaw (rad) vs flight time (s)
  Table1D roll_programme = Table1D::Constant(0);   ///< reference roll (rad) vs flight time (s)
};

/// Central gravity field (Earth rotation not modelled).
struct EarthParams {
  double mu = 3.986004418e14;     ///< gravitational parameter (m^3/s^2)
  double radius = 6378137.0;      ///< equatorial radius (m), WGS-84
  bool gravity = true;            ///< false: no gravity at all (tests)
  bool gravity_gradient = true;   ///< gravity-gradient torque on both bodies
};

struct EnvironmentParams {
  Atmosphere atmosphere;  ///< default US Standard Atmosphere 1976
  WindField wind;         ///< default calm; altitudes geometric above the site
};

/// Launch site and initial (or reference) state of the rigid vehicle.
struct LaunchParams {
  double site_altitude = 0;  ///< launch point above the Earth radius (m); atmosphere altitude 0 there
  double azimuth = 0;        ///< launch azimuth, clockwise from north (rad); 0 = north
};

struct InitialStateParams {
  double time = 0;  ///< flight time of the state (s)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< body origin (station 0) in I (m)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< inertial velocity of the body origin, I axes (m/s)
  double pitch = 0, yaw = 0, roll = 0;                 ///< Euler angles wrt L (rad)
  Eigen::Vector3d body_rate = Eigen::Vector3d::Zero(); ///< (p, q, r) in B (rad/s)
};

/// Everything a case file describes of the vehicle and its environment (the
/// analyses to run on it are the application's: app/analysis_request.h).
struct VehicleCase {
  std::string name;         ///< case name (for reports)
  std::string source_file;  ///< path of the case file (for messages); may be empty

  MassPropertiesParams mass;
  /// The single-nozzle vehicle's motor: used while `nozzles` is empty.
  ThrustParams thrust;
  NozzleParams nozzle;
  std::array<PistonParams, 2> pistons;  ///< piston1, piston2, about 90 deg apart
  /// Several gimballed motors (case file [[nozzles]]); when non-empty they
  /// replace `thrust`, `nozzle` and `pistons`, which are then unused.
  std::vector<NozzleAssemblyParams> nozzles;
  AeroParams aero;
  ImuParams imu;
  GncParams gnc;
  EarthParams earth;
  EnvironmentParams environment;
  LaunchParams launch;
  InitialStateParams initial;
  /// Bending modes; null (or no condition) = rigid vehicle.
  std::shared_ptr<const ModalData> modes;
  ModelParams model;
};

}  // namespace lvlin
