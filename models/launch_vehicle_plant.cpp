#include "models/launch_vehicle_plant.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>
#include <string>

#include "lib/errors.h"
#include "lib/modal_data.h"
#include "models/launch_vehicle_plant_steps.h"
#include "models/piston.h"
#include "models/rotation.h"

namespace lvlin {

// ------------------------------------------------------------ pure steps
namespace plant_steps {

PointMotion MotionAt(const StationModalShape& shape, const Eigen::Vector3d& offset, const Eigen::VectorXd& eta,
                     const Eigen::VectorXd& eta_rate) {
  PointMotion m;
  m.rotation = shape.rotation * eta;
  m.rotation_rate = shape.rotation * eta_rate;
  m.displacement = shape.displacement * eta + m.rotation.cross(offset);
  m.velocity = shape.displacement * eta_rate + m.rotation_rate.cross(offset);
  return m;
}

Eigen::Vector3d AxialNormalAeroForce(double density_kg_m3, double reference_area_m2, double airspeed_m_s,
                                     const Eigen::Vector3d& v_air_B, double ca, double cn_alpha) {
  const double k = 0.5 * density_kg_m3 * reference_area_m2 * airspeed_m_s;
  return {-k * ca * v_air_B.x(), -k * cn_alpha * v_air_B.y(), -k * cn_alpha * v_air_B.z()};
}

double NetThrust(double vacuum_thrust_N, double pressure_Pa, double exit_area_m2) {
  return std::max(0.0, vacuum_thrust_N - pressure_Pa * exit_area_m2);
}

Eigen::Vector3d ThrustInNozzleAxes(double thrust_N, double misalignment_pitch, double misalignment_yaw) {
  return RotY(misalignment_pitch) * RotZ(misalignment_yaw) * Eigen::Vector3d(thrust_N, 0, 0);
}

Eigen::Vector3d Gravity(double mu, const Eigen::Vector3d& r_ec) {
  const double r = r_ec.norm();
  return -mu / (r * r * r) * r_ec;
}

Eigen::Vector3d GravityGradientTorque(double mu, const Eigen::Vector3d& r_B, const Eigen::Matrix3d& J) {
  const double r = r_B.norm();
  return 3.0 * mu / std::pow(r, 5) * r_B.cross(J * r_B);
}

Eigen::Vector2d ModeDisplacementMoments(const ModalCondition& condition, const Eigen::VectorXd& eta,
                                        std::size_t l) {
  double my = 0, mz = 0;
  for (Eigen::Index i = 0; i < eta.size(); ++i) {
    const BendingMode& m = condition.modes[static_cast<std::size_t>(i)];
    const double bm = m.bending_moment.size() > static_cast<Eigen::Index>(l) ? m.bending_moment(l) * eta(i) : 0.0;
    (m.plane == BendingPlane::kPitch ? my : mz) += bm;
  }
  return {my, mz};
}

}  // namespace plant_steps

namespace {

using plant_steps::Gravity;
using plant_steps::GravityGradientTorque;
using plant_steps::MotionAt;
using plant_steps::PointMotion;

// Signal ids: registered in this order, so the enumerator is the id. The
// vehicle-wide signals first; then 2K piston commands (kFirstCmd on), per
// nozzle the piston blocks and the nozzle angles (NozzleSignal0), the wind
// and air data (WindSignal0, enum WindSig), per nozzle thrust and hinge
// loads (ThrustSignal0, enum ThrustSig). K = 1 gives the single-nozzle ids.
enum Sig : int {
  kBodyPitch, kBodyYaw, kBodyRoll, kBodyRateP, kBodyRateQ, kBodyRateR, kBodyAltitude, kBodySpeed,
  kImuPitch, kImuYaw, kImuRoll, kImuRateP, kImuRateQ, kImuRateR,
  kPitchRef, kYawRef, kRollRef, kPitchError, kYawError, kRollError, kPitchCmd, kYawCmd, kRollCmd,
  kFirstCmd
};
enum PistonSig : int { kPos, kRateCmd, kMotorCmd, kForce, kMotorPos, kPerPiston };
enum NozzleSig : int { kNozzlePitch = 2 * kPerPiston, kNozzleYaw, kNozzlePitchRate, kNozzleYawRate, kPerNozzle };
enum WindSig : int { kWindDistY, kWindDistZ, kGustAmplitude, kWindSpeed, kAlpha, kBeta, kMach, kDynamicPressure, kNumWind };
enum ThrustSig : int { kThrust, kHingeFx, kHingeFy, kHingeFz, kHingeTx, kHingeTy, kHingeTz, kPerThrust };

// State offsets (see the header's table); nozzle k's blocks at + 8k.
constexpr int kXPos = 0, kXVel = 3, kXQuat = 6, kXRate = 10, kXNoz = 13, kXNozRate = 15,
              kXMotor = 17, kXMotorRate = 19, kXPerNozzle = 8;
constexpr int kDAtt = 6;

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

// Modal force of a force F (B) at a point with axis offset o: (Phi_u - [o]x Phi_theta)^T F.
Eigen::VectorXd PointModalForce(const StationModalShape& shape, const Eigen::Vector3d& offset,
                                const Eigen::Vector3d& force) {
  return BendingModes::GeneralizedForce(shape, force, offset.cross(force));
}

// Piston geometry on the flexible vehicle: the anchor moves with its
// station's cross-section, the attach point with the nozzle on the deformed
// pivot (kane.pivot_deformed(), kane.R_BN_deformed()). Equal to
// ComputePistonKinematics for zero elastic motion.
PistonKinematics FlexiblePistonKinematics(const PistonParams& p, const LvNozzleKane& kane, int nozzle,
                                          const Eigen::Vector3d& pivot, const PointMotion& pivot_motion,
                                          const PointMotion& anchor_motion) {
  PistonKinematics k;
  k.attach_N = p.attach - pivot;
  const Eigen::Vector3d c = kane.R_BN_deformed(nozzle) * k.attach_N;
  k.attach_B = kane.pivot_deformed(nozzle) + c;
  const Eigen::Vector3d d = k.attach_B - (p.anchor + anchor_motion.displacement);
  const double length = d.norm();
  k.unit = d / length;
  k.stroke = length - (p.attach - p.anchor).norm();
  const Eigen::Vector3d v_attach = pivot_motion.velocity + pivot_motion.rotation_rate.cross(c) +
                                   kane.R_elastic_pivot(nozzle) * kane.NozzlePointRelativeVelocity(k.attach_N, nozzle);
  k.stroke_rate = k.unit.dot(v_attach - anchor_motion.velocity);
  return k;
}

}  // namespace

int LaunchVehiclePlant::CmdSignal(int k, int piston) const { return kFirstCmd + 2 * k + piston; }
int LaunchVehiclePlant::NozzleSignal0(int k) const { return kFirstCmd + 2 * num_nozzles() + kPerNozzle * k; }
int LaunchVehiclePlant::WindSignal0() const { return NozzleSignal0(num_nozzles()); }
int LaunchVehiclePlant::ThrustSignal0(int k) const { return WindSignal0() + kNumWind + kPerThrust * k; }

Eigen::Vector3d LaunchVehiclePlant::pivot(int k) const {
  const NozzleParams& n = nozzle_assembly(k).nozzle;
  return {n.pivot_station, n.pivot_y, n.pivot_z};
}

bool LaunchVehiclePlant::has_roll_authority() const { return mixing_.col(2).cwiseAbs().maxCoeff() > 0; }

bool LaunchVehiclePlant::nozzles_clamped() const {
  for (const NozzleAssemblyParams& a : assemblies_)
    if (a.nozzle.clamped) return true;
  return false;
}

LaunchVehiclePlant::LaunchVehiclePlant(VehicleCase vehicle) : vehicle_(std::move(vehicle)) {
  if (vehicle_.nozzles.empty()) {
    NozzleAssemblyParams a;
    a.nozzle = vehicle_.nozzle;
    a.thrust = vehicle_.thrust;
    a.pistons = vehicle_.pistons;
    assemblies_.push_back(std::move(a));
    prefixes_.push_back("");
  } else {
    assemblies_ = vehicle_.nozzles;
    for (const NozzleAssemblyParams& a : assemblies_) prefixes_.push_back(a.name + ".");
  }
  Validate();
  slice_aero_ = SliceAerodynamics(vehicle_.aero.slices);
  const GncParams& gnc = vehicle_.gnc;
  const std::array<const char*, 3> keys = {"gnc.pitch", "gnc.yaw", "gnc.roll"};
  static std::atomic<std::uint64_t> next_controllers_id{1};
  controllers_id_ = next_controllers_id++;
  num_controller_ = 0;
  for (int c = 0; c < 3; ++c) {
    const GncChannel& ch = gnc.channel(c);
    const InputLocation where{vehicle_.source_file, std::nullopt, keys[c]};
    ch.CheckedOrder(where);
    controllers_[c] = Realize(ch.At(ch.scheduled() ? ch.knots().front() : 0.0), where);
    controller_scale_[c] = BalancingScale(controllers_[c]);
    controller_offset_[c] = num_controller_;
    num_controller_ += controllers_[c].order();
  }
  SetUpModes();
  const int K = num_nozzles();
  for (int k = 0; k < K; ++k)
    for (const PistonParams& p : nozzle_assembly(k).pistons)
      integral_index_.push_back(p.loop.integral_gain > 0 ? num_integrals_++ : -1);
  num_states_ = CtrlX() + num_controller_ + 2 * num_modes_ + num_integrals_;
  num_tangent_ = CtrlDx() + num_controller_ + 2 * num_modes_ + num_integrals_;

  mixing_ = Eigen::MatrixXd::Zero(2 * K, 3);
  if (gnc.mixing.size() == 0) {
    // Per nozzle: its stroke Jacobian applied to the angle demand of each
    // channel; roll deflects an off-axis nozzle along (y, z) / r.
    for (int k = 0; k < K; ++k) {
      const Eigen::Vector3d p = pivot(k);
      const Eigen::Matrix2d J = StrokeJacobian(nozzle_assembly(k).pistons, p, Eigen::Vector2d::Zero());
      mixing_.block<2, 2>(2 * k, 0) = J;
      const double r = std::hypot(p.y(), p.z());
      if (r > 0) mixing_.block<2, 1>(2 * k, 2) = J * Eigen::Vector2d(p.y() / r, p.z() / r);
    }
  } else {
    mixing_.leftCols(gnc.mixing.cols()) = gnc.mixing;
  }
  R_IL_ = LaunchFrame(vehicle_.launch.azimuth);
  for (int k = 0; k < K; ++k)
    for (int i = 0; i < 2; ++i) motor_mass_.push_back(MotorEquivalentMass(nozzle_assembly(k).pistons[i].motor));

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
  for (int k = 0; k < K; ++k) {
    const std::string& pre = nozzle_prefix(k);
    add(pre + "nozzle.pitch", "rad", "nozzle angle about y_B");
    add(pre + "nozzle.yaw", "rad", "nozzle angle about the pitched z axis");
    add(pre + "nozzle.pitch_rate", "rad/s", "nozzle pitch rate");
    add(pre + "nozzle.yaw_rate", "rad/s", "nozzle yaw rate");
    add(pre + "piston1.motor_pos", "m", "motor-screw position, extension positive");
    add(pre + "piston2.motor_pos", "m", "motor-screw position, extension positive");
    add(pre + "piston1.motor_rate", "m/s", "motor-screw rate");
    add(pre + "piston2.motor_rate", "m/s", "motor-screw rate");
  }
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
  for (int k = 0; k < K; ++k)
    for (int i = 0; i < 2; ++i)
      if (tvc_integral_index(i, k) >= 0)
        add(nozzle_prefix(k) + "piston" + std::to_string(i + 1) + ".integral", "m*s",
            "integrated stroke error of the TVC position loop");
  RegisterSignals();
}

std::vector<SignalSpec> LaunchVehiclePlant::state_specs() const {
  std::vector<SignalSpec> specs(tangent_specs_.begin(), tangent_specs_.begin() + 6);
  for (const char* c : {"w", "x", "y", "z"})
    specs.push_back({std::string("body.q.") + c, "1", std::string("attitude quaternion q_IB, component ") + c});
  specs.insert(specs.end(), tangent_specs_.begin() + 9, tangent_specs_.end());
  return specs;
}

void LaunchVehiclePlant::SetUpModes() {
  const VehicleCase& v = vehicle_;
  has_gyro2_ = std::isfinite(v.imu.gyro2_station);
  if (!v.modes || v.modes->conditions.empty() || v.modes->conditions.front().modes.empty()) return;
  const ModalData& data = *v.modes;
  const std::string source = v.source_file.empty() ? std::string("modes") : v.source_file;
  std::vector<std::string> needed;
  for (int k = 0; k < num_nozzles(); ++k)
    for (const char* st : {"pivot", "piston1.anchor", "piston2.anchor"}) needed.push_back(StationName(k, st));
  needed.push_back("imu");
  if (has_gyro2_) needed.push_back("gyro2");
  for (const std::string& st : needed)
    if (data.StationIndex(st) < 0) {
      std::string known;
      for (const auto& k : data.stations) known += (known.empty() ? "" : ", ") + k;
      throw InputError({v.source_file, std::nullopt, "modes.stations"},
                       "the plant needs the station '" + st + "' (given: " + known + ")");
    }
  const auto index = [&](const std::string& station) { return static_cast<std::size_t>(data.StationIndex(station)); };
  nozzle_stations_.clear();
  for (int k = 0; k < num_nozzles(); ++k)
    nozzle_stations_.push_back(
        {index(StationName(k, "pivot")), {index(StationName(k, "piston1.anchor")), index(StationName(k, "piston2.anchor"))}});
  imu_station_ = index("imu");
  if (has_gyro2_) gyro2_station_ = index("gyro2");
  modal_ = std::make_shared<const ModalInterpolator>(data, MacOptions{}, source);
  static std::atomic<std::uint64_t> next_modes_id{1};
  modes_id_ = next_modes_id++;
  slice_aero_.BindStations(data.stations);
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

const BendingModes& LaunchVehiclePlant::CachedModesAt(double t) const {
  struct Cache {
    std::uint64_t id = 0;  // 0: empty (plants number their modal data from 1)
    double t = 0.0;
    ModalCondition condition;
    BendingModes modes;
  };
  static const BendingModes rigid;
  if (!modal_) return rigid;
  thread_local Cache cache;
  if (cache.id != modes_id_ || cache.t != t) {
    modal_->At(t, cache.condition);
    cache.modes.Assign(cache.condition, modal_->data().stations);
    cache.id = modes_id_;
    cache.t = t;
  }
  return cache.modes;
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
  const int K = num_nozzles();
  // Parameter keys of nozzle k: "nozzle.mass", "piston1.rod_stiffness",
  // "thrust.thrust" for the single nozzle, "nozzles[k].mass",
  // "nozzles[k].piston1.rod_stiffness", ... with several.
  auto key_of = [&](int k, const std::string& block, const std::string& key) {
    if (v.nozzles.empty()) return block + "." + key;
    return "nozzles[" + std::to_string(k) + "]." + (block == "nozzle" ? "" : block + ".") + key;
  };
  for (int k = 0; k < K; ++k)
    if (nozzle_assembly(k).thrust.thrust.empty()) fail(key_of(k, "thrust", "thrust"), "missing thrust table");
  for (double m : v.mass.mass.y())
    if (!(m > 0)) fail("mass.mass", "must be positive, got " + num(m));
  for (int k = 0; k < K; ++k) {
    const NozzleParams& n = nozzle_assembly(k).nozzle;
    if (!(n.mass >= 0)) fail(key_of(k, "nozzle", "mass"), "must be non-negative, got " + num(n.mass));
    if (!(n.inertia_cg.isApprox(n.inertia_cg.transpose())))
      fail(key_of(k, "nozzle", "inertia_cg"), "must be symmetric");
    const double jp = n.inertia_cg(1, 1) + n.mass * n.cg_offset * n.cg_offset;
    const double jy = n.inertia_cg(2, 2) + n.mass * n.cg_offset * n.cg_offset;
    if (!(jp > 0) || !(jy > 0))
      fail(key_of(k, "nozzle", "inertia_cg"), "the nozzle needs inertia about both gimbal axes (pitch " +
                                                  num(jp) + ", yaw " + num(jy) + " kg m^2 about the pivot)");
    for (int j = 0; j < k; ++j)
      if ((pivot(j) - pivot(k)).norm() < 1e-6)
        fail(key_of(k, "nozzle", "pivot"), "coincides with the pivot of nozzle " + std::to_string(j));
  }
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
  for (int k = 0; k < K; ++k)
    for (int i = 0; i < 2; ++i) {
      const PistonParams& p = nozzle_assembly(k).pistons[static_cast<std::size_t>(i)];
      const std::string key = "piston" + std::to_string(i + 1);
      if (!(p.rod_stiffness > 0))
        fail(key_of(k, key, "rod_stiffness"), "must be positive, got " + num(p.rod_stiffness));
      if (!(p.rod_damping >= 0))
        fail(key_of(k, key, "rod_damping"), "must be non-negative, got " + num(p.rod_damping));
      if (!(MotorEquivalentMass(p.motor) > 0))
        fail(key_of(k, key, "motor"), "rotor inertia, screw lead and gear ratio must be positive");
      if (!((p.attach - p.anchor).norm() > 1e-6)) fail(key_of(k, key, "attach"), "coincides with the anchor");
    }
  if (v.aero.enabled && v.aero.slices.empty()) {
    if (!(v.aero.reference_area > 0))
      fail("aero.reference_area", "must be positive, got " + num(v.aero.reference_area));
    if (v.aero.cn_alpha.empty()) fail("aero.cn_alpha", "missing table");
    if (v.aero.ca.empty()) fail("aero.ca", "missing table");
    if (v.aero.cp_station.empty()) fail("aero.cp_station", "missing table");
  }
  if (K == 1 && v.gnc.mixing.size() != 0 &&
      (v.gnc.mixing.rows() != 2 || v.gnc.mixing.cols() < 2 || v.gnc.mixing.cols() > 3))
    fail("gnc.mixing", "must be 2 x 2 or 2 x 3 (pistons x channels), got " +
                           std::to_string(v.gnc.mixing.rows()) + " x " + std::to_string(v.gnc.mixing.cols()));
  if (K > 1 && v.gnc.mixing.size() != 0 && (v.gnc.mixing.rows() != 2 * K || v.gnc.mixing.cols() != 3))
    fail("gnc.mixing", "must be " + std::to_string(2 * K) + " x 3 (2 pistons x " + std::to_string(K) +
                           " nozzles, channels pitch, yaw, roll), got " + std::to_string(v.gnc.mixing.rows()) +
                           " x " + std::to_string(v.gnc.mixing.cols()));
  if (v.gnc.mixing.size() == 0)
    for (int k = 0; k < K; ++k) {
      const Eigen::Matrix2d j = StrokeJacobian(nozzle_assembly(k).pistons, pivot(k), Eigen::Vector2d::Zero());
      if (!(std::abs(j.determinant()) > 1e-9 * j.squaredNorm()))
        fail(K == 1 ? std::string("gnc.mixing") : key_of(k, "piston1", "attach"),
             K == 1 ? std::string("no mixing given and the piston geometry cannot steer both axes")
                    : std::string("no gnc mixing given and the nozzle's piston geometry cannot steer both axes"));
    }
}

void LaunchVehiclePlant::RegisterSignals() {
  SignalRegistry& r = registry_;
  // Readouts: recorded for output points, used by no block through the
  // router (Evaluate uses the state or local value directly), so they can
  // be neither input points nor openings.
  constexpr SignalUse kReadout = SignalUse::kReadout;
  auto add = [&](int expected, std::string name, std::string unit, std::string what,
                 SignalUse use = SignalUse::kRouted) {
    const int id = r.Add(std::move(name), std::move(unit), std::move(what), use);
    if (id != expected) throw std::logic_error("LaunchVehiclePlant: signal order");
  };
  add(kBodyPitch, "body.pitch", "rad", "Euler pitch wrt the launch frame, about y (R_LB = Ry Rz Rx)", kReadout);
  add(kBodyYaw, "body.yaw", "rad", "Euler yaw wrt the launch frame, about the pitched z", kReadout);
  add(kBodyRoll, "body.roll", "rad", "Euler roll wrt the launch frame, about x_B", kReadout);
  add(kBodyRateP, "body.rate.p", "rad/s", "body rate about x_B", kReadout);
  add(kBodyRateQ, "body.rate.q", "rad/s", "body rate about y_B", kReadout);
  add(kBodyRateR, "body.rate.r", "rad/s", "body rate about z_B", kReadout);
  add(kBodyAltitude, "body.altitude", "m", "geometric altitude of the composite CG above the Earth radius", kReadout);
  add(kBodySpeed, "body.speed", "m/s", "inertial speed of the composite CG", kReadout);
  add(kImuPitch, "imu.att.pitch", "rad", "IMU pitch: body attitude turned by the elastic rotation at the IMU (Euler as body.pitch)");
  add(kImuYaw, "imu.att.yaw", "rad", "IMU yaw (as body.yaw, plus the elastic rotation at the IMU)");
  add(kImuRoll, "imu.att.roll", "rad", "IMU roll (as body.roll, plus the elastic rotation at the IMU)");
  add(kImuRateP, "imu.rate.p", "rad/s", "IMU rate about x_B, plus the elastic rotation rate at the IMU", kReadout);
  add(kImuRateQ, "imu.rate.q", "rad/s", "IMU rate about y_B, plus Phi_theta(imu) eta'", kReadout);
  add(kImuRateR, "imu.rate.r", "rad/s", "IMU rate about z_B, plus Phi_theta(imu) eta'", kReadout);
  add(kPitchRef, "gnc.pitch_ref", "rad", "pitch programme");
  add(kYawRef, "gnc.yaw_ref", "rad", "yaw programme");
  add(kRollRef, "gnc.roll_ref", "rad", "roll programme");
  add(kPitchError, "gnc.pitch_error", "rad", "imu.att.pitch - gnc.pitch_ref");
  add(kYawError, "gnc.yaw_error", "rad", "imu.att.yaw - gnc.yaw_ref");
  add(kRollError, "gnc.roll_error", "rad", "imu.att.roll - gnc.roll_ref");
  add(kPitchCmd, "gnc.pitch_cmd", "rad", "nozzle pitch demand (same sign as nozzle.pitch)");
  add(kYawCmd, "gnc.yaw_cmd", "rad", "nozzle yaw demand (same sign as nozzle.yaw)");
  add(kRollCmd, "gnc.roll_cmd", "rad", "roll channel demand");
  const int K = num_nozzles();
  for (int k = 0; k < K; ++k) {
    const std::string& pre = nozzle_prefix(k);
    add(CmdSignal(k, 0), pre + "piston1.cmd", "m", "piston 1 stroke command, extension positive");
    add(CmdSignal(k, 1), pre + "piston2.cmd", "m", "piston 2 stroke command, extension positive");
  }
  for (int k = 0; k < K; ++k) {
    const std::string& pre = nozzle_prefix(k);
    const int b = NozzleSignal0(k);
    for (int i = 0; i < 2; ++i) {
      const std::string p = pre + "piston" + std::to_string(i + 1);
      const int pb = b + kPerPiston * i;
      add(pb + kPos, p + ".pos", "m", "geometric stroke (anchor-attach length - neutral), extension positive");
      add(pb + kRateCmd, p + ".rate_cmd", "m/s", "TVC position-loop rate demand");
      add(pb + kMotorCmd, p + ".motor_cmd", "N", "TVC rate-loop motor force (actuator-loop opening point)");
      add(pb + kForce, p + ".force", "N", "rod force, positive pushing anchor and attach apart");
      add(pb + kMotorPos, p + ".motor_pos", "m", "motor-screw position, extension positive", kReadout);
    }
    add(b + kNozzlePitch, pre + "nozzle.pitch", "rad", "nozzle angle about y_B; positive gives a negative moment about y_B", kReadout);
    add(b + kNozzleYaw, pre + "nozzle.yaw", "rad", "nozzle angle about the pitched z; positive gives a negative moment about z_B", kReadout);
    add(b + kNozzlePitchRate, pre + "nozzle.pitch_rate", "rad/s", "nozzle pitch rate", kReadout);
    add(b + kNozzleYawRate, pre + "nozzle.yaw_rate", "rad/s", "nozzle yaw rate", kReadout);
  }
  const int wb = WindSignal0();
  add(wb + kWindDistY, "wind.disturbance.y", "m/s", "air velocity added along y_I (east); input point");
  add(wb + kWindDistZ, "wind.disturbance.z", "m/s", "air velocity added along z_I (north); input point");
  add(wb + kGustAmplitude, "wind.gust.amplitude", "m/s", "1-cosine gust amplitude (case value)");
  add(wb + kWindSpeed, "wind.speed", "m/s", "air speed over ground at the CG altitude (profile + gust + disturbance)", kReadout);
  add(wb + kAlpha, "aero.alpha", "rad", "angle of attack atan2(w, u), air-relative CG velocity in B", kReadout);
  add(wb + kBeta, "aero.beta", "rad", "sideslip atan2(v, u)", kReadout);
  add(wb + kMach, "aero.mach", "1", "Mach number", kReadout);
  add(wb + kDynamicPressure, "aero.dynamic_pressure", "Pa", "1/2 rho V^2", kReadout);
  for (int k = 0; k < K; ++k) {
    const std::string& pre = nozzle_prefix(k);
    const int tb = ThrustSignal0(k);
    add(tb + kThrust, pre + "thrust.force", "N", "delivered thrust along the nozzle axis");
    add(tb + kHingeFx, pre + "nozzle.hinge_force.x", "N", "force of the LV on the nozzle at the pivot, x_B", kReadout);
    add(tb + kHingeFy, pre + "nozzle.hinge_force.y", "N", "force of the LV on the nozzle at the pivot, y_B", kReadout);
    add(tb + kHingeFz, pre + "nozzle.hinge_force.z", "N", "force of the LV on the nozzle at the pivot, z_B", kReadout);
    add(tb + kHingeTx, pre + "nozzle.hinge_torque.x", "N*m", "torque of the LV on the nozzle about the pivot, x_B", kReadout);
    add(tb + kHingeTy, pre + "nozzle.hinge_torque.y", "N*m", "torque of the LV on the nozzle about the pivot, y_B", kReadout);
    add(tb + kHingeTz, pre + "nozzle.hinge_torque.z", "N*m", "torque of the LV on the nozzle about the pivot, z_B", kReadout);
  }
  if (r.size() != ThrustSignal0(K)) throw std::logic_error("LaunchVehiclePlant: signal count");
  slice_signal_base_ = r.size();
  for (const AeroSliceParams& s : slice_aero_.slices()) {
    r.Add(s.name + ".alpha_local", "rad",
          "local angle of attack atan2(w, u) of the slice's air-relative velocity in its (deflected) frame", kReadout);
    r.Add(s.name + ".beta_local", "rad", "local sideslip atan2(v, u) of the slice", kReadout);
  }
  mode_signal0_ = r.size();
  for (int i = 0; i < num_modes_; ++i)
    r.Add("mode." + mode_names_[i] + ".eta", "sqrt(kg)*m",
          std::string("modal coordinate (") + std::string(BendingPlaneName(mode_planes_[i])) +
              " plane, mass-normalised)",
          kReadout);
  gyro2_signal0_ = r.size();
  if (has_gyro2_) {
    r.Add("gyro2.rate.p", "rad/s", "second gyro: body rate about x_B plus the elastic rotation rate at gyro2", kReadout);
    r.Add("gyro2.rate.q", "rad/s", "second gyro: about y_B, plus Phi_theta(gyro2) eta'", kReadout);
    r.Add("gyro2.rate.r", "rad/s", "second gyro: about z_B, plus Phi_theta(gyro2) eta'", kReadout);
  }
  load_signal0_ = r.size();
  for (const std::string& st : load_stations_) {
    r.Add("load." + st + ".bending_moment.y", "N*m",
          "bending moment about y_B (pitch-plane modes, mode-displacement method, modal-data sign)", kReadout);
    r.Add("load." + st + ".bending_moment.z", "N*m",
          "bending moment about z_B (yaw-plane modes, mode-displacement method, modal-data sign)", kReadout);
  }
  std::vector<int> cmds;
  for (int k = 0; k < K; ++k) cmds.insert(cmds.end(), {CmdSignal(k, 0), CmdSignal(k, 1)});
  r.AddGroup("gnc.piston_cmd", cmds);
  if (!vehicle_.nozzles.empty())
    for (int k = 0; k < K; ++k) r.AddGroup(nozzle_prefix(k) + "piston_cmd", {CmdSignal(k, 0), CmdSignal(k, 1)});
  r.AddGroup("gnc.channel_cmd", {kPitchCmd, kYawCmd, kRollCmd});
  r.AddGroup("wind.disturbance", {wb + kWindDistY, wb + kWindDistZ});
}

StateBlock LaunchVehiclePlant::controller(int channel) const {
  const int n = controllers_.at(channel).order();
  return {CtrlX() + controller_offset_[channel], n, CtrlDx() + controller_offset_[channel], n};
}

int LaunchVehiclePlant::signal(std::string_view name) const {
  if (auto id = registry_.Find(name)) return *id;
  return registry_.Resolve(name).front();  // throws InputError for unknown names
}

Eigen::Vector3d LaunchVehiclePlant::CompositeCgAt(double t) const {
  return {vehicle_.mass.cg_station(t), vehicle_.mass.cg_y(t), vehicle_.mass.cg_z(t)};
}

LvNozzleMassProperties LaunchVehiclePlant::MassPropertiesAt(double t) const {
  LvNozzleMassProperties p;
  const double M = vehicle_.mass.mass(t);
  const Eigen::Vector3d c = CompositeCgAt(t);
  const Eigen::Matrix3d Jc = InertiaTensor(vehicle_.mass.inertia(t));
  // LV body = whole vehicle minus every nozzle at zero deflection.
  p.lv_mass = M;
  Eigen::Vector3d moment = M * c;
  Eigen::Matrix3d J = Jc;
  for (int k = 0; k < num_nozzles(); ++k) {
    const NozzleParams& n = nozzle_assembly(k).nozzle;
    NozzleMassProperties& nm = p.nozzles.emplace_back();
    nm.pivot = pivot(k);
    nm.mass = n.mass;
    nm.cg_offset = n.cg_offset;
    nm.inertia = n.inertia_cg;
    const Eigen::Vector3d r_n0 = nm.pivot + Eigen::Vector3d(-n.cg_offset, 0, 0);  // undeflected
    p.lv_mass -= n.mass;
    moment -= n.mass * r_n0;
    J -= n.inertia_cg;
    J -= n.mass * ParallelAxis(r_n0 - c);
  }
  p.lv_cg = p.lv_mass > 0 ? Eigen::Vector3d(moment / p.lv_mass) : c;
  p.lv_inertia = J - p.lv_mass * ParallelAxis(p.lv_cg - c);
  return p;
}

Eigen::VectorXd LaunchVehiclePlant::StateFrom(const InitialStateParams& init) const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(num_states_);
  x.segment<3>(kXPos) = init.position;
  x.segment<3>(kXVel) = init.velocity;
  const Eigen::Matrix3d R_IB = R_IL_ * RotationFromPitchYawRoll(init.pitch, init.yaw, init.roll);
  x.segment<4>(kXQuat) = WxyzFromQuaternion(Eigen::Quaterniond(R_IB).normalized());
  x.segment<3>(kXRate) = init.body_rate;
  for (int k = 0; k < num_nozzles(); ++k) {
    const NozzleAssemblyParams& a = nozzle_assembly(k);
    const Eigen::Vector2d delta(a.nozzle.neutral_pitch, a.nozzle.neutral_yaw);
    x.segment<2>(nozzle_angle(k).x) = delta;
    for (int i = 0; i < 2; ++i)
      x(motor_position(k).x + i) =
          ComputePistonKinematics(a.pistons[static_cast<std::size_t>(i)], pivot(k), delta, Eigen::Vector2d::Zero())
              .stroke;
  }
  return x;
}

Eigen::VectorXd LaunchVehiclePlant::tangent_scale(const Eigen::VectorXd& x) const {
  Eigen::VectorXd s(num_tangent_);
  s.segment<3>(0).setConstant(1.0);     // m
  s.segment<3>(3).setConstant(0.1);     // m/s
  s.segment<3>(6).setConstant(1e-3);    // rad
  s.segment<3>(9).setConstant(1e-3);    // rad/s
  for (int k = 0; k < num_nozzles(); ++k) {
    s.segment<2>(nozzle_angle(k).dx).setConstant(1e-3);    // rad
    s.segment<2>(nozzle_rate(k).dx).setConstant(1e-2);     // rad/s
    s.segment<2>(motor_position(k).dx).setConstant(1e-3);  // m
    s.segment<2>(motor_rate(k).dx).setConstant(1e-2);      // m/s
  }
  s.segment(CtrlDx(), num_controller_).setConstant(1e-3);
  if (num_modes_ > 0) {
    s.segment(kModalDx(), num_modes_) = eta_scale_;
    s.segment(kModalDx() + num_modes_, num_modes_) = eta_rate_scale_;
  }
  s.segment(kTvcDx(), num_integrals_).setConstant(1e-4);  // m s
  // Positions and velocities far from zero: relative size.
  for (int i = 0; i < 6; ++i) s(i) = std::max(s(i), 1e-6 * std::abs(x(i)));
  return s;
}

Eigen::VectorXd LaunchVehiclePlant::step_scale(double t, const Eigen::VectorXd& x) const {
  // A controller state's step in the balanced coordinates of its channel
  // (models/transfer_function.h BalancingScale): the same 1e-3 there, so
  // that no step moves the command by more than a well-scaled state's does.
  Eigen::VectorXd s = tangent_scale(x);
  for (int c = 0; c < 3; ++c)
    s.segment(CtrlDx() + controller_offset_[c], controllers_[c].order()) *=
        vehicle_.gnc.channel(c).scheduled() ? BalancingScale(ControllerAt(c, t)) : controller_scale_[c];
  return s;
}

const SisoStateSpace& LaunchVehiclePlant::ControllerAt(int channel, double t) const {
  const GncChannel& ch = vehicle_.gnc.channel(channel);
  if (!ch.scheduled()) return controllers_[channel];
  struct Cache {
    std::array<std::uint64_t, 3> id{};  // 0: empty (plants number their channels from 1)
    std::array<double, 3> t{};
    std::array<SisoStateSpace, 3> realisations;
  };
  thread_local Cache cache;
  // Outside its knots every number is held (lib/table.h clamps, with the
  // end knot's very bits), so one realisation serves the whole flight
  // there: only the scheduled segment realises the channel at each t.
  const double key = std::clamp(t, ch.knots().front(), ch.knots().back());
  const auto c = static_cast<std::size_t>(channel);
  if (cache.id[c] != controllers_id_ || cache.t[c] != key) {
    cache.realisations[c] = Realize(ch.At(key));
    cache.id[c] = controllers_id_;
    cache.t[c] = key;
  }
  return cache.realisations[c];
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

// ------------------------------------------------------------ Evaluate
// Evaluate runs the numbered steps of the header ("Signals and evaluation
// order") in that order. Each step below reads what it needs, routes its
// signals (the used value of an injected or opened signal is what the later
// steps see) and returns or writes what the later ones use. The loads reach
// Kane's equations in a fixed order (per nozzle its pistons then its joint;
// aerodynamics; thrust; gravity): they are floating-point sums, so that order
// is part of the result. No step allocates more than the one before the cut
// did: the slice buffers stay per thread.

// The state as the steps read it.
struct LaunchVehiclePlant::EvalState {
  Eigen::Vector3d r;            // m: body origin O in I
  Eigen::Vector3d v;            // m/s: velocity of O, I axes
  Eigen::Quaterniond q_raw;     // q_IB as stored (q' is taken on it, not renormalised)
  Eigen::Matrix3d R_IB;         // body to inertial, of q_raw normalised
  Eigen::Vector3d w;            // rad/s: body rate (p, q, r), B axes
  bool clamped = false;         // nozzles locked to the LV (nozzles_clamped())
  Eigen::VectorXd deltas;       // rad: nozzle angles of all nozzles (pitch_1, yaw_1, ...), 2K
  Eigen::VectorXd delta_rates;  // rad/s: their rates, zero when clamped, 2K
};

// Step 1's quantities the later steps use.
struct LaunchVehiclePlant::BodyKinematics {
  Eigen::Vector3d euler;                 // rad: pitch, yaw, roll of R_LB
  Eigen::Vector3d earth_centre_to_site;  // m, I axes
  Eigen::Vector3d cg_c;                  // m: composite CG body point at t
  double altitude = 0;                   // m: geometric altitude of the composite CG
  Eigen::Vector3d v_cg;                  // m/s: inertial velocity of the composite CG, I axes
};

// Step 1b: the bending modes at t and the elastic motion of the points the
// pistons and the nozzles act at (all zero, eta and eta_rate empty, when rigid).
struct LaunchVehiclePlant::ElasticMotion {
  Eigen::VectorXd eta;        // sqrt(kg) m: modal coordinates
  Eigen::VectorXd eta_rate;   // sqrt(kg) m/s
  const BendingModes& modes;  // CachedModesAt(t)
  std::vector<PointMotion> pivot;                  // per nozzle: its pivot section (axis offset included)
  std::vector<std::array<PointMotion, 2>> anchor;  // per nozzle: its two piston anchors
};

void LaunchVehiclePlant::Evaluate(double t, const Eigen::VectorXd& x, const SignalInjection* injection,
                                  SignalValues* values, Eigen::VectorXd* xdot) const {
  if (x.size() != num_states_)
    throw std::logic_error("LaunchVehiclePlant::Evaluate: state has " + std::to_string(x.size()) +
                           " entries, expected " + std::to_string(num_states_));
  if (xdot->size() != num_states_) xdot->resize(num_states_);
  values->Reset(registry_, injection);
  const int K = num_nozzles();
  const EvalState s = ReadState(x);

  // 1, 1b, 2: the vehicle's position and attitude, its bending, as the
  // sensors see them.
  const BodyKinematics body = RouteBodyKinematics(t, s, values);
  const ElasticMotion elastic = ElasticMotionAt(t, x, values);
  const Eigen::Vector3d imu_att = RouteImu(s, body, elastic, values);

  // 3, 4: the channels' nozzle-angle demands (the controllers' derivatives
  // into xdot), mixed to the 2K piston commands.
  const Eigen::Vector3d channel_cmd = RunGnc(t, x, imu_att, values, xdot);
  const Eigen::VectorXd piston_cmd = MixPistonCommands(channel_cmd, values);

  // 5, 6: Kane's equations of the configuration at t, then per nozzle the
  // pistons' TVC loops and rod forces and the pivot's spring and damper.
  const LvNozzleMassProperties mass = MassPropertiesAt(t);
  LvNozzleKane kane = MakeKane(mass, s, elastic);
  Eigen::VectorXd motor_accel(2 * K), integral_rate(num_integrals_);
  for (int k = 0; k < K; ++k) {
    ApplyPistons(k, x, s, elastic, mass, piston_cmd, values, &kane, &motor_accel, &integral_rate);
    ApplyPivotJoint(k, s, values, &kane);
  }

  // 7, 8 and gravity: the external loads.
  const AtmosphereSample air = ApplyAerodynamics(s, body, elastic, values, &kane);
  ApplyThrust(t, air.pressure_Pa, values, &kane);
  ApplyGravity(s, body, mass, &kane);

  // 9: the coupled solution, the pivot reactions and the state derivative.
  const LvNozzleAcceleration acc = SolveAndRouteHinges(kane, s.clamped, values);
  WriteStateDerivative(x, s, elastic, acc, motor_accel, integral_rate, xdot);

  // 10: bending moments.
  RouteBendingMoments(elastic, values);
}

// --- State ---
LaunchVehiclePlant::EvalState LaunchVehiclePlant::ReadState(const Eigen::VectorXd& x) const {
  const int K = num_nozzles();
  EvalState s;
  s.r = x.segment<3>(kXPos);
  s.v = x.segment<3>(kXVel);
  s.q_raw = QuaternionFromWxyz(x.segment<4>(kXQuat));
  const Eigen::Quaterniond q = s.q_raw.normalized();
  s.R_IB = q.toRotationMatrix();
  s.w = x.segment<3>(kXRate);
  // A clamped nozzle (structural checks) is locked to the LV at the angles of
  // its state and has no rate: whatever the rate states hold, the nozzles do
  // not move relative to the LV (clamping one clamps all of them).
  s.clamped = nozzles_clamped();
  s.deltas.resize(2 * K);
  s.delta_rates.setZero(2 * K);
  for (int k = 0; k < K; ++k) {
    s.deltas.segment<2>(2 * k) = x.segment<2>(kXNoz + kXPerNozzle * k);
    if (!s.clamped) s.delta_rates.segment<2>(2 * k) = x.segment<2>(kXNozRate + kXPerNozzle * k);
  }
  return s;
}

// --- 1. Body kinematics ---
LaunchVehiclePlant::BodyKinematics LaunchVehiclePlant::RouteBodyKinematics(double t, const EvalState& s,
                                                                           SignalValues* values) const {
  BodyKinematics b;
  b.euler = PitchYawRoll(R_IL_.transpose() * s.R_IB);
  values->Route(kBodyPitch, b.euler(0));
  values->Route(kBodyYaw, b.euler(1));
  values->Route(kBodyRoll, b.euler(2));
  values->Route(kBodyRateP, s.w(0));
  values->Route(kBodyRateQ, s.w(1));
  values->Route(kBodyRateR, s.w(2));
  b.earth_centre_to_site = Eigen::Vector3d(vehicle_.earth.radius + vehicle_.launch.site_altitude, 0, 0);
  b.cg_c = CompositeCgAt(t);
  const Eigen::Vector3d r_cg_ec = b.earth_centre_to_site + s.r + s.R_IB * b.cg_c;
  b.altitude = r_cg_ec.norm() - vehicle_.earth.radius;
  b.v_cg = s.v + s.R_IB * s.w.cross(b.cg_c);
  values->Route(kBodyAltitude, b.altitude);
  values->Route(kBodySpeed, b.v_cg.norm());
  return b;
}

// --- 1b. Bending modes at t: coordinates, rates, shapes at the stations ---
LaunchVehiclePlant::ElasticMotion LaunchVehiclePlant::ElasticMotionAt(double t, const Eigen::VectorXd& x,
                                                                      SignalValues* values) const {
  const int K = num_nozzles();
  const int nm = num_modes_;
  ElasticMotion el{x.segment(kModalX(), nm), x.segment(kModalX() + nm, nm), CachedModesAt(t),
                   std::vector<PointMotion>(static_cast<std::size_t>(K)),
                   std::vector<std::array<PointMotion, 2>>(static_cast<std::size_t>(K))};
  if (nm == 0) return el;
  for (int k = 0; k < K; ++k) {
    const NozzleStations& ns = nozzle_stations_[static_cast<std::size_t>(k)];
    const Eigen::Vector3d p = pivot(k);
    el.pivot[static_cast<std::size_t>(k)] =
        MotionAt(el.modes.AtIndex(ns.pivot), Eigen::Vector3d(0, p.y(), p.z()), el.eta, el.eta_rate);
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector3d& a = nozzle_assembly(k).pistons[static_cast<std::size_t>(i)].anchor;
      el.anchor[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] =
          MotionAt(el.modes.AtIndex(ns.anchor[static_cast<std::size_t>(i)]), Eigen::Vector3d(0, a.y(), a.z()),
                   el.eta, el.eta_rate);
    }
  }
  for (int i = 0; i < nm; ++i) values->Route(mode_signal0_ + i, el.eta(i));
  return el;
}

// --- 2. IMU: the body turned by the elastic rotation of its station ---
Eigen::Vector3d LaunchVehiclePlant::RouteImu(const EvalState& s, const BodyKinematics& body,
                                             const ElasticMotion& el, SignalValues* values) const {
  const int nm = num_modes_;
  Eigen::Vector3d imu_euler = body.euler, imu_rate = s.w;
  if (nm > 0) {
    const PointMotion im = MotionAt(el.modes.AtIndex(imu_station_), Eigen::Vector3d::Zero(), el.eta, el.eta_rate);
    imu_euler = PitchYawRoll(R_IL_.transpose() * s.R_IB * QuaternionExp(im.rotation).toRotationMatrix());
    imu_rate = s.w + im.rotation_rate;
  }
  const Eigen::Vector3d imu_att(values->Route(kImuPitch, imu_euler(0)), values->Route(kImuYaw, imu_euler(1)),
                                values->Route(kImuRoll, imu_euler(2)));
  values->Route(kImuRateP, imu_rate(0));
  values->Route(kImuRateQ, imu_rate(1));
  values->Route(kImuRateR, imu_rate(2));
  if (has_gyro2_) {
    Eigen::Vector3d g2 = s.w;
    if (nm > 0)
      g2 += MotionAt(el.modes.AtIndex(gyro2_station_), Eigen::Vector3d::Zero(), el.eta, el.eta_rate).rotation_rate;
    for (int k = 0; k < 3; ++k) values->Route(gyro2_signal0_ + k, g2(k));
  }
  return imu_att;
}

// --- 3. GNC ---
Eigen::Vector3d LaunchVehiclePlant::RunGnc(double t, const Eigen::VectorXd& x, const Eigen::Vector3d& imu_att,
                                           SignalValues* values, Eigen::VectorXd* xdot) const {
  const GncParams& gnc = vehicle_.gnc;
  const Eigen::Vector3d ref(values->Route(kPitchRef, gnc.pitch_programme(t)),
                            values->Route(kYawRef, gnc.yaw_programme(t)),
                            values->Route(kRollRef, gnc.roll_programme(t)));
  Eigen::Vector3d channel_cmd;
  const std::array<int, 3> err_id = {kPitchError, kYawError, kRollError};
  const std::array<int, 3> cmd_id = {kPitchCmd, kYawCmd, kRollCmd};
  for (int c = 0; c < 3; ++c) {
    const double e = values->Route(err_id[c], imu_att(c) - ref(c));
    const SisoStateSpace& ss = ControllerAt(c, t);
    const int n = ss.order();
    const int off = CtrlX() + controller_offset_[c];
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
    channel_cmd(c) = values->Route(cmd_id[c], y);
  }
  return channel_cmd;
}

// --- 4. Mixing to the piston commands (2K) ---
Eigen::VectorXd LaunchVehiclePlant::MixPistonCommands(const Eigen::Vector3d& channel_cmd,
                                                      SignalValues* values) const {
  const int K = num_nozzles();
  Eigen::VectorXd piston_cmd(2 * K);
  for (int j = 0; j < 2 * K; ++j) {
    const double mixed =
        mixing_(j, 0) * channel_cmd(0) + mixing_(j, 1) * channel_cmd(1) + mixing_(j, 2) * channel_cmd(2);
    piston_cmd(j) = values->Route(CmdSignal(j / 2, j % 2), mixed);
  }
  return piston_cmd;
}

// --- 5a. Kane's equations of the configuration (no loads yet) ---
LvNozzleKane LaunchVehiclePlant::MakeKane(const LvNozzleMassProperties& mass, const EvalState& s,
                                          const ElasticMotion& el) const {
  LvNozzleMotion motion;
  motion.R_IB = s.R_IB;
  motion.velocity_I = s.v;
  motion.omega = s.w;
  motion.delta = s.deltas;
  motion.delta_rate = s.delta_rates;
  if (num_modes_ == 0) return LvNozzleKane(mass, motion, nullptr);
  LvModalState modal_state;
  for (int k = 0; k < num_nozzles(); ++k) {
    // The pivot's own cross-section motion: Phi_u - [o]x Phi_theta for an
    // off-axis pivot at offset o (models/bending_modes.h).
    const StationModalShape& ps = el.modes.AtIndex(nozzle_stations_[static_cast<std::size_t>(k)].pivot);
    const Eigen::Vector3d p = pivot(k);
    const Eigen::Vector3d o(0, p.y(), p.z());
    if (o.squaredNorm() == 0)
      modal_state.pivot_displacement.push_back(ps.displacement);
    else
      modal_state.pivot_displacement.push_back(ps.displacement - Skew(o) * ps.rotation);
    modal_state.pivot_rotation.push_back(ps.rotation);
  }
  modal_state.omega = el.modes.omega_rad_s();
  modal_state.zeta = el.modes.damping_ratio();
  modal_state.eta = el.eta;
  modal_state.eta_rate = el.eta_rate;
  return LvNozzleKane(mass, motion, &modal_state);
}

// --- 5. Pistons of nozzle k: geometry, TVC small loop, rod force ---
void LaunchVehiclePlant::ApplyPistons(int k, const Eigen::VectorXd& x, const EvalState& s, const ElasticMotion& el,
                                      const LvNozzleMassProperties& mass, const Eigen::VectorXd& piston_cmd,
                                      SignalValues* values, LvNozzleKane* kane, Eigen::VectorXd* motor_accel,
                                      Eigen::VectorXd* integral_rate) const {
  const int nm = num_modes_;
  const NozzleAssemblyParams& as = nozzle_assembly(k);
  const Eigen::Vector2d delta = s.deltas.segment<2>(2 * k);
  const Eigen::Vector2d delta_rate = s.delta_rates.segment<2>(2 * k);
  const Eigen::Vector2d s_m = x.segment<2>(kXMotor + kXPerNozzle * k);
  const Eigen::Vector2d s_m_rate = x.segment<2>(kXMotorRate + kXPerNozzle * k);
  const NozzleMassProperties& nmp = mass.nozzles[static_cast<std::size_t>(k)];
  const int sb = NozzleSignal0(k);
  for (int i = 0; i < 2; ++i) {
    const PistonParams& p = as.pistons[static_cast<std::size_t>(i)];
    const PointMotion& am = el.anchor[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)];
    const int pb = sb + kPerPiston * i;
    const PistonKinematics pk =
        nm > 0 ? FlexiblePistonKinematics(p, *kane, k, nmp.pivot, el.pivot[static_cast<std::size_t>(k)], am)
               : ComputePistonKinematics(p, nmp.pivot, delta, delta_rate);
    const double pos = values->Route(pb + kPos, pk.stroke);
    const double cmd = Saturate(piston_cmd(2 * k + i), p.loop.stroke_limit);
    const double error = cmd - pos;
    const int ii = integral_index_[static_cast<std::size_t>(2 * k + i)];
    const double demand = p.loop.position_gain * error + (ii >= 0 ? p.loop.integral_gain * x(kTvcX() + ii) : 0.0);
    const double rate_cmd = values->Route(pb + kRateCmd, Saturate(demand, p.loop.rate_limit));
    const double force_demand = p.loop.rate_gain * (rate_cmd - s_m_rate(i));
    const double motor_force = values->Route(pb + kMotorCmd, Saturate(force_demand, p.motor.force_limit));
    if (ii >= 0) {
      // Conditional integration: hold the integral while a limit is active
      // and the error would wind it further.
      const bool limited = std::abs(demand) > p.loop.rate_limit || std::abs(force_demand) > p.motor.force_limit;
      (*integral_rate)(ii) = limited && error * demand > 0 ? 0.0 : error;
    }
    const double force = values->Route(pb + kForce, p.rod_stiffness * (s_m(i) - pk.stroke) +
                                                        p.rod_damping * (s_m_rate(i) - pk.stroke_rate));
    values->Route(pb + kMotorPos, s_m(i));
    (*motor_accel)(2 * k + i) =
        (motor_force - force - p.motor.viscous * s_m_rate(i)) / motor_mass_[static_cast<std::size_t>(2 * k + i)];
    kane->AddForceOnNozzle(pk.attach_N, force * pk.unit, k);
    if (nm > 0) {
      // Reaction at the deformed anchor, and its modal force.
      kane->AddForceOnLv(p.anchor + am.displacement, -force * pk.unit);
      kane->AddModalForce(PointModalForce(
          el.modes.AtIndex(nozzle_stations_[static_cast<std::size_t>(k)].anchor[static_cast<std::size_t>(i)]),
          Eigen::Vector3d(0, p.anchor.y(), p.anchor.z()), -force * pk.unit));
    } else {
      kane->AddForceOnLv(p.anchor, -force * pk.unit);
    }
  }
}

