#include "models/launch_vehicle_plant.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>
#include <string>

#include "lib/errors.h"
#include "lib/modal_data.h"
#include "models/piston.h"
#include "models/rotation.h"

namespace lvlin {
namespace {

// Signal ids: registered in this order, so the enumerator is the id.
enum Sig : int {
  kBodyPitch, kBodyYaw, kBodyRoll, kBodyRateP, kBodyRateQ, kBodyRateR, kBodyAltitude, kBodySpeed,
  kImuPitch, kImuYaw, kImuRoll, kImuRateP, kImuRateQ, kImuRateR,
  kPitchRef, kYawRef, kRollRef, kPitchError, kYawError, kRollError, kPitchCmd, kYawCmd, kRollCmd,
  kPiston1Cmd, kPiston2Cmd,
  kPistonBlock,  // per piston: pos, rate_cmd, motor_cmd, force, motor_pos
  kNozzlePitch = kPistonBlock + 10, kNozzleYaw, kNozzlePitchRate, kNozzleYawRate,
  kWindDistY, kWindDistZ, kGustAmplitude, kWindSpeed, kAlpha, kBeta, kMach, kDynamicPressure,
  kThrust,
  kHingeFx, kHingeFy, kHingeFz, kHingeTx, kHingeTy, kHingeTz,
  kNumSignals
};
enum PistonSig : int { kPos, kRateCmd, kMotorCmd, kForce, kMotorPos, kPerPiston };
static_assert(kPerPiston * 2 == kNozzlePitch - kPistonBlock);

int PistonSignal(int piston, PistonSig s) { return kPistonBlock + kPerPiston * piston + s; }

// State offsets (see the header's table).
constexpr int kXPos = 0, kXVel = 3, kXQuat = 6, kXRate = 10, kXNoz = 13, kXNozRate = 15,
              kXMotor = 17, kXMotorRate = 19, kXCtrl = 21;
constexpr int kDAtt = 6, kDCtrl = 20;

// Regularisation of the axial airspeed in alpha and beta (m/s).
constexpr double kAirspeedFloor = 0.1;

double Saturate(double v, double limit) { return std::clamp(v, -limit, limit); }

// Inertia tensor from (Jxx, Jyy, Jzz, Jxy, Jxz, Jyz).
Eigen::Matrix3d InertiaTensor(const Eigen::VectorXd& j) {
  Eigen::Matrix3d t;
  t << j(0), j(3), j(4), j(3), j(1), j(5), j(4), j(5), j(2);
  return t;
}

// Parallel-axis shift (tensor form): inertia about a point at offset d from
// the CG minus the central inertia, per unit mass.
Eigen::Matrix3d ParallelAxis(const Eigen::Vector3d& d) {
  return d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose();
}

// Launch frame L: x_L = x_I; -z_L along the horizontal azimuth direction
// h = (0, sin Az, cos Az) (east, north), y_L = z_L x x_L.
Eigen::Matrix3d LaunchFrame(double azimuth) {
  const Eigen::Vector3d x(1, 0, 0);
  const Eigen::Vector3d z(0, -std::sin(azimuth), -std::cos(azimuth));
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return r;
}

// Gravity acceleration (I) at Earth-centred position r_ec.
Eigen::Vector3d Gravity(double mu, const Eigen::Vector3d& r_ec) {
  const double r = r_ec.norm();
  return -mu / (r * r * r) * r_ec;
}

// Gravity-gradient torque (B) on a body of central inertia J (B axes) with
// Earth-centred CG position r_B (B axes): 3 mu / r^5 r_B x J r_B.
Eigen::Vector3d GravityGradientTorque(double mu, const Eigen::Vector3d& r_B, const Eigen::Matrix3d& J) {
  const double r = r_B.norm();
  return 3.0 * mu / std::pow(r, 5) * r_B.cross(J * r_B);
}

// Elastic motion of a body point on the cross-section at a station (B axes):
// u = Phi_u eta + (Phi_theta eta) x o, o the point's offset from the axis.
struct PointMotion {
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();      // rad (of the cross-section)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // m/s, relative to B
  Eigen::Vector3d rotation_rate = Eigen::Vector3d::Zero(); // rad/s, relative to B
};

PointMotion MotionAt(const StationModalShape& shape, const Eigen::Vector3d& offset, const Eigen::VectorXd& eta,
                     const Eigen::VectorXd& eta_rate) {
  PointMotion m;
  m.rotation = shape.rotation * eta;
  m.rotation_rate = shape.rotation * eta_rate;
  m.displacement = shape.displacement * eta + m.rotation.cross(offset);
  m.velocity = shape.displacement * eta_rate + m.rotation_rate.cross(offset);
  return m;
}

// Modal force of a force F (B) at a point with axis offset o: (Phi_u - [o]x Phi_theta)^T F.
Eigen::VectorXd PointModalForce(const StationModalShape& shape, const Eigen::Vector3d& offset,
                                const Eigen::Vector3d& force) {
  return BendingModes::GeneralizedForce(shape, force, offset.cross(force));
}

// Piston geometry on the flexible vehicle: the anchor moves with its
// station's cross-section, the attach point with the nozzle on the deformed
// pivot (kane.pivot_deformed(), kane.R_BN_deformed()). Equal to
// ComputePistonKinematics for zero elastic motion.
PistonKinematics FlexiblePistonKinematics(const PistonParams& p, const LvNozzleKane& kane,
                                          const Eigen::Vector3d& pivot, const PointMotion& pivot_motion,
                                          const PointMotion& anchor_motion) {
  PistonKinematics k;
  k.attach_N = p.attach - pivot;
  const Eigen::Vector3d c = kane.R_BN_deformed() * k.attach_N;
  k.attach_B = kane.pivot_deformed() + c;
  const Eigen::Vector3d d = k.attach_B - (p.anchor + anchor_motion.displacement);
  const double length = d.norm();
  k.unit = d / length;
  k.stroke = length - (p.attach - p.anchor).norm();
  const Eigen::Vector3d v_attach = pivot_motion.velocity + pivot_motion.rotation_rate.cross(c) +
                                   kane.R_elastic_pivot() * kane.NozzlePointRelativeVelocity(k.attach_N);
  k.stroke_rate = k.unit.dot(v_attach - anchor_motion.velocity);
  return k;
}

}  // namespace

LaunchVehiclePlant::LaunchVehiclePlant(VehicleCase vehicle) : vehicle_(std::move(vehicle)) {
  Validate();
  slice_aero_ = SliceAerodynamics(vehicle_.aero.slices);
  const GncParams& gnc = vehicle_.gnc;
  const std::array<const TransferFunction*, 3> tfs = {&gnc.pitch, &gnc.yaw, &gnc.roll};
  const std::array<const char*, 3> keys = {"gnc.pitch", "gnc.yaw", "gnc.roll"};
  num_controller_ = 0;
  for (int c = 0; c < 3; ++c) {
    controllers_[c] = Realize(*tfs[c], {vehicle_.source_file, std::nullopt, keys[c]});
    controller_offset_[c] = num_controller_;
    num_controller_ += controllers_[c].order();
  }
  SetUpModes();
  num_states_ = kXCtrl + num_controller_ + 2 * num_modes_;
  num_tangent_ = kDCtrl + num_controller_ + 2 * num_modes_;

  const Eigen::Vector3d pivot(vehicle_.nozzle.pivot_station, 0, 0);
  if (gnc.mixing.size() == 0) {
    mixing_.setZero();
    mixing_.leftCols<2>() = StrokeJacobian(vehicle_.pistons, pivot, Eigen::Vector2d::Zero());
  } else {
    mixing_.setZero();
    mixing_.leftCols(gnc.mixing.cols()) = gnc.mixing;
  }
  R_IL_ = LaunchFrame(vehicle_.launch.azimuth);
  for (int i = 0; i < 2; ++i) motor_mass_[i] = MotorEquivalentMass(vehicle_.pistons[i].motor);

  // Tangent coordinates.
  auto add = [&](std::string name, std::string unit, std::string what) {
    tangent_specs_.push_back({std::move(name), std::move(unit), std::move(what)});
  };
  for (const char* a : {"x", "y", "z"})
    add(std::string("body.pos.") + a, "m", std::string("position of the body origin along ") + a + "_I");
  for (const char* a : {"x", "y", "z"})
    add(std::string("body.vel.") + a, "m/s", std::string("inertial velocity of the body origin along ") + a + "_I");
  for (const char* a : {"x", "y", "z"})
    add(std::string("body.att.") + a, "rad", std::string("attitude error about ") + a + "_B (q = q0 exp(dtheta/2))");
  for (const char* a : {"p", "q", "r"})
    add(std::string("body.rate.") + a, "rad/s", "body rate in B");
  add("nozzle.pitch", "rad", "nozzle angle about y_B");
  add("nozzle.yaw", "rad", "nozzle angle about the pitched z axis");
  add("nozzle.pitch_rate", "rad/s", "nozzle pitch rate");
  add("nozzle.yaw_rate", "rad/s", "nozzle yaw rate");
  add("piston1.motor_pos", "m", "motor-screw position, extension positive");
  add("piston2.motor_pos", "m", "motor-screw position, extension positive");
  add("piston1.motor_rate", "m/s", "motor-screw rate");
  add("piston2.motor_rate", "m/s", "motor-screw rate");
  const std::array<const char*, 3> ch = {"pitch", "yaw", "roll"};
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < controllers_[c].order(); ++k)
      add(std::string("gnc.") + ch[c] + ".x" + std::to_string(k + 1), "1",
          "controller state (controllable canonical form)");
  for (int i = 0; i < num_modes_; ++i)
    add("mode." + mode_names_[i] + ".eta", "sqrt(kg)*m",
        std::string("modal coordinate, ") + std::string(BendingPlaneName(mode_planes_[i])) +
            " plane, mass-normalised");
  for (int i = 0; i < num_modes_; ++i)
    add("mode." + mode_names_[i] + ".eta_rate", "sqrt(kg)*m/s", "modal coordinate rate");
  RegisterSignals();
}

