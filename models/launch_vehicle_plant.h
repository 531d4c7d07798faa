#pragma once
// LaunchVehiclePlant: the nonlinear 3D model of a launcher with K >= 1
// gimballed nozzles, each with two electromechanical pistons, as a
// lvlin::System.
//
// Frames (I, L, B, N), Euler and aerodynamic angles and the signs of the
// nozzle and piston quantities: docs/design.md, "Frames and conventions".
//
// Const model: the plant holds only parameters; Evaluate() is a pure
// function of (t, x, injection) and writes its signals into the caller's
// SignalValues, so copies of one plant can be evaluated in parallel.
//
// ## State (nonlinear x / tangent dx)
// | block          | x    | size x | dx   | size dx | unit            |
// |----------------|------|--------|------|---------|-----------------|
// | position       | 0    | 3      | 0    | 3       | m (body origin O in I) |
// | velocity       | 3    | 3      | 3    | 3       | m/s (of O, I axes) |
// | attitude       | 6    | 4      | 6    | 3       | q_IB (w,x,y,z) / rad (B-side error) |
// | body rate      | 10   | 3      | 9    | 3       | rad/s (p, q, r in B) |
// | nozzle angle   | 13   | 2      | 12   | 2       | rad (pitch, yaw) |
// | nozzle rate    | 15   | 2      | 14   | 2       | rad/s |
// | motor position | 17   | 2      | 16   | 2       | m (motor-screw s_m, piston 1, 2) |
// | motor rate     | 19   | 2      | 18   | 2       | m/s |
// | controller     | 21   | n_c    | 20   | n_c     | GNC realisations: pitch, yaw, roll |
// | modal coord.   | 21+n_c | n    | 20+n_c | n     | sqrt(kg) m (mode.<name>.eta) |
// | modal rates    | 21+n_c+n | n  | 20+n_c+n | n   | sqrt(kg) m/s (mode.<name>.eta_rate) |
// | TVC integrals  | 21+n_c+2n | n_i | 20+n_c+2n | n_i | m s (pistonN.integral: integrated stroke error) |
// The table is the single-nozzle vehicle's. With K nozzles the four nozzle
// blocks (angle, rate, motor position, motor rate: 8 entries) repeat per
// nozzle in the case's order, nozzle k's at x = 13 + 8k, dx = 12 + 8k, and
// the controller starts at x = 13 + 8K, dx = 12 + 8K (K = 1: the table).
// Tangent names of nozzle k carry its name: `core.nozzle.pitch`,
// `core.piston1.motor_pos`, `booster3.piston2.motor_rate`, ...
// n_i is the number of pistons whose TVC loop has integral action
// (TvcLoopParams::integral_gain > 0), in nozzle and piston order.
// n = 0 for the rigid vehicle (no [modes], or modal data without modes): one
// code path, the rigid results bit for bit. Modes are the tracks of
// models/modal_interpolation.h (named after the first flight condition, in
// its list order), interpolated in flight time with MAC tracking.
// The accessors below are the only supported way to find a block.
// Retract(x, dx) = x + dx except q * exp(dtheta / 2) on the attitude.
//
// ## Equations
// Kane's method on the LV body + nozzle (models/lv_nozzle_dynamics.h), with
// applied loads: gravity at each body's CG (central field mu, Earth centre at
// -(R_E + site altitude) x_I) and the gravity-gradient torque on each body;
// thrust on the nozzle at the pivot along its (deflected, misaligned) axis;
// piston forces along the actual anchor-attach line, equal and opposite;
// pivot spring/damper as joint torques; whole-vehicle aerodynamics at the
// centre of pressure (vehicle_params.h, AeroParams) or, when slices are
// given, each slice's load at its station (models/slice_aerodynamics.h: local
// flow with rotation rate x lever arm and the wind at the slice's altitude;
// free-stream density and Mach at the composite CG). Motor-screw:
//   m_eq s_m'' = F_motor - F_rod - viscous s_m'.
// Mass properties, thrust and aerodynamic coefficients are frozen at t.
//
// ## Bending modes (models/lv_nozzle_dynamics.h, "Bending modes")
// Modal data of the whole vehicle with the nozzle locked (mean axes, mass
// normalised), interpolated at flight time t. Stations the plant uses (the
// [modes] stations list must give them): "pivot", "piston1.anchor",
// "piston2.anchor", "imu", and "gyro2" when imu.gyro2_station is set; with
// K > 1 nozzles the first three per nozzle, prefixed: "core.pivot",
// "core.piston1.anchor", "booster2.piston2.anchor", ... A
// body point p at station s moves with the beam's cross-section:
//   u(p) = Phi_u(s) eta + (Phi_theta(s) eta) x o,   o = p - (s, 0, 0),
// and a force F there has the modal force (Phi_u - [o]x Phi_theta)^T F.
// Modal loads: thrust at the deformed pivot along the nozzle axis turned by
// the elastic rotation of the pivot section (thrust follower); the nozzle's
// inertial reaction through the bordered mass matrix; piston forces at the
// deformed anchors (the stroke sees the elastic motion of anchor and pivot
// section); the nozzle's weight relative to the locked vehicle; modal
// damping and stiffness 2 zeta omega, omega^2. The whole-vehicle
// aerodynamic model acts on the rigid coordinates only (slice aerodynamics
// add the elastic angle of attack and modal forces, step 7 below).
// [model] formulation selects the mass-matrix solution (Schur, O(n), or
// dense, O(n^3)); both give the same derivative.
//
// ## Signals and evaluation order (openings cut the loops downstream)
//  1 body.pitch/yaw/roll, body.rate.p/q/r, body.altitude, body.speed
//  2 imu.att.pitch/yaw/roll, imu.rate.p/q/r: body attitude turned by the
//    elastic rotation at the IMU station, rates plus Phi_theta(imu) eta'
//    (rigid: equal to body); gyro2.rate.p/q/r likewise at gyro2 (if set)
//  3 gnc.pitch_ref/yaw_ref/roll_ref (programme), gnc.pitch_error/..., then
//    gnc.pitch_cmd, gnc.yaw_cmd, gnc.roll_cmd (rad, nozzle-angle demands)
//  4 piston1.cmd, piston2.cmd (m) = mixing * channel commands; group
//    gnc.piston_cmd. Opening gnc.piston_cmd (or gnc.*_cmd) cuts the GNC loop.
//  5 per piston: pistonN.pos (geometric stroke), pistonN.rate_cmd (position
//    loop), pistonN.motor_cmd (motor force, N), pistonN.force (rod force,
//    N), pistonN.motor_pos. Opening pistonN.motor_cmd cuts that TVC loop.
//  6 nozzle.pitch, nozzle.yaw, nozzle.pitch_rate, nozzle.yaw_rate
//  7 wind.disturbance.y/z (m/s, I axes, input points, computed 0),
//    wind.gust.amplitude (m/s, computed = the case's gust amplitude),
//    wind.speed, aero.alpha, aero.beta, aero.mach, aero.dynamic_pressure;
//    with slices (vehicle_params.h AeroParams::slices, models/
//    slice_aerodynamics.h) sliceNN.alpha_local, sliceNN.beta_local per slice
//    (registered after every other signal)
//  8 thrust.force (N)
//  9 nozzle.hinge_force.x/y/z (N), nozzle.hinge_torque.x/y/z (N m): the
//    force and torque (about the pivot) the LV exerts on the nozzle, B axes,
//    from the coupled solution.
// 10 mode.<name>.eta (sqrt(kg) m) per mode; load.<station>.bending_moment.y
//    and .z (N m) per modal-data load station: mode-displacement method,
//    sum of bending_moment_i eta_i over the pitch-plane (y) and yaw-plane
//    (z) modes, with the sign of the modal data.
// Every signal's description states its sign convention.
//
// ## Several nozzles (VehicleCase::nozzles non-empty, K of them)
// Each nozzle is its own body on its own pivot (a body point, possibly off
// the axis) with its own thrust table and two pistons; Kane's equations
// couple all of them (models/lv_nozzle_dynamics.h). Every per-nozzle signal
// above (pistonN.*, nozzle.*, thrust.force, nozzle.hinge_*) is prefixed with
// the nozzle's name: `core.piston1.cmd`, `booster3.piston2.force`,
// `core.nozzle.pitch`, `core.nozzle.hinge_torque.x`, `booster1.thrust.force`.
// `gnc.piston_cmd` groups all 2K piston commands (nozzle order, piston1
// then piston2), `<name>.piston_cmd` the two of one nozzle. The mixing
// matrix is 2K x 3 (vehicle_params.h GncParams::mixing: the roll channel
// deflects the off-axis nozzles). The single-nozzle vehicle (empty
// VehicleCase::nozzles) keeps the unprefixed names.

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "lib/signals.h"
#include "lib/system.h"
#include "models/bending_modes.h"
#include "models/lv_nozzle_dynamics.h"
#include "models/modal_interpolation.h"
#include "models/slice_aerodynamics.h"
#include "models/transfer_function.h"
#include "models/vehicle_params.h"