// --- 6. Nozzle k's outputs and pivot spring/damper ---
void LaunchVehiclePlant::ApplyPivotJoint(int k, const EvalState& s, SignalValues* values, LvNozzleKane* kane) const {
  const Eigen::Vector2d delta = s.deltas.segment<2>(2 * k);
  const Eigen::Vector2d delta_rate = s.delta_rates.segment<2>(2 * k);
  const int sb = NozzleSignal0(k);
  values->Route(sb + kNozzlePitch, delta(0));
  values->Route(sb + kNozzleYaw, delta(1));
  values->Route(sb + kNozzlePitchRate, delta_rate(0));
  values->Route(sb + kNozzleYawRate, delta_rate(1));
  const NozzleParams& nz = nozzle_assembly(k).nozzle;
  kane->AddJointTorque({-nz.stiffness_pitch * (delta(0) - nz.neutral_pitch) - nz.damping_pitch * delta_rate(0),
                        -nz.stiffness_yaw * (delta(1) - nz.neutral_yaw) - nz.damping_yaw * delta_rate(1)},
                       k);
}

// --- 7. Environment and aerodynamics ---
AtmosphereSample LaunchVehiclePlant::ApplyAerodynamics(const EvalState& s, const BodyKinematics& body,
                                                       const ElasticMotion& el, SignalValues* values,
                                                       LvNozzleKane* kane) const {
  const VehicleCase& vc = vehicle_;
  const int nm = num_modes_;
  const int wb = WindSignal0();
  const AtmosphereSample air = vc.environment.atmosphere.At(body.altitude);
  const WindField& wind = vc.environment.wind;
  const double gust_case = wind.gust() ? wind.gust()->amplitude_m_s : 0.0;
  const double dist_y = values->Route(wb + kWindDistY, 0.0);
  const double dist_z = values->Route(wb + kWindDistZ, 0.0);
  const double gust_amp = values->Route(wb + kGustAmplitude, gust_case);
  // Air velocity (I) at a geometric altitude: profile + disturbance inputs + scaled gust.
  // The slices call it through a std::function: it captures one pointer, so
  // that it is stored without an allocation.
  struct WindInputs {
    const WindField* field;
    Eigen::Vector3d disturbance_I;
    double gust_amplitude;
    GustParams unit_gust;              // the case's gust at amplitude 1
    Eigen::Vector3d gust_direction_I;  // its unit velocity
  } wind_in{&wind, Eigen::Vector3d(0, dist_y, dist_z), gust_amp, {}, Eigen::Vector3d::Zero()};
  if (wind.gust()) {
    wind_in.unit_gust = *wind.gust();
    wind_in.unit_gust.amplitude_m_s = 1.0;
    wind_in.gust_direction_I = WindVelocityFromDirection(1.0, wind_in.unit_gust.direction_deg);
  }
  auto wind_at = [in = &wind_in](double h) {
    Eigen::Vector3d w_I = in->field->ProfileVelocityInertial(h) + in->disturbance_I;
    if (in->field->gust()) w_I += in->gust_amplitude * OneCosineGustSpeed(in->unit_gust, h) * in->gust_direction_I;
    return w_I;
  };
  const Eigen::Vector3d wind_I = wind_at(body.altitude);
  values->Route(wb + kWindSpeed, wind_I.norm());
  const Eigen::Vector3d v_air = s.R_IB.transpose() * (body.v_cg - wind_I);  // B
  const double airspeed = v_air.norm();
  const double u_reg = std::hypot(v_air.x(), kAirspeedFloor);
  values->Route(wb + kAlpha, std::atan2(v_air.z(), u_reg));
  values->Route(wb + kBeta, std::atan2(v_air.y(), u_reg));
  const double mach = airspeed / air.speed_of_sound_m_s;
  values->Route(wb + kMach, mach);
  values->Route(wb + kDynamicPressure, 0.5 * air.density_kg_m3 * airspeed * airspeed);
  if (!slice_aero_.empty()) {
    // Slice aerodynamics (models/slice_aerodynamics.h): each slice in its
    // local flow (rigid translation and rotation, wind at its altitude),
    // its load applied where it acts. With bending modes each slice moves
    // with its station's cross-section (elastic displacement, slope and
    // velocity from the modal shapes of the stations named like the slices),
    // its load acts at the deformed point and reaches the modes through
    // the virtual work of the slice loads.
    SliceFlowInput flow;
    flow.R_IB = s.R_IB;
    flow.velocity_I = s.v;
    flow.omega_B = s.w;
    flow.origin_from_earth_centre_I = body.earth_centre_to_site + s.r;
    flow.earth_radius = vc.earth.radius;
    flow.density_kg_m3 = air.density_kg_m3;
    flow.speed_of_sound_m_s = air.speed_of_sound_m_s;
    flow.wind_I = wind_at;
    flow.local_angles = values->readouts_wanted();
    // Per-thread buffers: an evaluation allocates nothing for its slices.
    thread_local std::vector<SliceElasticState> slice_elastic;
    thread_local SliceAeroLoads slice_loads;
    if (nm > 0) {
      slice_aero_.ElasticStates(el.modes, el.eta, el.eta_rate, &slice_elastic);
    } else {
      slice_elastic.clear();
    }
    slice_aero_.Evaluate(flow, body.cg_c, slice_elastic, &slice_loads);
    for (int i = 0; i < slice_aero_.size(); ++i) {
      const SliceLoad& sl = slice_loads.slices[i];
      values->Route(slice_signal_base_ + 2 * i, sl.alpha_local);
      values->Route(slice_signal_base_ + 2 * i + 1, sl.beta_local);
      if (!vc.aero.enabled) continue;
      kane->AddForceOnLv(sl.point_B, sl.force_B);
      kane->AddTorqueOnLv(sl.moment_B);
    }
    if (nm > 0 && vc.aero.enabled) kane->AddModalForce(slice_aero_.GeneralizedForce(el.modes, slice_loads));
  } else if (vc.aero.enabled) {
    const AeroParams& a = vc.aero;
    kane->AddForceOnLv(Eigen::Vector3d(a.cp_station(mach), 0, 0),
                       plant_steps::AxialNormalAeroForce(air.density_kg_m3, a.reference_area, airspeed, v_air,
                                                         a.ca(mach), a.cn_alpha(mach)));
  }
  // Aerodynamic generalised forces: a slice's elastic state comes from
  // MotionAt-equivalent shapes (SliceAerodynamics::ElasticStates) and its
  // modal force from SliceAerodynamics::GeneralizedForce; other distributed
  // loads add theirs with kane.AddModalForce. The whole-vehicle model acts on
  // the rigid coordinates only.
  return air;
}