void LaunchVehiclePlant::SetUpModes() {
  const VehicleCase& v = vehicle_;
  has_gyro2_ = std::isfinite(v.imu.gyro2_station);
  if (!v.modes || v.modes->conditions.empty() || v.modes->conditions.front().modes.empty()) return;
  const ModalData& data = *v.modes;
  const std::string source = v.source_file.empty() ? std::string("modes") : v.source_file;
  std::vector<std::string> needed = {"pivot", "piston1.anchor", "piston2.anchor", "imu"};
  if (has_gyro2_) needed.push_back("gyro2");
  for (const std::string& st : needed)
    if (data.StationIndex(st) < 0) {
      std::string known;
      for (const auto& k : data.stations) known += (known.empty() ? "" : ", ") + k;
      throw InputError({v.source_file, std::nullopt, "modes.stations"},
                       "the plant needs the station '" + st + "' (given: " + known + ")");
    }
  modal_ = std::make_shared<const ModalInterpolator>(data, MacOptions{}, source);
  const std::vector<ModeTrack>& tracks = modal_->tracks();
  num_modes_ = static_cast<int>(tracks.size());
  load_stations_ = data.load_stations;
  eta_scale_.resize(num_modes_);
  eta_rate_scale_.resize(num_modes_);
  for (int i = 0; i < num_modes_; ++i) {
    const ModeTrack& tr = tracks[static_cast<std::size_t>(i)];
    mode_names_.push_back(tr.name);
    mode_planes_.push_back(tr.plane);
    // A characteristic eta: 1 mm of elastic displacement at the station that
    // moves most, over every condition; its rate at the mode's frequency.
    double disp = 0, omega = 0;
    for (std::size_t k = 0; k < data.conditions.size(); ++k) {
      const BendingMode& m = data.conditions[k].modes[static_cast<std::size_t>(tr.mode_index[k])];
      disp = std::max(disp, m.displacement.cwiseAbs().maxCoeff());
      omega = std::max(omega, m.omega_rad_s);
    }
    eta_scale_(i) = disp > 0 ? 1e-3 / disp : 1e-3;
    eta_rate_scale_(i) = eta_scale_(i) * std::max(omega, 1.0);
  }
}