namespace lvlin {

/// Where a block of the state sits in x and in dx.
struct StateBlock {
  int x = 0;        ///< offset in the nonlinear state
  int x_size = 0;   ///< entries in the nonlinear state
  int dx = 0;       ///< offset in the tangent state
  int dx_size = 0;  ///< entries in the tangent state
};

class LaunchVehiclePlant : public System {
 public:
  /// Validates the parameters the plant needs; throws InputError naming the
  /// offending parameter (key relative to the case, e.g. "nozzle.mass").
  explicit LaunchVehiclePlant(VehicleCase vehicle);

  // --- System ---
  int num_states() const override { return num_states_; }
  int num_tangent() const override { return num_tangent_; }
  const std::vector<SignalSpec>& tangent_specs() const override { return tangent_specs_; }
  /// The tangent specs with the attitude error replaced by the quaternion
  /// q_IB: body.q.w, body.q.x, body.q.y, body.q.z (unit "1").
  std::vector<SignalSpec> state_specs() const override;
  Eigen::VectorXd tangent_scale(const Eigen::VectorXd& x) const override;
  Eigen::VectorXd Retract(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) const override;
  /// tangent_scale, with each controller state's step in its channel's
  /// balanced coordinates (of the channel's realisation at t when scheduled).
  Eigen::VectorXd step_scale(double t, const Eigen::VectorXd& x) const override;
  Eigen::VectorXd Local(const Eigen::VectorXd& x0, const Eigen::VectorXd& x1) const override;
  const SignalRegistry& signals() const override { return registry_; }
  void Evaluate(double t, const Eigen::VectorXd& x, const SignalInjection* injection,
                SignalValues* values, Eigen::VectorXd* xdot) const override;