// --- 8. Thrust at each pivot along the (deflected, misaligned) nozzle axis ---
void LaunchVehiclePlant::ApplyThrust(double t, double pressure_Pa, SignalValues* values, LvNozzleKane* kane) const {
  for (int k = 0; k < num_nozzles(); ++k) {
    const ThrustParams& th = nozzle_assembly(k).thrust;
    const double thrust =
        values->Route(ThrustSignal0(k) + kThrust, plant_steps::NetThrust(th.thrust(t), pressure_Pa, th.exit_area));
    const Eigen::Vector3d thrust_N =
        plant_steps::ThrustInNozzleAxes(thrust, th.misalignment_pitch, th.misalignment_yaw);
    // R_BN_deformed = R_el R_BN: the thrust follows the elastic slope at the pivot.
    kane->AddForceAtPivot(kane->R_BN_deformed(k) * thrust_N, k);
  }
}

// --- Gravity (central field) and gravity-gradient torques ---
void LaunchVehiclePlant::ApplyGravity(const EvalState& s, const BodyKinematics& body,
                                      const LvNozzleMassProperties& mass, LvNozzleKane* kane) const {
  const EarthParams& earth = vehicle_.earth;
  if (!earth.gravity) return;
  const int K = num_nozzles();
  const Eigen::Vector3d r_b_ec = body.earth_centre_to_site + s.r + s.R_IB * mass.lv_cg;
  kane->AddForceOnLv(mass.lv_cg, s.R_IB.transpose() * (mass.lv_mass * Gravity(earth.mu, r_b_ec)));
  for (int k = 0; k < K; ++k) {
    const Eigen::Vector3d r_n_ec = body.earth_centre_to_site + s.r + s.R_IB * kane->nozzle_cg(k);
    kane->AddNozzleWeight(
        s.R_IB.transpose() * (mass.nozzles[static_cast<std::size_t>(k)].mass * Gravity(earth.mu, r_n_ec)), k);
  }
  if (!earth.gravity_gradient) return;
  kane->AddTorqueOnLv(GravityGradientTorque(earth.mu, s.R_IB.transpose() * r_b_ec, mass.lv_inertia));
  for (int k = 0; k < K; ++k) {
    const Eigen::Vector3d r_n_ec = body.earth_centre_to_site + s.r + s.R_IB * kane->nozzle_cg(k);
    const Eigen::Matrix3d J_n_B =
        kane->R_BN(k) * mass.nozzles[static_cast<std::size_t>(k)].inertia * kane->R_BN(k).transpose();
    kane->AddTorqueOnNozzle(GravityGradientTorque(earth.mu, s.R_IB.transpose() * r_n_ec, J_n_B), k);
  }
}