BendingModes LaunchVehiclePlant::ModesAt(double t) const {
  if (!modal_) return {};
  return BendingModes(modal_->At(t), modal_->data().stations);
}

void LaunchVehiclePlant::Validate() const {
  const VehicleCase& v = vehicle_;
  auto fail = [&](const std::string& key, const std::string& msg) {
    throw InputError({v.source_file, std::nullopt, key}, msg);
  };
  auto num = [](double d) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", d);
    return std::string(buf);
  };
  if (v.mass.mass.empty()) fail("mass.mass", "missing mass table");
  if (v.mass.cg_station.empty()) fail("mass.cg_station", "missing CG table");
  if (v.mass.inertia.empty()) fail("mass.inertia", "missing inertia table");
  if (v.mass.inertia.dim() != 6)
    fail("mass.inertia", "needs 6 columns (Jxx, Jyy, Jzz, Jxy, Jxz, Jyz), got " +
                             std::to_string(v.mass.inertia.dim()));
  if (v.thrust.thrust.empty()) fail("thrust.thrust", "missing thrust table");
  for (double m : v.mass.mass.y())
    if (!(m > 0)) fail("mass.mass", "must be positive, got " + num(m));
  const NozzleParams& n = v.nozzle;
  if (!(n.mass >= 0)) fail("nozzle.mass", "must be non-negative, got " + num(n.mass));
  if (!(n.inertia_cg.isApprox(n.inertia_cg.transpose())))
    fail("nozzle.inertia_cg", "must be symmetric");
  const double jp = n.inertia_cg(1, 1) + n.mass * n.cg_offset * n.cg_offset;
  const double jy = n.inertia_cg(2, 2) + n.mass * n.cg_offset * n.cg_offset;
  if (!(jp > 0) || !(jy > 0))
    fail("nozzle.inertia_cg", "the nozzle needs inertia about both gimbal axes (pitch " + num(jp) +
                                  ", yaw " + num(jy) + " kg m^2 about the pivot)");
  // LV body = whole vehicle minus nozzle, at every breakpoint of the tables.
  std::set<double> times(v.mass.mass.x().begin(), v.mass.mass.x().end());
  times.insert(v.mass.cg_station.x().begin(), v.mass.cg_station.x().end());
  times.insert(v.mass.inertia.x().begin(), v.mass.inertia.x().end());
  for (double t : times) {
    const LvNozzleMassProperties p = MassPropertiesAt(t);
    if (!(p.lv_mass > 0))
      fail("mass.mass", "whole-vehicle mass at t = " + num(t) + " s does not exceed the nozzle mass");
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(p.lv_inertia);
    if (!(eig.eigenvalues().minCoeff() > 0))
      fail("mass.inertia", "inertia at t = " + num(t) +
                               " s minus the nozzle's is not positive definite (smallest eigenvalue " +
                               num(eig.eigenvalues().minCoeff()) + " kg m^2)");
  }
  for (int i = 0; i < 2; ++i) {
    const PistonParams& p = v.pistons[i];
    const std::string key = "piston" + std::to_string(i + 1);
    if (!(p.rod_stiffness > 0)) fail(key + ".rod_stiffness", "must be positive, got " + num(p.rod_stiffness));
    if (!(p.rod_damping >= 0)) fail(key + ".rod_damping", "must be non-negative, got " + num(p.rod_damping));
    if (!(MotorEquivalentMass(p.motor) > 0))
      fail(key + ".motor", "rotor inertia, screw lead and gear ratio must be positive");
    if (!((p.attach - p.anchor).norm() > 1e-6)) fail(key + ".attach", "coincides with the anchor");
  }
  if (v.aero.enabled && v.aero.slices.empty()) {
    if (!(v.aero.reference_area > 0))
      fail("aero.reference_area", "must be positive, got " + num(v.aero.reference_area));
    if (v.aero.cn_alpha.empty()) fail("aero.cn_alpha", "missing table");
    if (v.aero.ca.empty()) fail("aero.ca", "missing table");
    if (v.aero.cp_station.empty()) fail("aero.cp_station", "missing table");
  }
  if (v.gnc.mixing.size() != 0 && (v.gnc.mixing.rows() != 2 || v.gnc.mixing.cols() < 2 ||
                                   v.gnc.mixing.cols() > 3))
    fail("gnc.mixing", "must be 2 x 2 or 2 x 3 (pistons x channels), got " +
                           std::to_string(v.gnc.mixing.rows()) + " x " + std::to_string(v.gnc.mixing.cols()));
  if (v.gnc.mixing.size() == 0) {
    const Eigen::Matrix2d j =
        StrokeJacobian(v.pistons, Eigen::Vector3d(n.pivot_station, 0, 0), Eigen::Vector2d::Zero());
    if (!(std::abs(j.determinant()) > 1e-9 * j.squaredNorm()))
      fail("gnc.mixing", "no mixing given and the piston geometry cannot steer both axes");
  }
}