  // --- State layout (for trim: free variables and residuals) ---
  StateBlock position() const { return {0, 3, 0, 3}; }
  StateBlock velocity() const { return {3, 3, 3, 3}; }
  StateBlock attitude() const { return {6, 4, 6, 3}; }
  StateBlock body_rate() const { return {10, 3, 9, 3}; }
  /// Nozzle k's (0-based, case order) angles, rates, motor-screw positions
  /// and rates (2 entries each).
  StateBlock nozzle_angle(int k = 0) const { return {13 + 8 * k, 2, 12 + 8 * k, 2}; }
  StateBlock nozzle_rate(int k = 0) const { return {15 + 8 * k, 2, 14 + 8 * k, 2}; }
  StateBlock motor_position(int k = 0) const { return {17 + 8 * k, 2, 16 + 8 * k, 2}; }
  StateBlock motor_rate(int k = 0) const { return {19 + 8 * k, 2, 18 + 8 * k, 2}; }
  /// All GNC controller states (pitch, yaw, roll realisations in order).
  StateBlock controller() const { return {CtrlX(), num_controller_, CtrlDx(), num_controller_}; }
  /// Controller states of one channel: 0 pitch, 1 yaw, 2 roll.
  StateBlock controller(int channel) const;
  /// Modal coordinates eta and their rates (n entries each; empty when rigid).
  StateBlock modal_coordinates() const { return {kModalX(), num_modes_, kModalDx(), num_modes_}; }
  StateBlock modal_rates() const {
    return {kModalX() + num_modes_, num_modes_, kModalDx() + num_modes_, num_modes_};
  }
  /// Integrated stroke errors of the TVC loops with integral action (empty
  /// when every loop is proportional).
  StateBlock tvc_integrals() const {
    return {kTvcX(), num_integrals_, kTvcDx(), num_integrals_};
  }
  /// Offset in tvc_integrals() of piston i of nozzle k, -1 when its loop is
  /// proportional.
  int tvc_integral_index(int i, int k = 0) const { return integral_index_.at(static_cast<std::size_t>(2 * k + i)); }