// --- 9. Coupled solution and pivot reactions ---
LvNozzleAcceleration LaunchVehiclePlant::SolveAndRouteHinges(const LvNozzleKane& kane, bool clamped,
                                                             SignalValues* values) const {
  const MassMatrixFormulation formulation = vehicle_.model.formulation == ModelParams::Formulation::kDense
                                                ? MassMatrixFormulation::kDense
                                                : MassMatrixFormulation::kSchur;
  // Clamped nozzles are locked to the LV: all of them when one is (the
  // prescribed-motion solve with zero nozzle acceleration), angles held.
  const LvNozzleAcceleration acc =
      clamped ? kane.SolvePrescribedNozzle(Eigen::VectorXd::Zero(2 * num_nozzles())) : kane.Solve(formulation);
  for (int k = 0; k < num_nozzles(); ++k) {
    const HingeReaction hinge = kane.Reaction(acc, k);
    const int tb = ThrustSignal0(k);
    values->Route(tb + kHingeFx, hinge.force.x());
    values->Route(tb + kHingeFy, hinge.force.y());
    values->Route(tb + kHingeFz, hinge.force.z());
    values->Route(tb + kHingeTx, hinge.torque.x());
    values->Route(tb + kHingeTy, hinge.torque.y());
    values->Route(tb + kHingeTz, hinge.torque.z());
  }
  return acc;
}