void LaunchVehiclePlant::RegisterSignals() {
  SignalRegistry& r = registry_;
  auto add = [&](int expected, std::string name, std::string unit, std::string what) {
    const int id = r.Add(std::move(name), std::move(unit), std::move(what));
    if (id != expected) throw std::logic_error("LaunchVehiclePlant: signal order");
  };
  add(kBodyPitch, "body.pitch", "rad", "Euler pitch wrt the launch frame, about y (R_LB = Ry Rz Rx)");
  add(kBodyYaw, "body.yaw", "rad", "Euler yaw wrt the launch frame, about the pitched z");
  add(kBodyRoll, "body.roll", "rad", "Euler roll wrt the launch frame, about x_B");
  add(kBodyRateP, "body.rate.p", "rad/s", "body rate about x_B");
  add(kBodyRateQ, "body.rate.q", "rad/s", "body rate about y_B");
  add(kBodyRateR, "body.rate.r", "rad/s", "body rate about z_B");
  add(kBodyAltitude, "body.altitude", "m", "geometric altitude of the composite CG above the Earth radius");
  add(kBodySpeed, "body.speed", "m/s", "inertial speed of the composite CG");
  add(kImuPitch, "imu.att.pitch", "rad", "IMU pitch: body attitude turned by the elastic rotation at the IMU (Euler as body.pitch)");
  add(kImuYaw, "imu.att.yaw", "rad", "IMU yaw (as body.yaw, plus the elastic rotation at the IMU)");
  add(kImuRoll, "imu.att.roll", "rad", "IMU roll (as body.roll, plus the elastic rotation at the IMU)");
  add(kImuRateP, "imu.rate.p", "rad/s", "IMU rate about x_B, plus the elastic rotation rate at the IMU");
  add(kImuRateQ, "imu.rate.q", "rad/s", "IMU rate about y_B, plus Phi_theta(imu) eta'");
  add(kImuRateR, "imu.rate.r", "rad/s", "IMU rate about z_B, plus Phi_theta(imu) eta'");
  add(kPitchRef, "gnc.pitch_ref", "rad", "pitch programme");
  add(kYawRef, "gnc.yaw_ref", "rad", "yaw programme");
  add(kRollRef, "gnc.roll_ref", "rad", "roll programme");
  add(kPitchError, "gnc.pitch_error", "rad", "imu.att.pitch - gnc.pitch_ref");
  add(kYawError, "gnc.yaw_error", "rad", "imu.att.yaw - gnc.yaw_ref");
  add(kRollError, "gnc.roll_error", "rad", "imu.att.roll - gnc.roll_ref");
  add(kPitchCmd, "gnc.pitch_cmd", "rad", "nozzle pitch demand (same sign as nozzle.pitch)");
  add(kYawCmd, "gnc.yaw_cmd", "rad", "nozzle yaw demand (same sign as nozzle.yaw)");
  add(kRollCmd, "gnc.roll_cmd", "rad", "roll channel demand");
  add(kPiston1Cmd, "piston1.cmd", "m", "piston 1 stroke command, extension positive");
  add(kPiston2Cmd, "piston2.cmd", "m", "piston 2 stroke command, extension positive");
  for (int i = 0; i < 2; ++i) {
    const std::string p = "piston" + std::to_string(i + 1);
    add(PistonSignal(i, kPos), p + ".pos", "m", "geometric stroke (anchor-attach length - neutral), extension positive");
    add(PistonSignal(i, kRateCmd), p + ".rate_cmd", "m/s", "TVC position-loop rate demand");
    add(PistonSignal(i, kMotorCmd), p + ".motor_cmd", "N", "TVC rate-loop motor force (actuator-loop opening point)");
    add(PistonSignal(i, kForce), p + ".force", "N", "rod force, positive pushing anchor and attach apart");
    add(PistonSignal(i, kMotorPos), p + ".motor_pos", "m", "motor-screw position, extension positive");
  }
  add(kNozzlePitch, "nozzle.pitch", "rad", "nozzle angle about y_B; positive gives a negative moment about y_B");
  add(kNozzleYaw, "nozzle.yaw", "rad", "nozzle angle about the pitched z; positive gives a negative moment about z_B");
  add(kNozzlePitchRate, "nozzle.pitch_rate", "rad/s", "nozzle pitch rate");
  add(kNozzleYawRate, "nozzle.yaw_rate", "rad/s", "nozzle yaw rate");
  add(kWindDistY, "wind.disturbance.y", "m/s", "air velocity added along y_I (east); input point");
  add(kWindDistZ, "wind.disturbance.z", "m/s", "air velocity added along z_I (north); input point");
  add(kGustAmplitude, "wind.gust.amplitude", "m/s", "1-cosine gust amplitude (case value)");
  add(kWindSpeed, "wind.speed", "m/s", "air speed over ground at the CG altitude (profile + gust + disturbance)");
  add(kAlpha, "aero.alpha", "rad", "angle of attack atan2(w, u), air-relative CG velocity in B");
  add(kBeta, "aero.beta", "rad", "sideslip atan2(v, u)");
  add(kMach, "aero.mach", "1", "Mach number");
  add(kDynamicPressure, "aero.dynamic_pressure", "Pa", "1/2 rho V^2");
  add(kThrust, "thrust.force", "N", "delivered thrust along the nozzle axis");
  add(kHingeFx, "nozzle.hinge_force.x", "N", "force of the LV on the nozzle at the pivot, x_B");
  add(kHingeFy, "nozzle.hinge_force.y", "N", "force of the LV on the nozzle at the pivot, y_B");
  add(kHingeFz, "nozzle.hinge_force.z", "N", "force of the LV on the nozzle at the pivot, z_B");
  add(kHingeTx, "nozzle.hinge_torque.x", "N*m", "torque of the LV on the nozzle about the pivot, x_B");
  add(kHingeTy, "nozzle.hinge_torque.y", "N*m", "torque of the LV on the nozzle about the pivot, y_B");
  add(kHingeTz, "nozzle.hinge_torque.z", "N*m", "torque of the LV on the nozzle about the pivot, z_B");
  if (r.size() != kNumSignals) throw std::logic_error("LaunchVehiclePlant: signal count");
  slice_signal_base_ = r.size();
  for (const AeroSliceParams& s : slice_aero_.slices()) {
    r.Add(s.name + ".alpha_local", "rad",
          "local angle of attack atan2(w, u) of the slice's air-relative velocity in its (deflected) frame");
    r.Add(s.name + ".beta_local", "rad", "local sideslip atan2(v, u) of the slice");
  }
  mode_signal0_ = r.size();
  for (int i = 0; i < num_modes_; ++i)
    r.Add("mode." + mode_names_[i] + ".eta", "sqrt(kg)*m",
          std::string("modal coordinate (") + std::string(BendingPlaneName(mode_planes_[i])) +
              " plane, mass-normalised)");
  gyro2_signal0_ = r.size();
  if (has_gyro2_) {
    r.Add("gyro2.rate.p", "rad/s", "second gyro: body rate about x_B plus the elastic rotation rate at gyro2");
    r.Add("gyro2.rate.q", "rad/s", "second gyro: about y_B, plus Phi_theta(gyro2) eta'");
    r.Add("gyro2.rate.r", "rad/s", "second gyro: about z_B, plus Phi_theta(gyro2) eta'");
  }
  load_signal0_ = r.size();
  for (const std::string& st : load_stations_) {
    r.Add("load." + st + ".bending_moment.y", "N*m",
          "bending moment about y_B (pitch-plane modes, mode-displacement method, modal-data sign)");
    r.Add("load." + st + ".bending_moment.z", "N*m",
          "bending moment about z_B (yaw-plane modes, mode-displacement method, modal-data sign)");
  }
  r.AddGroup("gnc.piston_cmd", {kPiston1Cmd, kPiston2Cmd});
  r.AddGroup("gnc.channel_cmd", {kPitchCmd, kYawCmd, kRollCmd});
  r.AddGroup("wind.disturbance", {kWindDistY, kWindDistZ});
}