  /// Number of nozzles K (1 for the single-nozzle vehicle).
  int num_nozzles() const { return static_cast<int>(assemblies_.size()); }
  /// Nozzle k's parameters (the single nozzle's from VehicleCase::nozzle,
  /// thrust, pistons with an empty name when VehicleCase::nozzles is empty).
  const NozzleAssemblyParams& nozzle_assembly(int k) const { return assemblies_.at(static_cast<std::size_t>(k)); }
  /// Prefix of nozzle k's signal, state and station names: "" for the
  /// single-nozzle vehicle, "<name>." otherwise.
  const std::string& nozzle_prefix(int k) const { return prefixes_.at(static_cast<std::size_t>(k)); }
  /// Body point of nozzle k's pivot (m).
  Eigen::Vector3d pivot(int k) const;
  /// True if the roll channel reaches the pistons (some nozzle off the axis).
  bool has_roll_authority() const;
  /// True if any nozzle is clamped ([nozzle] clamped = true): then every
  /// nozzle is locked to the LV at the angles of its state, its angle and
  /// rate states do not change and the rate states are not read.
  bool nozzles_clamped() const;

  /// Number of bending modes n (both planes), 0 for the rigid vehicle.
  int num_modes() const { return num_modes_; }
  /// Mode names in state order (the MAC tracks' names).
  const std::vector<std::string>& mode_names() const { return mode_names_; }
  /// The modes at flight time t (interpolated, MAC-tracked, at every modal
  /// data station); no modes when rigid.
  BendingModes ModesAt(double t) const;
  /// The modal interpolator (null when rigid); its report() lists mode-order
  /// swaps between flight conditions.
  const ModalInterpolator* modal_interpolator() const { return modal_.get(); }

  /// The state of `initial`: nozzle at its neutral angles, motor screws at
  /// the geometric strokes (no rod preload), controllers at zero.
  Eigen::VectorXd StateFrom(const InitialStateParams& initial) const;
  Eigen::VectorXd InitialState() const { return StateFrom(vehicle_.initial); }

  /// Id of a signal; throws InputError (with suggestions) for an unknown name.
  int signal(std::string_view name) const;