// --- State derivative ---
void LaunchVehiclePlant::WriteStateDerivative(const Eigen::VectorXd& x, const EvalState& s, const ElasticMotion& el,
                                              const LvNozzleAcceleration& acc, const Eigen::VectorXd& motor_accel,
                                              const Eigen::VectorXd& integral_rate, Eigen::VectorXd* xdot) const {
  const int nm = num_modes_;
  xdot->segment<3>(kXPos) = s.v;
  xdot->segment<3>(kXVel) = acc.velocity_dot_I;
  // q' = 1/2 q (x) (0, w), on the stored (not renormalised) quaternion.
  const Eigen::Quaterniond qw(0, s.w.x(), s.w.y(), s.w.z());
  const Eigen::Quaterniond qd = s.q_raw * qw;
  xdot->segment<4>(kXQuat) = 0.5 * WxyzFromQuaternion(qd);
  xdot->segment<3>(kXRate) = acc.omega_dot;
  for (int k = 0; k < num_nozzles(); ++k) {
    const int o = kXPerNozzle * k;
    if (s.clamped) {
      xdot->segment<2>(kXNoz + o).setZero();
    } else {
      xdot->segment<2>(kXNoz + o) = s.delta_rates.segment<2>(2 * k);
    }
    xdot->segment<2>(kXNozRate + o) = acc.delta_ddot.segment<2>(2 * k);
    xdot->segment<2>(kXMotor + o) = x.segment<2>(kXMotorRate + o);
    xdot->segment<2>(kXMotorRate + o) = motor_accel.segment<2>(2 * k);
  }
  if (nm > 0) {
    xdot->segment(kModalX(), nm) = el.eta_rate;
    xdot->segment(kModalX() + nm, nm) = acc.eta_ddot;
  }
  xdot->segment(kTvcX(), num_integrals_) = integral_rate;
}

// --- 10. Bending moments by the mode-displacement method ---
void LaunchVehiclePlant::RouteBendingMoments(const ElasticMotion& el, SignalValues* values) const {
  if (num_modes_ == 0 || load_stations_.empty()) return;
  for (std::size_t l = 0; l < load_stations_.size(); ++l) {
    const Eigen::Vector2d m = plant_steps::ModeDisplacementMoments(el.modes.condition(), el.eta, l);
    values->Route(load_signal0_ + 2 * static_cast<int>(l), m(0));
    values->Route(load_signal0_ + 2 * static_cast<int>(l) + 1, m(1));
  }
}

}  // namespace lvlin