StateBlock LaunchVehiclePlant::controller(int channel) const {
  const int n = controllers_.at(channel).order();
  return {kXCtrl + controller_offset_[channel], n, kDCtrl + controller_offset_[channel], n};
}

int LaunchVehiclePlant::signal(std::string_view name) const {
  if (auto id = registry_.Find(name)) return *id;
  return registry_.Resolve(name).front();  // throws InputError for unknown names
}

Eigen::Vector3d LaunchVehiclePlant::CompositeCgAt(double t) const {
  return {vehicle_.mass.cg_station(t), vehicle_.mass.cg_y(t), vehicle_.mass.cg_z(t)};
}

LvNozzleMassProperties LaunchVehiclePlant::MassPropertiesAt(double t) const {
  const NozzleParams& n = vehicle_.nozzle;
  LvNozzleMassProperties p;
  const double M = vehicle_.mass.mass(t);
  const Eigen::Vector3d c = CompositeCgAt(t);
  const Eigen::Matrix3d Jc = InertiaTensor(vehicle_.mass.inertia(t));
  p.pivot = {n.pivot_station, 0, 0};
  p.nozzle_mass = n.mass;
  p.nozzle_cg_offset = n.cg_offset;
  p.nozzle_inertia = n.inertia_cg;
  const Eigen::Vector3d r_n0 = p.pivot + Eigen::Vector3d(-n.cg_offset, 0, 0);  // undeflected
  p.lv_mass = M - n.mass;
  p.lv_cg = p.lv_mass > 0 ? Eigen::Vector3d((M * c - n.mass * r_n0) / p.lv_mass) : c;
  p.lv_inertia = Jc - n.inertia_cg - n.mass * ParallelAxis(r_n0 - c) - p.lv_mass * ParallelAxis(p.lv_cg - c);
  return p;
}

Eigen::VectorXd LaunchVehiclePlant::StateFrom(const InitialStateParams& init) const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(num_states_);
  x.segment<3>(kXPos) = init.position;
  x.segment<3>(kXVel) = init.velocity;
  const Eigen::Matrix3d R_IB = R_IL_ * RotationFromPitchYawRoll(init.pitch, init.yaw, init.roll);
  x.segment<4>(kXQuat) = WxyzFromQuaternion(Eigen::Quaterniond(R_IB).normalized());
  x.segment<3>(kXRate) = init.body_rate;
  const Eigen::Vector2d delta(vehicle_.nozzle.neutral_pitch, vehicle_.nozzle.neutral_yaw);
  x.segment<2>(kXNoz) = delta;
  const Eigen::Vector3d pivot(vehicle_.nozzle.pivot_station, 0, 0);
  for (int i = 0; i < 2; ++i)
    x(kXMotor + i) =
        ComputePistonKinematics(vehicle_.pistons[i], pivot, delta, Eigen::Vector2d::Zero()).stroke;
  return x;
}

Eigen::VectorXd LaunchVehiclePlant::tangent_scale(const Eigen::VectorXd& x) const {
  Eigen::VectorXd s(num_tangent_);
  s.segment<3>(0).setConstant(1.0);     // m
  s.segment<3>(3).setConstant(0.1);     // m/s
  s.segment<3>(6).setConstant(1e-3);    // rad
  s.segment<3>(9).setConstant(1e-3);    // rad/s
  s.segment<2>(12).setConstant(1e-3);   // rad
  s.segment<2>(14).setConstant(1e-2);   // rad/s
  s.segment<2>(16).setConstant(1e-3);   // m
  s.segment<2>(18).setConstant(1e-2);   // m/s
  s.segment(kDCtrl, num_controller_).setConstant(1e-3);
  if (num_modes_ > 0) {
    s.segment(kModalDx(), num_modes_) = eta_scale_;
    s.segment(kModalDx() + num_modes_, num_modes_) = eta_rate_scale_;
  }
  // Positions and velocities far from zero: relative size.
  for (int i = 0; i < 6; ++i) s(i) = std::max(s(i), 1e-6 * std::abs(x(i)));
  return s;
}

Eigen::VectorXd LaunchVehiclePlant::Retract(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) const {
  Eigen::VectorXd y(num_states_);
  y.head<6>() = x.head<6>() + dx.head<6>();
  const Eigen::Quaterniond q = QuaternionFromWxyz(x.segment<4>(kXQuat)).normalized();
  y.segment<4>(kXQuat) = WxyzFromQuaternion(q * QuaternionExp(dx.segment<3>(kDAtt)));
  y.segment(kXRate, num_states_ - kXRate) = x.segment(kXRate, num_states_ - kXRate) +
                                             dx.segment(kDAtt + 3, num_tangent_ - kDAtt - 3);
  return y;
}

Eigen::VectorXd LaunchVehiclePlant::Local(const Eigen::VectorXd& x0, const Eigen::VectorXd& x1) const {
  Eigen::VectorXd d(num_tangent_);
  d.head<6>() = x1.head<6>() - x0.head<6>();
  const Eigen::Quaterniond q0 = QuaternionFromWxyz(x0.segment<4>(kXQuat)).normalized();
  const Eigen::Quaterniond q1 = QuaternionFromWxyz(x1.segment<4>(kXQuat)).normalized();
  d.segment<3>(kDAtt) = QuaternionLog(q0.conjugate() * q1);
  d.segment(kDAtt + 3, num_tangent_ - kDAtt - 3) =
      x1.segment(kXRate, num_states_ - kXRate) - x0.segment(kXRate, num_states_ - kXRate);
  return d;
}