  // --- Derived parameters ---
  const VehicleCase& vehicle() const { return vehicle_; }
  /// Frozen-time mass properties of the LV body (whole vehicle minus the
  /// nozzles) and the nozzles at flight time t.
  LvNozzleMassProperties MassPropertiesAt(double t) const;
  /// Composite (whole-vehicle) CG body point at flight time t (m).
  Eigen::Vector3d CompositeCgAt(double t) const;
  /// Mixing matrix actually used (2K x 3, m/rad).
  const Eigen::MatrixXd& mixing() const { return mixing_; }
  /// R_IL: launch frame to inertial.
  const Eigen::Matrix3d& R_IL() const { return R_IL_; }
  /// Reflected motor-screw mass of piston i of nozzle k (kg).
  double motor_mass(int i, int k = 0) const { return motor_mass_.at(static_cast<std::size_t>(2 * k + i)); }
  /// Slice aerodynamics (empty: the whole-vehicle model applies).
  const SliceAerodynamics& slice_aerodynamics() const { return slice_aero_; }

 private:
  void RegisterSignals();
  void Validate() const;
  void SetUpModes();
  /// ModesAt(t), kept per thread for the last t asked of this plant's modal
  /// data: a linearisation evaluates hundreds of times at one t, a Runge-Kutta
  /// step twice at its midpoint.
  const BendingModes& CachedModesAt(double t) const;
  int CtrlX() const { return 13 + 8 * num_nozzles(); }
  int CtrlDx() const { return 12 + 8 * num_nozzles(); }
  int kModalX() const { return CtrlX() + num_controller_; }
  int kModalDx() const { return CtrlDx() + num_controller_; }
  int kTvcX() const { return kModalX() + 2 * num_modes_; }
  int kTvcDx() const { return kModalDx() + 2 * num_modes_; }
  // Signal ids of the per-nozzle blocks (registration order; K = 1 gives
  // the single-nozzle vehicle's ids).
  int CmdSignal(int k, int piston) const;
  int NozzleSignal0(int k) const;  // pistons (2 x 5), then nozzle pitch, yaw, rates
  int WindSignal0() const;
  int ThrustSignal0(int k) const;  // thrust.force, then hinge force xyz, torque xyz
  std::string StationName(int k, const std::string& station) const { return nozzle_prefix(k) + station; }

  // --- Evaluate's steps, in its order (the numbers of "Signals and
  // evaluation order"; launch_vehicle_plant.cpp, "Evaluate"). Each reads
  // what it is given, routes its signals into `values` and returns or
  // writes what the later steps use; the loads go into `kane`. The pure
  // ones (loads and point motions) are in models/launch_vehicle_plant_steps.h.
  struct EvalState;       // the state as the steps read it: rigid body, nozzle angles and rates
  struct BodyKinematics;  // step 1: attitude angles, composite CG, its altitude and velocity
  struct ElasticMotion;   // step 1b: modal coordinates, the modes at t, pivot and anchor motions
  EvalState ReadState(const Eigen::VectorXd& x) const;
  BodyKinematics RouteBodyKinematics(double t, const EvalState& s, SignalValues* values) const;
  ElasticMotion ElasticMotionAt(double t, const Eigen::VectorXd& x, SignalValues* values) const;
  /// Step 2; returns the IMU attitude angles as used (rad).
  Eigen::Vector3d RouteImu(const EvalState& s, const BodyKinematics& body, const ElasticMotion& el,
                           SignalValues* values) const;
  /// Step 3: the controllers' derivatives into xdot; returns the channels'
  /// commands as used (rad).
  Eigen::Vector3d RunGnc(double t, const Eigen::VectorXd& x, const Eigen::Vector3d& imu_att, SignalValues* values,
                         Eigen::VectorXd* xdot) const;
  /// Step 4: the 2K piston commands as used (m).
  Eigen::VectorXd MixPistonCommands(const Eigen::Vector3d& channel_cmd, SignalValues* values) const;
  LvNozzleKane MakeKane(const LvNozzleMassProperties& mass, const EvalState& s, const ElasticMotion& el) const;
  /// Step 5 for nozzle k: writes its motor accelerations (m/s^2, entries 2k,
  /// 2k + 1) and its pistons' entries of the integral rates (m).
  void ApplyPistons(int k, const Eigen::VectorXd& x, const EvalState& s, const ElasticMotion& el,
                    const LvNozzleMassProperties& mass, const Eigen::VectorXd& piston_cmd, SignalValues* values,
                    LvNozzleKane* kane, Eigen::VectorXd* motor_accel, Eigen::VectorXd* integral_rate) const;
  void ApplyPivotJoint(int k, const EvalState& s, SignalValues* values, LvNozzleKane* kane) const;
  /// Step 7; returns the atmosphere at the composite CG's altitude.
  AtmosphereSample ApplyAerodynamics(const EvalState& s, const BodyKinematics& body, const ElasticMotion& el,
                                     SignalValues* values, LvNozzleKane* kane) const;
  void ApplyThrust(double t, double pressure_Pa, SignalValues* values, LvNozzleKane* kane) const;
  void ApplyGravity(const EvalState& s, const BodyKinematics& body, const LvNozzleMassProperties& mass,
                    LvNozzleKane* kane) const;
  LvNozzleAcceleration SolveAndRouteHinges(const LvNozzleKane& kane, bool clamped, SignalValues* values) const;
  void WriteStateDerivative(const Eigen::VectorXd& x, const EvalState& s, const ElasticMotion& el,
                            const LvNozzleAcceleration& acc, const Eigen::VectorXd& motor_accel,
                            const Eigen::VectorXd& integral_rate, Eigen::VectorXd* xdot) const;
  void RouteBendingMoments(const ElasticMotion& el, SignalValues* values) const;