void LaunchVehiclePlant::Evaluate(double t, const Eigen::VectorXd& x, const SignalInjection* injection,
                                  SignalValues* values, Eigen::VectorXd* xdot) const {
  if (x.size() != num_states_)
    throw std::logic_error("LaunchVehiclePlant::Evaluate: state has " + std::to_string(x.size()) +
                           " entries, expected " + std::to_string(num_states_));
  if (xdot->size() != num_states_) xdot->resize(num_states_);
  values->Reset(registry_, injection);
  auto route = [values](int id, double v) { return values->Route(id, v); };
  const VehicleCase& vc = vehicle_;

  // --- State ---
  const Eigen::Vector3d r = x.segment<3>(kXPos);
  const Eigen::Vector3d v = x.segment<3>(kXVel);
  const Eigen::Quaterniond q_raw = QuaternionFromWxyz(x.segment<4>(kXQuat));
  const Eigen::Quaterniond q = q_raw.normalized();
  const Eigen::Matrix3d R_IB = q.toRotationMatrix();
  const Eigen::Vector3d w = x.segment<3>(kXRate);
  const Eigen::Vector2d delta = x.segment<2>(kXNoz);
  const Eigen::Vector2d delta_rate = x.segment<2>(kXNozRate);
  const Eigen::Vector2d s_m = x.segment<2>(kXMotor);
  const Eigen::Vector2d s_m_rate = x.segment<2>(kXMotorRate);

  // --- 1. Body kinematics ---
  const Eigen::Vector3d euler = PitchYawRoll(R_IL_.transpose() * R_IB);
  route(kBodyPitch, euler(0));
  route(kBodyYaw, euler(1));
  route(kBodyRoll, euler(2));
  route(kBodyRateP, w(0));
  route(kBodyRateQ, w(1));
  route(kBodyRateR, w(2));
  const Eigen::Vector3d earth_centre_to_site(vc.earth.radius + vc.launch.site_altitude, 0, 0);
  const Eigen::Vector3d cg_c = CompositeCgAt(t);
  const Eigen::Vector3d r_cg_ec = earth_centre_to_site + r + R_IB * cg_c;
  const double altitude = r_cg_ec.norm() - vc.earth.radius;
  const Eigen::Vector3d v_cg = v + R_IB * w.cross(cg_c);
  route(kBodyAltitude, altitude);
  route(kBodySpeed, v_cg.norm());

  // --- 1b. Bending modes at t: coordinates, rates, shapes at the stations ---
  const int nm = num_modes_;
  const Eigen::VectorXd eta = x.segment(kModalX(), nm);
  const Eigen::VectorXd eta_rate = x.segment(kModalX() + nm, nm);
  const BendingModes modes = ModesAt(t);
  const Eigen::Vector3d pivot_point(vc.nozzle.pivot_station, 0, 0);
  PointMotion pivot_motion;
  std::array<PointMotion, 2> anchor_motion;
  if (nm > 0) {
    pivot_motion = MotionAt(modes.At("pivot"), Eigen::Vector3d::Zero(), eta, eta_rate);
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector3d& a = vc.pistons[i].anchor;
      anchor_motion[i] = MotionAt(modes.At(i == 0 ? "piston1.anchor" : "piston2.anchor"),
                                  Eigen::Vector3d(0, a.y(), a.z()), eta, eta_rate);
    }
    for (int i = 0; i < nm; ++i) route(mode_signal0_ + i, eta(i));
  }

  // --- 2. IMU: the body turned by the elastic rotation of its station ---
  Eigen::Vector3d imu_euler = euler, imu_rate = w;
  if (nm > 0) {
    const PointMotion im = MotionAt(modes.At("imu"), Eigen::Vector3d::Zero(), eta, eta_rate);
    imu_euler = PitchYawRoll(R_IL_.transpose() * R_IB * QuaternionExp(im.rotation).toRotationMatrix());
    imu_rate = w + im.rotation_rate;
  }
  const Eigen::Vector3d imu_att(route(kImuPitch, imu_euler(0)), route(kImuYaw, imu_euler(1)),
                                route(kImuRoll, imu_euler(2)));
  route(kImuRateP, imu_rate(0));
  route(kImuRateQ, imu_rate(1));
  route(kImuRateR, imu_rate(2));
  if (has_gyro2_) {
    Eigen::Vector3d g2 = w;
    if (nm > 0) g2 += MotionAt(modes.At("gyro2"), Eigen::Vector3d::Zero(), eta, eta_rate).rotation_rate;
    for (int k = 0; k < 3; ++k) route(gyro2_signal0_ + k, g2(k));
  }

  // --- 3. GNC ---
  const GncParams& gnc = vc.gnc;
  const Eigen::Vector3d ref(route(kPitchRef, gnc.pitch_programme(t)), route(kYawRef, gnc.yaw_programme(t)),
                            route(kRollRef, gnc.roll_programme(t)));
  Eigen::Vector3d channel_cmd;
  const std::array<int, 3> err_id = {kPitchError, kYawError, kRollError};
  const std::array<int, 3> cmd_id = {kPitchCmd, kYawCmd, kRollCmd};
  for (int c = 0; c < 3; ++c) {
    const double e = route(err_id[c], imu_att(c) - ref(c));
    const SisoStateSpace& ss = controllers_[c];
    const int n = ss.order();
    const int off = kXCtrl + controller_offset_[c];
    double y = 0;
    if (gnc.enabled) {
      if (n > 0) {
        const Eigen::VectorXd xc = x.segment(off, n);
        y = ss.C.dot(xc) + ss.D * e;
        xdot->segment(off, n) = ss.A * xc + ss.B * e;
      } else {
        y = ss.D * e;
      }
    } else if (n > 0) {
      xdot->segment(off, n).setZero();
    }
    channel_cmd(c) = route(cmd_id[c], y);
  }

  // --- 4. Mixing to the piston commands ---
  const Eigen::Vector2d mixed = mixing_ * channel_cmd;
  const Eigen::Vector2d piston_cmd(route(kPiston1Cmd, mixed(0)), route(kPiston2Cmd, mixed(1)));

  // --- 5. Pistons: geometry, TVC small loop, rod force ---
  LvNozzleMassProperties mass = MassPropertiesAt(t);
  LvNozzleMotion motion;
  motion.R_IB = R_IB;
  motion.velocity_I = v;
  motion.omega = w;
  motion.delta = delta;
  motion.delta_rate = delta_rate;
  LvModalState modal_state;
  if (nm > 0) {
    const StationModalShape& ps = modes.At("pivot");
    modal_state.pivot_displacement = ps.displacement;
    modal_state.pivot_rotation = ps.rotation;
    modal_state.omega = modes.omega_rad_s();
    modal_state.zeta = modes.damping_ratio();
    modal_state.eta = eta;
    modal_state.eta_rate = eta_rate;
  }
  LvNozzleKane kane(mass, motion, nm > 0 ? &modal_state : nullptr);

  Eigen::Vector2d motor_accel;
  for (int i = 0; i < 2; ++i) {
    const PistonParams& p = vc.pistons[i];
    const PistonKinematics k =
        nm > 0 ? FlexiblePistonKinematics(p, kane, mass.pivot, pivot_motion, anchor_motion[i])
               : ComputePistonKinematics(p, mass.pivot, delta, delta_rate);
    const double pos = route(PistonSignal(i, kPos), k.stroke);
    const double cmd = Saturate(piston_cmd(i), p.loop.stroke_limit);
    const double rate_cmd =
        route(PistonSignal(i, kRateCmd), Saturate(p.loop.position_gain * (cmd - pos), p.loop.rate_limit));
    const double motor_force = route(PistonSignal(i, kMotorCmd),
                                     Saturate(p.loop.rate_gain * (rate_cmd - s_m_rate(i)), p.motor.force_limit));
    const double force = route(PistonSignal(i, kForce), p.rod_stiffness * (s_m(i) - k.stroke) +
                                                            p.rod_damping * (s_m_rate(i) - k.stroke_rate));
    route(PistonSignal(i, kMotorPos), s_m(i));
    motor_accel(i) = (motor_force - force - p.motor.viscous * s_m_rate(i)) / motor_mass_[i];
    kane.AddForceOnNozzle(k.attach_N, force * k.unit);
    if (nm > 0) {
      // Reaction at the deformed anchor, and its modal force.
      kane.AddForceOnLv(p.anchor + anchor_motion[i].displacement, -force * k.unit);
      kane.AddModalForce(PointModalForce(modes.At(i == 0 ? "piston1.anchor" : "piston2.anchor"),
                                         Eigen::Vector3d(0, p.anchor.y(), p.anchor.z()), -force * k.unit));
    } else {
      kane.AddForceOnLv(p.anchor, -force * k.unit);
    }
  }

  // --- 6. Nozzle outputs and pivot spring/damper ---
  route(kNozzlePitch, delta(0));
  route(kNozzleYaw, delta(1));
  route(kNozzlePitchRate, delta_rate(0));
  route(kNozzleYawRate, delta_rate(1));
  const NozzleParams& nz = vc.nozzle;
  kane.AddJointTorque({-nz.stiffness_pitch * (delta(0) - nz.neutral_pitch) - nz.damping_pitch * delta_rate(0),
                       -nz.stiffness_yaw * (delta(1) - nz.neutral_yaw) - nz.damping_yaw * delta_rate(1)});

  // --- 7. Environment and aerodynamics ---
  const AtmosphereSample air = vc.environment.atmosphere.At(altitude);
  const WindField& wind = vc.environment.wind;
  const double gust_case = wind.gust() ? wind.gust()->amplitude_m_s : 0.0;
  const double dist_y = route(kWindDistY, 0.0);
  const double dist_z = route(kWindDistZ, 0.0);
  const double gust_amp = route(kGustAmplitude, gust_case);
  // Air velocity (I) at a geometric altitude: profile + disturbance inputs + scaled gust.
  auto wind_at = [&](double h) {
    Eigen::Vector3d w_I = wind.ProfileVelocityInertial(h) + Eigen::Vector3d(0, dist_y, dist_z);
    if (wind.gust()) {
      GustParams unit = *wind.gust();
      unit.amplitude_m_s = 1.0;
      w_I += gust_amp * OneCosineGustSpeed(unit, h) * WindVelocityFromDirection(1.0, unit.direction_deg);
    }
    return w_I;
  };
  const Eigen::Vector3d wind_I = wind_at(altitude);
  route(kWindSpeed, wind_I.norm());
  const Eigen::Vector3d v_air = R_IB.transpose() * (v_cg - wind_I);  // B
  const double airspeed = v_air.norm();
  const double u_reg = std::hypot(v_air.x(), kAirspeedFloor);
  route(kAlpha, std::atan2(v_air.z(), u_reg));
  route(kBeta, std::atan2(v_air.y(), u_reg));
  const double mach = airspeed / air.speed_of_sound_m_s;
  route(kMach, mach);
  route(kDynamicPressure, 0.5 * air.density_kg_m3 * airspeed * airspeed);
  if (!slice_aero_.empty()) {
    // Slice aerodynamics (models/slice_aerodynamics.h): each slice in its
    // local flow (rigid translation and rotation, wind at its altitude),
    // its load applied where it acts. With bending modes each slice moves
    // with its station's cross-section (elastic displacement, slope and
    // velocity from the modal shapes of the stations named like the slices),
    // its load acts at the deformed point and reaches the modes through
    // the virtual work of the slice loads.
    SliceFlowInput flow;
    flow.R_IB = R_IB;
    flow.velocity_I = v;
    flow.omega_B = w;
    flow.origin_from_earth_centre_I = earth_centre_to_site + r;
    flow.earth_radius = vc.earth.radius;
    flow.density_kg_m3 = air.density_kg_m3;
    flow.speed_of_sound_m_s = air.speed_of_sound_m_s;
    flow.wind_I = wind_at;
    const std::vector<SliceElasticState> slice_elastic =
        nm > 0 ? slice_aero_.ElasticStates(modes, eta, eta_rate) : std::vector<SliceElasticState>{};
    const SliceAeroLoads slice_loads = slice_aero_.Evaluate(flow, cg_c, slice_elastic);
    for (int i = 0; i < slice_aero_.size(); ++i) {
      const SliceLoad& sl = slice_loads.slices[i];
      route(slice_signal_base_ + 2 * i, sl.alpha_local);
      route(slice_signal_base_ + 2 * i + 1, sl.beta_local);
      if (!vc.aero.enabled) continue;
      kane.AddForceOnLv(sl.point_B, sl.force_B);
      kane.AddTorqueOnLv(sl.moment_B);
    }
    if (nm > 0 && vc.aero.enabled) kane.AddModalForce(slice_aero_.GeneralizedForce(modes, slice_loads));
  } else if (vc.aero.enabled) {
    const AeroParams& a = vc.aero;
    const double k = 0.5 * air.density_kg_m3 * a.reference_area * airspeed;
    const Eigen::Vector3d force(-k * a.ca(mach) * v_air.x(), -k * a.cn_alpha(mach) * v_air.y(),
                                -k * a.cn_alpha(mach) * v_air.z());
    kane.AddForceOnLv(Eigen::Vector3d(a.cp_station(mach), 0, 0), force);
  }
  // Aerodynamic generalised forces: a slice's elastic state comes from
  // MotionAt-equivalent shapes (SliceAerodynamics::ElasticStates) and its
  // modal force from SliceAerodynamics::GeneralizedForce; other distributed
  // loads add theirs with kane.AddModalForce. The whole-vehicle model acts on
  // the rigid coordinates only.

  // --- 8. Thrust at the pivot along the (deflected, misaligned) nozzle axis ---
  const double thrust = route(kThrust, std::max(0.0, vc.thrust.thrust(t) - air.pressure_Pa * vc.thrust.exit_area));
  const Eigen::Vector3d thrust_N =
      RotY(vc.thrust.misalignment_pitch) * RotZ(vc.thrust.misalignment_yaw) * Eigen::Vector3d(thrust, 0, 0);
  // R_BN_deformed = R_el R_BN: the thrust follows the elastic slope at the pivot.
  kane.AddForceAtPivot(kane.R_BN_deformed() * thrust_N);

  // --- Gravity (central field) and gravity-gradient torques ---
  if (vc.earth.gravity) {
    const Eigen::Vector3d r_b_ec = earth_centre_to_site + r + R_IB * mass.lv_cg;
    const Eigen::Vector3d r_n_ec = earth_centre_to_site + r + R_IB * kane.nozzle_cg();
    kane.AddForceOnLv(mass.lv_cg, R_IB.transpose() * (mass.lv_mass * Gravity(vc.earth.mu, r_b_ec)));
    kane.AddNozzleWeight(R_IB.transpose() * (mass.nozzle_mass * Gravity(vc.earth.mu, r_n_ec)));
    if (vc.earth.gravity_gradient) {
      kane.AddTorqueOnLv(GravityGradientTorque(vc.earth.mu, R_IB.transpose() * r_b_ec, mass.lv_inertia));
      const Eigen::Matrix3d J_n_B = kane.R_BN() * mass.nozzle_inertia * kane.R_BN().transpose();
      kane.AddTorqueOnNozzle(GravityGradientTorque(vc.earth.mu, R_IB.transpose() * r_n_ec, J_n_B));
    }
  }

  // --- 9. Coupled solution and pivot reaction ---
  const MassMatrixFormulation formulation = vc.model.formulation == ModelParams::Formulation::kDense
                                                 ? MassMatrixFormulation::kDense
                                                 : MassMatrixFormulation::kSchur;
  const LvNozzleAcceleration acc =
      nz.clamped ? kane.SolvePrescribedNozzle(Eigen::Vector2d::Zero()) : kane.Solve(formulation);
  const HingeReaction hinge = kane.Reaction(acc);
  route(kHingeFx, hinge.force.x());
  route(kHingeFy, hinge.force.y());
  route(kHingeFz, hinge.force.z());
  route(kHingeTx, hinge.torque.x());
  route(kHingeTy, hinge.torque.y());
  route(kHingeTz, hinge.torque.z());

  // --- State derivative ---
  xdot->segment<3>(kXPos) = v;
  xdot->segment<3>(kXVel) = acc.velocity_dot_I;
  // q' = 1/2 q (x) (0, w), on the stored (not renormalised) quaternion.
  const Eigen::Quaterniond qw(0, w.x(), w.y(), w.z());
  const Eigen::Quaterniond qd = q_raw * qw;
  xdot->segment<4>(kXQuat) = 0.5 * WxyzFromQuaternion(qd);
  xdot->segment<3>(kXRate) = acc.omega_dot;
  if (nz.clamped) {
    xdot->segment<2>(kXNoz).setZero();
  } else {
    xdot->segment<2>(kXNoz) = delta_rate;
  }
  xdot->segment<2>(kXNozRate) = acc.delta_ddot;
  xdot->segment<2>(kXMotor) = s_m_rate;
  xdot->segment<2>(kXMotorRate) = motor_accel;
  if (nm > 0) {
    xdot->segment(kModalX(), nm) = eta_rate;
    xdot->segment(kModalX() + nm, nm) = acc.eta_ddot;
  }

  // --- 10. Bending moments by the mode-displacement method ---
  if (nm > 0 && !load_stations_.empty()) {
    for (std::size_t l = 0; l < load_stations_.size(); ++l) {
      double my = 0, mz = 0;
      for (int i = 0; i < nm; ++i) {
        const BendingMode& m = modes.condition().modes[static_cast<std::size_t>(i)];
        const double bm = m.bending_moment.size() > static_cast<Eigen::Index>(l) ? m.bending_moment(l) * eta(i) : 0.0;
        (m.plane == BendingPlane::kPitch ? my : mz) += bm;
      }
      route(load_signal0_ + 2 * static_cast<int>(l), my);
      route(load_signal0_ + 2 * static_cast<int>(l) + 1, mz);
    }
  }
}

}  // namespace lvlin