  VehicleCase vehicle_;
  std::vector<NozzleAssemblyParams> assemblies_;
  std::vector<std::string> prefixes_;
  int num_controller_ = 0, num_states_ = 0, num_tangent_ = 0;
  /// The channels' realisations (of C(s; t) at the first knot when scheduled:
  /// the order and layout hold at every t).
  std::array<SisoStateSpace, 3> controllers_;
  /// Channel c's realisation at flight time t: controllers_[c], or for a
  /// scheduled channel the realisation of C(s; t), kept per thread for the
  /// last t (as CachedModesAt).
  const SisoStateSpace& ControllerAt(int channel, double t) const;
  std::array<int, 3> controller_offset_{};
  /// Each unscheduled channel's balancing scale (its states' Jacobian step sizes).
  std::array<Eigen::VectorXd, 3> controller_scale_;
  Eigen::MatrixXd mixing_;
  Eigen::Matrix3d R_IL_;
  std::vector<double> motor_mass_;
  std::vector<int> integral_index_;  // per piston (2k + i): offset in tvc_integrals(), -1 if none
  int num_integrals_ = 0;
  SliceAerodynamics slice_aero_;
  std::uint64_t controllers_id_ = 0;  ///< identifies the GNC channels for ControllerAt (copies share it)
  std::uint64_t modes_id_ = 0;  ///< identifies the modal data for CachedModesAt (copies share it)
  int slice_signal_base_ = 0;  // sliceNN.alpha_local, sliceNN.beta_local pairs
  std::vector<SignalSpec> tangent_specs_;
  SignalRegistry registry_;
  // Bending modes.
  std::shared_ptr<const ModalInterpolator> modal_;
  int num_modes_ = 0;
  std::vector<std::string> mode_names_;
  std::vector<BendingPlane> mode_planes_;
  Eigen::VectorXd eta_scale_, eta_rate_scale_;
  bool has_gyro2_ = false;
  /// Positions in the modal data's station list (BendingModes::AtIndex) of
  /// each nozzle's pivot and anchors, the IMU and the second gyro: the
  /// evaluation looks no station up by name.
  struct NozzleStations {
    std::size_t pivot = 0;
    std::array<std::size_t, 2> anchor{};
  };
  std::vector<NozzleStations> nozzle_stations_;
  std::size_t imu_station_ = 0, gyro2_station_ = 0;
  int mode_signal0_ = -1, gyro2_signal0_ = -1, load_signal0_ = -1;
  std::vector<std::string> load_stations_;
};

}  // namespace lvlin
