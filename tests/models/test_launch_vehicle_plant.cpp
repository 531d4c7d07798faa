// LaunchVehiclePlant against closed forms: free fall, thrust-only vertical
// acceleration, the rigid thrust-moment limit, the hinge reaction, the
// tangent-space Retract/Local pair, symmetric decoupling of pitch and yaw,
// loop openings, the TVC small loop's design point and bad parameters.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "app/case_file.h"
#include "lib/errors.h"
#include "models/case_loader.h"
#include "models/launch_vehicle_plant.h"
#include "models/piston.h"
#include "tests/utilities/test_vehicle.h"
#include "models/rotation.h"

namespace lvlin {
namespace {

struct Eval {
  SignalValues values;
  Eigen::VectorXd xdot;
};

Eval EvaluatePlant(const LaunchVehiclePlant& plant, double t, const Eigen::VectorXd& x,
         const SignalInjection* inj = nullptr) {
  Eval e;
  e.xdot = Eigen::VectorXd::Constant(plant.num_states(), std::nan(""));
  plant.Evaluate(t, x, inj, &e.values, &e.xdot);
  return e;
}

double Computed(const LaunchVehiclePlant& plant, const Eval& e, const char* name) {
  return e.values.computed(plant.signal(name));
}

// Tangent-space time derivative: xdot with the quaternion rate replaced by
// the body rate it implies, 2 vec(q^-1 q').
Eigen::VectorXd TangentRate(const LaunchVehiclePlant& plant, const Eigen::VectorXd& x,
                            const Eigen::VectorXd& xdot) {
  const StateBlock att = plant.attitude();
  Eigen::VectorXd d(plant.num_tangent());
  d.head(att.dx) = xdot.head(att.x);
  const Eigen::Quaterniond q = QuaternionFromWxyz(x.segment<4>(att.x));
  const Eigen::Quaterniond qd = QuaternionFromWxyz(xdot.segment<4>(att.x));
  d.segment<3>(att.dx) = 2.0 * (q.conjugate() * qd).vec() / q.squaredNorm();
  d.tail(plant.num_tangent() - att.dx - 3) = xdot.tail(plant.num_states() - att.x - 4);
  return d;
}

// Central differences on the manifold: A = d(tangent rate)/d(dx).
Eigen::MatrixXd TangentJacobian(const LaunchVehiclePlant& plant, double t, const Eigen::VectorXd& x,
                                const SignalInjection* inj) {
  const int n = plant.num_tangent();
  const Eigen::VectorXd scale = plant.tangent_scale(x);
  Eigen::MatrixXd A(n, n);
  for (int k = 0; k < n; ++k) {
    const double h = 1e-3 * scale(k);
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(n);
    dx(k) = h;
    const Eigen::VectorXd xp = plant.Retract(x, dx), xm = plant.Retract(x, -dx);
    A.col(k) = (TangentRate(plant, xp, EvaluatePlant(plant, t, xp, inj).xdot) -
                TangentRate(plant, xm, EvaluatePlant(plant, t, xm, inj).xdot)) /
               (2 * h);
  }
  return A;
}

VehicleCase NoThrustNoAero() {
  VehicleCase c = testing::TestVehicle();
  c.thrust.thrust = Table1D::Constant(0);
  c.aero.enabled = false;
  return c;
}

TEST(LaunchVehiclePlant, FreeFallAtTheLaunchSite) {
  const LaunchVehiclePlant plant(NoThrustNoAero());
  const Eigen::VectorXd x = plant.InitialState();
  const Eval e = EvaluatePlant(plant, 0.0, x);
  ASSERT_TRUE(e.xdot.allFinite());
  const double R = plant.vehicle().earth.radius, mu = plant.vehicle().earth.mu;
  // The body origin falls with the CG (no rotation): g at the CG altitude.
  const double g_cg = mu / std::pow(R + 12.0, 2);
  const Eigen::Vector3d a = e.xdot.segment<3>(plant.velocity().x);
  EXPECT_NEAR(a.x(), -g_cg, 2e-6 * g_cg);
  EXPECT_NEAR(a.y(), 0.0, 1e-12);
  EXPECT_NEAR(a.z(), 0.0, 1e-12);
  EXPECT_LT(e.xdot.segment<3>(plant.body_rate().x).norm(), 1e-12);
  EXPECT_NEAR(Computed(plant, e, "body.altitude"), 12.0, 1e-9);
}

TEST(LaunchVehiclePlant, ThrustOnlyVerticalAcceleration) {
  // (T - m g) / m at lift-off, nozzle undeflected; aerodynamics on (zero
  // airspeed, calm air: no force).
  const LaunchVehiclePlant plant(testing::TestVehicle());
  const Eigen::VectorXd x = plant.InitialState();
  const Eval e = EvaluatePlant(plant, 0.0, x);
  const double T = 2.2e6, m = 137000;
  const double g = plant.vehicle().earth.mu / std::pow(plant.vehicle().earth.radius + 12.0, 2);
  const double expected = (T - m * g) / m;
  EXPECT_NEAR(e.xdot(plant.velocity().x), expected, 1e-6 * expected);
  EXPECT_LT(e.xdot.segment<3>(plant.body_rate().x).norm(), 1e-12);
  EXPECT_LT(e.xdot.segment<2>(plant.nozzle_rate().x).norm(), 1e-9);
  // The pivot holds the nozzle back against the thrust: F_h,x = -T (1 - m_n / M).
  EXPECT_NEAR(Computed(plant, e, "nozzle.hinge_force.x"), -T * (1 - 800.0 / m), 1e-6 * T);
  EXPECT_NEAR(Computed(plant, e, "thrust.force"), T, 1e-9);
}

TEST(LaunchVehiclePlant, RigidLimitPitchAccelerationForAnImposedNozzleAngle) {
  // Massless nozzle (tiny inertia so the nozzle coordinates stay defined),
  // no aerodynamics, no pivot stiffness, no gravity, rods unloaded: the
  // vehicle's pitch acceleration is -T l_c delta / J.
  VehicleCase c = testing::TestVehicle();
  c.aero.enabled = false;
  c.earth.gravity = false;
  c.nozzle.mass = 0;
  c.nozzle.cg_offset = 0;
  c.nozzle.inertia_cg = Eigen::Matrix3d::Identity() * 1e-3;
  c.nozzle.stiffness_pitch = c.nozzle.stiffness_yaw = 0;
  c.nozzle.damping_pitch = c.nozzle.damping_yaw = 0;
  const LaunchVehiclePlant plant(c);
  Eigen::VectorXd x = plant.InitialState();
  const double delta = 1e-5;
  x(plant.nozzle_angle().x) = delta;
  // Motor screws at the geometric strokes: no rod force.
  for (int i = 0; i < 2; ++i)
    x(plant.motor_position().x + i) =
        ComputePistonKinematics(c.pistons[i], {c.nozzle.pivot_station, 0, 0}, {delta, 0}, {0, 0}).stroke;
  const Eval e = EvaluatePlant(plant, 0.0, x);
  const double T = 2.2e6, l_c = 12.0 - 2.0, J = 8.0e6;
  const double q_dot = e.xdot(plant.body_rate().x + 1);
  EXPECT_NEAR(q_dot, -T * l_c * delta / J, 1e-6 * T * l_c * delta / J);
  EXPECT_NEAR(Computed(plant, e, "piston2.force"), 0.0, 1e-6);
}

TEST(LaunchVehiclePlant, HingeTorqueAlongTheGimbalAxesIsTheFlexsealTorque) {
  // Deflected nozzle, rods loaded, rates non-zero: the pivot reaction from the
  // coupled solution carries exactly -K delta - C delta' about the gimbal axes.
  const LaunchVehiclePlant plant(testing::TestVehicle());
  Eigen::VectorXd x = plant.InitialState();
  x.segment<2>(plant.nozzle_angle().x) << 0.03, -0.02;
  x.segment<2>(plant.nozzle_rate().x) << 0.1, 0.2;
  x.segment<3>(plant.body_rate().x) << 0.01, -0.02, 0.03;
  x.segment<2>(plant.motor_position().x) << 0.01, 0.02;
  const Eval e = EvaluatePlant(plant, 3.0, x);
  const Eigen::Vector3d tau(Computed(plant, e, "nozzle.hinge_torque.x"), Computed(plant, e, "nozzle.hinge_torque.y"),
                            Computed(plant, e, "nozzle.hinge_torque.z"));
  const Eigen::Vector3d axis_pitch = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d axis_yaw = RotY(0.03) * Eigen::Vector3d::UnitZ();
  const NozzleParams& n = plant.vehicle().nozzle;
  EXPECT_NEAR(axis_pitch.dot(tau), -n.stiffness_pitch * 0.03 - n.damping_pitch * 0.1, 1e-6 * 3e4);
  EXPECT_NEAR(axis_yaw.dot(tau), n.stiffness_yaw * 0.02 - n.damping_yaw * 0.2, 1e-6 * 3e4);
}

TEST(LaunchVehiclePlant, RetractLocalRoundTrip) {
  const LaunchVehiclePlant plant(testing::TestVehicle());
  Eigen::VectorXd x = plant.InitialState();
  x.segment<4>(plant.attitude().x) = WxyzFromQuaternion(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())));
  std::srand(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd dx = 0.5 * Eigen::VectorXd::Random(plant.num_tangent());
    const Eigen::VectorXd y = plant.Retract(x, dx);
    EXPECT_NEAR(y.segment<4>(plant.attitude().x).norm(), 1.0, 1e-14);
    EXPECT_LT((plant.Local(x, y) - dx).norm(), 1e-12);
  }
  // Retract(x, Local(x, y)) = y for a rotation of 2.5 rad.
  Eigen::VectorXd y = x;
  y.segment<4>(plant.attitude().x) = WxyzFromQuaternion(
      QuaternionFromWxyz(x.segment<4>(plant.attitude().x)) * QuaternionExp(Eigen::Vector3d(0, 2.5, 0)));
  y(0) += 3.0;
  const Eigen::VectorXd back = plant.Retract(x, plant.Local(x, y));
  EXPECT_LT((back - y).norm(), 1e-12);
  // Body-side error: q exp(dtheta/2) rotates about the BODY axis.
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(plant.num_tangent());
  dx(plant.attitude().dx + 1) = 0.1;
  const Eigen::Quaterniond q1 = QuaternionFromWxyz(plant.Retract(x, dx).segment<4>(plant.attitude().x));
  const Eigen::Quaterniond q0 = QuaternionFromWxyz(x.segment<4>(plant.attitude().x));
  EXPECT_LT(((q0.conjugate() * q1).toRotationMatrix() - RotY(0.1)).norm(), 1e-14);
}

TEST(LaunchVehiclePlant, EulerAnglesFollowTheLaunchFrame) {
  VehicleCase c = testing::TestVehicle();
  c.launch.azimuth = 90 * std::numbers::pi / 180;  // east
  c.initial.pitch = 0.3;
  c.initial.yaw = -0.05;
  c.initial.roll = 0.2;
  const LaunchVehiclePlant plant(c);
  const Eval e = EvaluatePlant(plant, 0.0, plant.InitialState());
  EXPECT_NEAR(Computed(plant, e, "body.pitch"), 0.3, 1e-12);
  EXPECT_NEAR(Computed(plant, e, "body.yaw"), -0.05, 1e-12);
  EXPECT_NEAR(Computed(plant, e, "body.roll"), 0.2, 1e-12);
  // Positive pitch tilts the nose towards the azimuth (east = +y_I).
  const Eigen::Quaterniond q = QuaternionFromWxyz(plant.InitialState().segment<4>(plant.attitude().x));
  const Eigen::Vector3d nose = q * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(nose.y(), std::sin(0.3) * std::cos(0.05), 1e-12);
}

// Pitch-plane and yaw-plane tangent coordinates of the reference vehicle:
// piston1 steers yaw, piston2 pitch.
struct Planes {
  std::vector<int> pitch, yaw;
};
Planes PlaneCoordinates(const LaunchVehiclePlant& p) {
  Planes s;
  // Pitch about y_B moves the nose in x-z: position/velocity z, attitude y,
  // rate q, nozzle pitch, piston 2, pitch controller.
  s.pitch = {p.position().dx + 2, p.velocity().dx + 2, p.attitude().dx + 1, p.body_rate().dx + 1,
             p.nozzle_angle().dx, p.nozzle_rate().dx, p.motor_position().dx + 1, p.motor_rate().dx + 1};
  s.yaw = {p.position().dx + 1, p.velocity().dx + 1, p.attitude().dx + 2, p.body_rate().dx + 2,
           p.nozzle_angle().dx + 1, p.nozzle_rate().dx + 1, p.motor_position().dx, p.motor_rate().dx};
  const StateBlock cp = p.controller(0), cy = p.controller(1);
  for (int k = 0; k < cp.dx_size; ++k) s.pitch.push_back(cp.dx + k);
  for (int k = 0; k < cy.dx_size; ++k) s.yaw.push_back(cy.dx + k);
  return s;
}

TEST(LaunchVehiclePlant, SymmetricVehicleDecouplesPitchAndYaw) {
  // Lift-off with a steady speed along the axis (so aerodynamics act) and the
  // GNC loop closed: every pitch-yaw block of A vanishes to round-off.
  VehicleCase c = testing::TestVehicle();
  c.initial.velocity = {60, 0, 0};
  c.initial.position = {1500, 0, 0};
  const LaunchVehiclePlant plant(c);
  const Eigen::VectorXd x = plant.InitialState();
  const Eigen::MatrixXd A = TangentJacobian(plant, 3.0, x, nullptr);  // programme still vertical
  ASSERT_TRUE(A.allFinite());
  const Planes s = PlaneCoordinates(plant);
  double coupling = 0, direct = 0;
  for (int i : s.pitch)
    for (int j : s.yaw) {
      coupling = std::max({coupling, std::abs(A(i, j)) * plant.tangent_scale(x)(j) / plant.tangent_scale(x)(i),
                           std::abs(A(j, i)) * plant.tangent_scale(x)(i) / plant.tangent_scale(x)(j)});
    }
  for (int i : s.pitch)
    for (int j : s.pitch)
      direct = std::max(direct, std::abs(A(i, j)) * plant.tangent_scale(x)(j) / plant.tangent_scale(x)(i));
  EXPECT_LT(coupling, 1e-8 * direct) << "scaled coupling " << coupling << " vs " << direct;
  // And the two planes are mirror images: A(pitch, pitch) equals A(yaw, yaw)
  // up to the sign flips of the mirror y <-> -z.
  const Eigen::VectorXd sc = plant.tangent_scale(x);
  for (size_t a = 0; a < s.pitch.size(); ++a)
    for (size_t b = 0; b < s.pitch.size(); ++b) {
      const double p = A(s.pitch[a], s.pitch[b]), y = A(s.yaw[a], s.yaw[b]);
      EXPECT_NEAR(std::abs(p), std::abs(y), 1e-6 * direct * sc(s.pitch[a]) / sc(s.pitch[b]) + 1e-6 * std::abs(p))
          << a << "," << b;
    }
}

TEST(LaunchVehiclePlant, TvcSmallLoopNearItsDesignPoint) {
  // With the GNC loop opened at gnc.piston_cmd, the TVC small loop's
  // dominant poles sit near the 6.4 Hz, zeta 0.7 design point
  // (tests/utilities/test_vehicle.h); body coupling and rod compliance move
  // them a little.
  const LaunchVehiclePlant plant(testing::TestVehicle());
  const Eigen::VectorXd x = plant.InitialState();
  SignalInjection inj = SignalInjection::None(plant.signals());
  for (int id : plant.signals().Resolve("gnc.piston_cmd")) inj.opened[id] = 1;
  const Eigen::MatrixXd A = TangentJacobian(plant, 0.0, x, &inj);
  Eigen::EigenSolver<Eigen::MatrixXd> eig(A);
  int found = 0;
  for (int k = 0; k < eig.eigenvalues().size(); ++k) {
    const std::complex<double> l = eig.eigenvalues()(k);
    if (l.imag() <= 0) continue;
    const double wn = std::abs(l), zeta = -l.real() / wn, f = wn / (2 * std::numbers::pi);
    if (f > 4 && f < 9) {
      ++found;
      RecordProperty("tvc_pole_" + std::to_string(found), std::to_string(f) + " Hz, zeta " + std::to_string(zeta));
      EXPECT_NEAR(f, 6.4, 0.02 * 6.4);
      EXPECT_NEAR(zeta, 0.7, 0.02);
    }
  }
  EXPECT_EQ(found, 2);  // one per actuator
}

TEST(LaunchVehiclePlant, OpeningsCutTheGncAndTvcLoops) {
  const LaunchVehiclePlant plant(testing::TestVehicle());
  const Eigen::VectorXd x = plant.InitialState();
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(plant.num_tangent());
  dx(plant.attitude().dx + 2) = 1e-3;  // yaw the vehicle
  const Eigen::VectorXd xp = plant.Retract(x, dx);
  const int cmd1 = plant.signal("piston1.cmd");
  // Closed: the yaw error reaches piston 1's command.
  EXPECT_GT(std::abs(EvaluatePlant(plant, 0, xp).values.used(cmd1)), 1e-4);
  // Opened at gnc.piston_cmd: the used command is the opened value (0).
  SignalInjection inj = SignalInjection::None(plant.signals());
  for (int id : plant.signals().Resolve("gnc.piston_cmd")) inj.opened[id] = 1;
  const Eval open = EvaluatePlant(plant, 0, xp, &inj);
  EXPECT_EQ(open.values.used(cmd1), 0.0);
  EXPECT_GT(std::abs(open.values.computed(cmd1)), 1e-4);  // still measured
  // The motor force of piston 1 reacts to its stroke unless piston1.motor_cmd is opened.
  Eigen::VectorXd xs = x;
  xs(plant.nozzle_angle().x + 1) = 1e-3;
  const int motor1 = plant.signal("piston1.motor_cmd");
  EXPECT_GT(std::abs(EvaluatePlant(plant, 0, xs, &inj).values.used(motor1)), 1.0);
  inj.opened[motor1] = 1;
  EXPECT_EQ(EvaluatePlant(plant, 0, xs, &inj).values.used(motor1), 0.0);
  // An input point: a perturbation of piston1.cmd adds to the used value.
  inj.delta(cmd1) = 2e-3;
  EXPECT_EQ(EvaluatePlant(plant, 0, xs, &inj).values.used(cmd1), 2e-3);
}

TEST(LaunchVehiclePlant, GustAmplitudeIsAnInputPoint) {
  VehicleCase c = testing::TestVehicle();
  c.environment.wind.SetGust({9.0, 12.0, 400.0, 90.0});  // from the east, centred at the CG altitude
  const LaunchVehiclePlant plant(c);
  const Eigen::VectorXd x = plant.InitialState();
  const Eval e = EvaluatePlant(plant, 0.0, x);
  EXPECT_NEAR(Computed(plant, e, "wind.gust.amplitude"), 9.0, 0);
  EXPECT_NEAR(Computed(plant, e, "wind.speed"), 9.0, 1e-9);
  // Air moving west (-y_I): the vehicle moves east relative to the air. At
  // azimuth 0 the launch frame has z_L south and y_L west, so that is -y_B.
  EXPECT_NEAR(Computed(plant, e, "aero.beta"), -std::atan2(9.0, 0.1), 1e-12);
  SignalInjection inj = SignalInjection::None(plant.signals());
  inj.delta(plant.signal("wind.gust.amplitude")) = 1.0;
  EXPECT_NEAR(Computed(plant, EvaluatePlant(plant, 0.0, x, &inj), "wind.speed"), 10.0, 1e-9);
}

// Perturbs every scalar signal of `plant` in turn (its delta) and returns, per
// signal, the largest change it caused in the state derivative or in another
// signal's used value.
std::vector<double> ChangeFromEachSignal(const LaunchVehiclePlant& plant) {
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(plant.num_tangent());
  dx(plant.attitude().dx + 1) = 2e-3;  // pitch and yaw the vehicle a little
  dx(plant.attitude().dx + 2) = 1e-3;
  const Eigen::VectorXd x = plant.Retract(plant.InitialState(), dx);
  const Eval base = EvaluatePlant(plant, 0.0, x);
  const SignalRegistry& reg = plant.signals();
  std::vector<double> changes;
  for (int id = 0; id < reg.size(); ++id) {
    SignalInjection inj = SignalInjection::None(reg);
    inj.delta(id) = 1e-2;
    const Eval e = EvaluatePlant(plant, 0.0, x, &inj);
    double change = (e.xdot - base.xdot).cwiseAbs().maxCoeff();
    for (int other = 0; other < reg.size(); ++other)
      if (other != id) change = std::max(change, std::abs(e.values.used(other) - base.values.used(other)));
    changes.push_back(change);
  }
  return changes;
}

TEST(LaunchVehiclePlant, SignalUseMatchesWhatAnInjectionChanges) {
  // The registry's SignalUse is what refuses a readout as an input point or
  // an opening: check it against the plant itself. A perturbation of a
  // routed signal reaches the state derivative or another signal; one of a
  // readout changes nothing but its own used value. The shipped cases with
  // bending modes, slices and loads, and a gust at the CG altitude so that
  // every path carries a signal.
  for (const char* name : {"liftoff", "heavy_lift"}) {
    SCOPED_TRACE(name);
    VehicleCase c = LoadCase(std::string(LVLIN_SOURCE_DIR) + "/cases/" + name + ".toml");
    c.environment.wind.SetGust({9.0, 12.0, 400.0, 90.0});
    const LaunchVehiclePlant plant(c);
    const SignalRegistry& reg = plant.signals();
    const std::vector<double> change = ChangeFromEachSignal(plant);
    int routed = 0;
    for (int id = 0; id < reg.size(); ++id) {
      const std::string& s = reg.spec(id).name;
      if (reg.spec(id).use == SignalUse::kReadout) {
        EXPECT_EQ(change[id], 0.0) << s << " is a readout, but a perturbation of it changed the plant";
        continue;
      }
      ++routed;
      // One nozzle cannot roll the vehicle: its mixing has no roll column,
      // so the roll channel's routed signals reach nothing there.
      if (plant.num_nozzles() == 1 && (s == "gnc.roll_error" || s == "gnc.roll_cmd"))
        EXPECT_EQ(change[id], 0.0) << s;
      else
        EXPECT_GT(change[id], 0.0) << s << " is routed, but a perturbation of it changed nothing";
    }
    // Routed: 3 IMU angles, the GNC chain (3 references, errors, commands),
    // 2 piston commands and 4 piston signals per piston per nozzle, 3 wind
    // inputs and one thrust per nozzle.
    const int K = plant.num_nozzles();
    EXPECT_EQ(routed, 3 + 9 + K * (2 + 8 + 1) + 3);
  }
}

TEST(LaunchVehiclePlant, BadParametersNameTheKey) {
  VehicleCase c = testing::TestVehicle();
  c.source_file = "cases/bad.toml";
  c.nozzle.mass = -1;
  try {
    LaunchVehiclePlant plant(c);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "cases/bad.toml: nozzle.mass: must be non-negative, got -1");
  }
  c = testing::TestVehicle();
  c.pistons[1].rod_stiffness = 0;
  EXPECT_THROW(LaunchVehiclePlant{c}, InputError);
  c = testing::TestVehicle();
  Eigen::MatrixXd bad(2, 6);
  bad << 1.6e5, 8e6, 8e6, 0, 0, 0, 1.6e5, 8e6, 8e6, 9e6, 0, 0;  // not positive definite at t = 107 s
  c.mass.inertia = TableVec({0, 107}, bad);
  try {
    LaunchVehiclePlant plant(c);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("mass.inertia: inertia at t = ", 0), 0u) << what;
    EXPECT_NE(what.find("s minus the nozzle's is not positive definite"), std::string::npos) << what;
  }
}

TEST(PistonGeometry, StrokeAgainstNozzleAngleAndCrossCoupling) {
  const VehicleCase c = testing::TestVehicle();
  const Eigen::Vector3d pivot(c.nozzle.pivot_station, 0, 0);
  // Piston 1 (radial +y_B, anchor 1.2 m forward): exact stroke for a yaw angle.
  const double arm = 1.35, len = 1.2, d = 5 * std::numbers::pi / 180;
  const double exact = std::hypot(len + arm * std::sin(d), arm * (1 - std::cos(d))) - len;
  EXPECT_NEAR(ComputePistonKinematics(c.pistons[0], pivot, {0, d}, {0, 0}).stroke, exact, 1e-14);
  // Stroke Jacobian at zero: diagonal in the steering pairs, no coupling.
  const Eigen::Matrix2d j0 = StrokeJacobian(c.pistons, pivot, Eigen::Vector2d::Zero());
  EXPECT_NEAR(j0(0, 1), arm, 1e-14);  // piston1 per yaw
  EXPECT_NEAR(j0(1, 0), arm, 1e-14);  // piston2 per pitch
  EXPECT_NEAR(j0(0, 0), 0.0, 1e-14);
  EXPECT_NEAR(j0(1, 1), 0.0, 1e-14);
  // Deflected in pitch by 3 deg, piston 1 (yaw) feels pitch: small but not zero.
  const Eigen::Vector2d d3(3 * std::numbers::pi / 180, 0.02);
  const Eigen::Matrix2d j3 = StrokeJacobian(c.pistons, pivot, d3);
  EXPECT_GT(std::abs(j3(0, 0)), 1e-4 * arm);
  EXPECT_LT(std::abs(j3(0, 0)), 0.05 * arm);
  // Against central differences of the exact geometry, and the stroke rate.
  for (int col = 0; col < 2; ++col) {
    Eigen::Vector2d h = Eigen::Vector2d::Zero();
    h(col) = 1e-6;
    for (int i = 0; i < 2; ++i) {
      const double fd = (ComputePistonKinematics(c.pistons[i], pivot, d3 + h, {0, 0}).stroke -
                         ComputePistonKinematics(c.pistons[i], pivot, d3 - h, {0, 0}).stroke) /
                        2e-6;
      EXPECT_NEAR(j3(i, col), fd, 1e-8);
    }
  }
  const Eigen::Vector2d rate(0.3, -0.7);
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(ComputePistonKinematics(c.pistons[i], pivot, d3, rate).stroke_rate, j3.row(i).dot(rate), 1e-12);
}

// The single-nozzle plant's state derivative and every signal, recorded (as
// exact hex floats) from the plant before it was generalised to K nozzles, at
// one perturbed state per case and formulation: the K-nozzle code must give
// the single-nozzle vehicle's numbers bit for bit. The recordings predate
// the integral action of the TVC loops: the test gives the cases back their
// proportional loops of then (position gain 24.82 1/s, rate gain
// 8.2226e4 N s/m, no integral), which must still reproduce them exactly.
struct RecordedEvaluation {
  const char* case_name;
  bool dense;
  std::vector<double> xdot, signals;
};

const std::vector<RecordedEvaluation>& Recorded() {
  static const std::vector<RecordedEvaluation> r = {
    {"liftoff", false,
     {
      -0x1.b17be5da66d35p-3, 0x1.e7a1293de2478p-3, 0x1.33d3c44f70f66p-3, 0x1.be14c31285ea7p+2,
      -0x1.dc83737732c73p+2, -0x1.8f78365e5451dp+3, -0x1.d61d02afe014p-17, -0x1.2da9804f6d3abp-20,
      -0x1.87f9881315293p-12, -0x1.86306da51aa53p-10, -0x1.ee7c8f364903ep-9, 0x1.868f01bbd3787p-1,
      -0x1.cc4f9864e4788p-2, -0x1.8ad0f612d51d6p-6, 0x1.5532211c82736p-6, -0x1.412ee9075237p+9,
      0x1.7bb4cb620b6f1p+8, -0x1.8d2f671861157p-7, 0x1.d77440409a306p-6, -0x1.c5b0ed61631eap+8,
      0x1.74ed5c13dbd7ep+9, -0x1.890ef1c21c405p-9, 0x1.3cd41e9c6fca6p-12, -0x1.4ae1e5cb93842p+5,
      -0x1.1485694d61edcp-10, -0x1.5b3988e8af387p-9, -0x1.6a4e74d9813f6p+8, -0x1.013f5cc6b7845p+4,
      -0x1.206f0af6c0b1ep+1, 0x1.74756d17f035ap+6, -0x1.c06951a39f751p+1, -0x1.67f5861051455p+5,
      0x1.5b57438ba5041p+5, 0x1.1b53ad4d821ebp+11, 0x1.26b1ea5921ac6p+9, 0x1.2390e1f17973ap+13,
      0x1.93f6abc4791b1p+10, -0x1.bfde1d03b9678p+9, -0x1.d4619c2abb679p+10,
     },
     {
      -0x1.9bdf30f762646p-11, 0x1.85aa5751f18e8p-9, -0x1.6ab28182c3ecdp-9, 0x1.90ccd78011731p-16,
      -0x1.86545d737d83ap-9, 0x1.85cf3ba2828e7p-11, 0x1.a5b3ce72p+3, 0x1.54467a232c9d7p-2,
      -0x1.a20e7d992aaffp-13, 0x1.4b81fc326558bp-9, -0x1.6ae89f204acfp-9, 0x1.90ccd78011731p-16,
      -0x1.d880c9041094p-4, 0x1.c1a909bcd26c2p-4, 0x0p+0, 0x0p+0, 0x0p+0, -0x1.a20e7d992aaffp-13,
      0x1.4b81fc326558bp-9, -0x1.6ae89f204acfp-9, -0x1.8ea4f830c1623p+7, 0x1.39091fe26e51bp+9, -0x0p+0,
      0x1.a6991e3e7b54bp+9, -0x1.0d15c120e8ef2p+8, -0x1.0d31fb77cb4p-9, 0x1.999999999999ap-2,
      0x1.08be24daeb9edp+15, 0x1.7eeace503599dp+18, 0x1.eb07b88617f2ap-10, 0x1.e299f5bf778p-9,
      -0x1.999999999999ap-2, -0x1.1370f396f93c7p+15, -0x1.30c3ef792a9ap+19, -0x1.503922c472a9ep-9,
      0x1.6d3796ee2528bp-9, -0x1.7f212f2e7a27ap-10, -0x1.8ad0f612d51d6p-6, 0x1.5532211c82736p-6, 0x0p+0,
      0x0p+0, 0x1.2p+3, 0x1.44767c460d0ebp+2, -0x1.6fba35995e5fp+0, -0x1.855f74c9cfb4fp+0,
      0x1.00945d90914a9p-6, 0x1.15e1c190c8af3p+4, 0x1.18c3p+21, -0x1.33a5b7bc35219p+21,
      -0x1.02a57dc8badd4p+18, -0x1.935e50cc566ep+18, 0x1.035caece4203ap+10, -0x1.1150b3386e6p+11,
      0x1.09e8cbaecdcp+10, -0x1.5552357dd42dap+0, -0x1.800821f5d062bp+0, -0x1.620ab9cb84c4ap+0,
      -0x1.8133f3545c11ap+0, -0x1.69ec1d8a16c03p+0, -0x1.823301751bcaep+0, -0x1.6ed75573ed4f3p+0,
      -0x1.8307bc5e62812p+0, -0x1.71c00459b6b51p+0, -0x1.83b59a4450a5ep+0, -0x1.732ec252ce7c1p+0,
      -0x1.8441ebf38954cp+0, -0x1.7376bd7b92389p+0, -0x1.84b3f9350e4e8p+0, -0x1.72ab0d6027cf4p+0,
      -0x1.8502ca57999e1p+0, -0x1.700aa8046b71dp+0, -0x1.84dfc1f0b807cp+0, -0x1.6cbc77ab64d8dp+0,
      -0x1.84c541cd5f17dp+0, -0x1.698c3ee9538edp+0, -0x1.84bca83bd6621p+0, -0x1.6718b9ea32dfbp+0,
      -0x1.84c69ea9eabcbp+0, -0x1.65991d8f153fep+0, -0x1.84e80c93cf3e9p+0, -0x1.6616fa625f25fp+0,
      -0x1.85263b6b543b6p+0, -0x1.6899503193f1fp+0, -0x1.8576d03d5042cp+0, -0x1.6c1bbb1af0f35p+0,
      -0x1.85ce7c848523p+0, -0x1.6f9217542bde1p+0, -0x1.8621973118aeap+0, -0x1.7257e6924e36fp+0,
      -0x1.86660c45a0c71p+0, -0x1.73e031513c812p+0, -0x1.868d024df7085p+0, -0x1.749774fdcca82p+0,
      -0x1.869f19e9fd8dfp+0, -0x1.74f21140d5fa1p+0, -0x1.86a6f8d6f22ccp+0, -0x1.74b38a6656e48p+0,
      -0x1.869dc55c9a254p+0, -0x1.73bcc7a3b8b51p+0, -0x1.868154ff08bb6p+0, -0x1.7201fe563b701p+0,
      -0x1.86531238959dfp+0, -0x1.702bb6a10dcbcp+0, -0x1.86263ce931b17p+0, -0x1.6eabf3342a294p+0,
      -0x1.860453c5d9b35p+0, -0x1.6cf0cc04797b4p+0, -0x1.85dfc3701499cp+0, -0x1.6af6f672d1c9cp+0,
      -0x1.85b908a562603p+0, -0x1.68ba251c1a285p+0, -0x1.859096235c21fp+0, -0x1.66340e8daa663p+0,
      -0x1.8566c8758db3ap+0, 0x1.ca3870ebc89c9p-3, 0x1.2a981e9c88662p-2, -0x1.419c16f97b419p-2,
      -0x1.a7ee2786386a2p-3, 0x1.70cd6cd842962p-2, 0x1.fa27213a0d25dp-4,
     }},
    {"liftoff", true,
     {
      -0x1.b17be5da66d35p-3, 0x1.e7a1293de2478p-3, 0x1.33d3c44f70f66p-3, 0x1.be14c31285ea7p+2,
      -0x1.dc83737732c6ep+2, -0x1.8f78365e5451dp+3, -0x1.d61d02afe014p-17, -0x1.2da9804f6d3abp-20,
      -0x1.87f9881315293p-12, -0x1.86306da51aa53p-10, -0x1.ee7c8f364903dp-9, 0x1.868f01bbd3788p-1,
      -0x1.cc4f9864e4782p-2, -0x1.8ad0f612d51d6p-6, 0x1.5532211c82736p-6, -0x1.412ee9075236fp+9,
      0x1.7bb4cb620b6f1p+8, -0x1.8d2f671861157p-7, 0x1.d77440409a306p-6, -0x1.c5b0ed61631eap+8,
      0x1.74ed5c13dbd7ep+9, -0x1.890ef1c21c405p-9, 0x1.3cd41e9c6fca6p-12, -0x1.4ae1e5cb93842p+5,
      -0x1.1485694d61edcp-10, -0x1.5b3988e8af387p-9, -0x1.6a4e74d9813f6p+8, -0x1.013f5cc6b7845p+4,
      -0x1.206f0af6c0b1ep+1, 0x1.74756d17f035ap+6, -0x1.c06951a39f751p+1, -0x1.67f5861051455p+5,
      0x1.5b57438ba5041p+5, 0x1.1b53ad4d821ecp+11, 0x1.26b1ea5921ac3p+9, 0x1.2390e1f17973cp+13,
      0x1.93f6abc4791afp+10, -0x1.bfde1d03b9676p+9, -0x1.d4619c2abb67bp+10,
     },
     {
      -0x1.9bdf30f762646p-11, 0x1.85aa5751f18e8p-9, -0x1.6ab28182c3ecdp-9, 0x1.90ccd78011731p-16,
      -0x1.86545d737d83ap-9, 0x1.85cf3ba2828e7p-11, 0x1.a5b3ce72p+3, 0x1.54467a232c9d7p-2,
      -0x1.a20e7d992aaffp-13, 0x1.4b81fc326558bp-9, -0x1.6ae89f204acfp-9, 0x1.90ccd78011731p-16,
      -0x1.d880c9041094p-4, 0x1.c1a909bcd26c2p-4, 0x0p+0, 0x0p+0, 0x0p+0, -0x1.a20e7d992aaffp-13,
      0x1.4b81fc326558bp-9, -0x1.6ae89f204acfp-9, -0x1.8ea4f830c1623p+7, 0x1.39091fe26e51bp+9, -0x0p+0,
      0x1.a6991e3e7b54bp+9, -0x1.0d15c120e8ef2p+8, -0x1.0d31fb77cb4p-9, 0x1.999999999999ap-2,
      0x1.08be24daeb9edp+15, 0x1.7eeace503599dp+18, 0x1.eb07b88617f2ap-10, 0x1.e299f5bf778p-9,
      -0x1.999999999999ap-2, -0x1.1370f396f93c7p+15, -0x1.30c3ef792a9ap+19, -0x1.503922c472a9ep-9,
      0x1.6d3796ee2528bp-9, -0x1.7f212f2e7a27ap-10, -0x1.8ad0f612d51d6p-6, 0x1.5532211c82736p-6, 0x0p+0,
      0x0p+0, 0x1.2p+3, 0x1.44767c460d0ebp+2, -0x1.6fba35995e5fp+0, -0x1.855f74c9cfb4fp+0,
      0x1.00945d90914a9p-6, 0x1.15e1c190c8af3p+4, 0x1.18c3p+21, -0x1.33a5b7bc35219p+21,
      -0x1.02a57dc8badd4p+18, -0x1.935e50cc566dep+18, 0x1.035caece4203bp+10, -0x1.1150b3386e4p+11,
      0x1.09e8cbaecdcp+10, -0x1.5552357dd42dap+0, -0x1.800821f5d062bp+0, -0x1.620ab9cb84c4ap+0,
      -0x1.8133f3545c11ap+0, -0x1.69ec1d8a16c03p+0, -0x1.823301751bcaep+0, -0x1.6ed75573ed4f3p+0,
      -0x1.8307bc5e62812p+0, -0x1.71c00459b6b51p+0, -0x1.83b59a4450a5ep+0, -0x1.732ec252ce7c1p+0,
      -0x1.8441ebf38954cp+0, -0x1.7376bd7b92389p+0, -0x1.84b3f9350e4e8p+0, -0x1.72ab0d6027cf4p+0,
      -0x1.8502ca57999e1p+0, -0x1.700aa8046b71dp+0, -0x1.84dfc1f0b807cp+0, -0x1.6cbc77ab64d8dp+0,
      -0x1.84c541cd5f17dp+0, -0x1.698c3ee9538edp+0, -0x1.84bca83bd6621p+0, -0x1.6718b9ea32dfbp+0,
      -0x1.84c69ea9eabcbp+0, -0x1.65991d8f153fep+0, -0x1.84e80c93cf3e9p+0, -0x1.6616fa625f25fp+0,
      -0x1.85263b6b543b6p+0, -0x1.6899503193f1fp+0, -0x1.8576d03d5042cp+0, -0x1.6c1bbb1af0f35p+0,
      -0x1.85ce7c848523p+0, -0x1.6f9217542bde1p+0, -0x1.8621973118aeap+0, -0x1.7257e6924e36fp+0,
      -0x1.86660c45a0c71p+0, -0x1.73e031513c812p+0, -0x1.868d024df7085p+0, -0x1.749774fdcca82p+0,
      -0x1.869f19e9fd8dfp+0, -0x1.74f21140d5fa1p+0, -0x1.86a6f8d6f22ccp+0, -0x1.74b38a6656e48p+0,
      -0x1.869dc55c9a254p+0, -0x1.73bcc7a3b8b51p+0, -0x1.868154ff08bb6p+0, -0x1.7201fe563b701p+0,
      -0x1.86531238959dfp+0, -0x1.702bb6a10dcbcp+0, -0x1.86263ce931b17p+0, -0x1.6eabf3342a294p+0,
      -0x1.860453c5d9b35p+0, -0x1.6cf0cc04797b4p+0, -0x1.85dfc3701499cp+0, -0x1.6af6f672d1c9cp+0,
      -0x1.85b908a562603p+0, -0x1.68ba251c1a285p+0, -0x1.859096235c21fp+0, -0x1.66340e8daa663p+0,
      -0x1.8566c8758db3ap+0, 0x1.ca3870ebc89c9p-3, 0x1.2a981e9c88662p-2, -0x1.419c16f97b419p-2,
      -0x1.a7ee2786386a2p-3, 0x1.70cd6cd842962p-2, 0x1.fa27213a0d25dp-4,
     }},
    {"maxq", false,
     {
      0x1.5bcbf2f20e851p+7, -0x1.1ba2997453028p+1, 0x1.53e9eecfb48c9p+3, 0x1.6089764116445p+3,
      -0x1.85885ee24a561p+3, -0x1.20f15e81afe89p+4, -0x1.b76243a8d3f04p-16, -0x1.85167b6b913bcp-14,
      -0x1.e57cd6e9f8b8p-12, 0x1.11e54546c4cb4p-9, -0x1.10e9175b86797p-8, 0x1.1b40939a19d1ep+0,
      -0x1.4dfa318e9bdcbp-1, -0x1.8ad0f612d51d6p-6, 0x1.5532211c82736p-6, -0x1.36549c37bc8e4p+9,
      0x1.7908c63b0e5d8p+8, -0x1.8d2f671861157p-7, 0x1.d77440409a306p-6, -0x1.bb2fcdb5798cep+8,
      0x1.798bcd25e2b8ap+9, -0x1.890ef1c21c405p-9, 0x1.3cd41e9c6fca6p-12, -0x1.4d588fa9fe0bep+5,
      -0x1.1485694d61edcp-10, -0x1.5b3988e8af387p-9, -0x1.6a4da135a46d6p+8,
     },
     {
      0x1.6644401410f16p-4, 0x1.7964daeb2d6f1p-8, -0x1.7e502b346a9e6p-9, 0x1.90ccd78011731p-16,
      0x1.1212af1d218a3p-8, 0x1.e96c99ecbac0ep-11, 0x1.b1bbf302acp+10, 0x1.5c78602d650bcp+7,
      0x1.6644401410f16p-4, 0x1.7964daeb2d6f1p-8, -0x1.7e502b346a9e6p-9, 0x1.90ccd78011731p-16,
      0x1.1212af1d218a3p-8, 0x1.e96c99ecbac0ep-11, 0x1.951a4109fb411p-2, 0x0p+0, 0x0p+0,
      -0x1.3b893104f704cp-2, 0x1.7964daeb2d6f1p-8, -0x1.7e502b346a9e6p-9, -0x1.8ea4f830c1623p+7,
      0x1.39091fe26e51bp+9, -0x0p+0, 0x1.a6991e3e7b54bp+9, -0x1.0d15c120e8ef2p+8, -0x1.029c84b4662p-9,
      0x1.999999999999ap-2, 0x1.08be24daeb9edp+15, 0x1.76d1529160ecap+18, 0x1.eb07b88617f2ap-10,
      0x1.ed0ae20ad58p-9, -0x1.999999999999ap-2, -0x1.1370f396f93c7p+15, -0x1.3453ac1b12262p+19,
      -0x1.503922c472a9ep-9, 0x1.6d3796ee2528bp-9, -0x1.7f212f2e7a27ap-10, -0x1.8ad0f612d51d6p-6,
      0x1.5532211c82736p-6, 0x0p+0, 0x0p+0, 0x1.2p+3, 0x1.795c3e3bda4dbp+3, 0x1.42349330addd2p-6,
      -0x1.ee64bee45dd0ep-5, 0x1.0beb7024fe8a6p-1, 0x1.ec13721e259a2p+13, 0x1.d457d55555555p+20,
      -0x1.06b902fe891c9p+21, -0x1.fb174a03d2092p+17, -0x1.a09f973d9aaffp+18, 0x1.188f6e53a817fp+9,
      -0x1.114d1aca25ap+11, 0x1.09ea097d8b6p+10, 0x1.465f06058bc66p-6, -0x1.ed5eacb19be9fp-5,
      0x1.45fef5f31870ap-6, -0x1.ed764810b218ap-5, 0x1.459ee5d3129bep-6, -0x1.ed8de36f9be5cp-5,
      0x1.453ed5a57cedfp-6, -0x1.eda57ece5aabap-5, 0x1.44dec56a57ca7p-6, -0x1.edbd1a2cec60fp-5,
      0x1.447eb521a5d6cp-6, -0x1.edd4b58b525f7p-5, 0x1.441ea4cb67c98p-6, -0x1.edec50e98b1a2p-5,
      0x1.43be9467a0483p-6, -0x1.ee03ec4797ea8p-5, 0x1.435e83f650aefp-6, -0x1.ee1b87a5783b8p-5,
      0x1.42fe73777afdap-6, -0x1.ee3323032c6f4p-5, 0x1.42a6644cab58bp-6, -0x1.ee48c6c393afcp-5,
      0x1.42565678fd693p-6, -0x1.ee5c72e6ba52fp-5, 0x1.41fc46dfa3bafp-6, -0x1.ee72948e20d2dp-5,
      0x1.4198357caa15ep-6, -0x1.ee8b2bb9b8b07p-5, 0x1.4134240b0cb07p-6, -0x1.eea3c2e520885p-5,
      0x1.40d0128acc25cp-6, -0x1.eebc5a10564e1p-5, 0x1.406c00fbeb54ep-6, -0x1.eed4f13b5b581p-5,
      0x1.4007ef5e6bd05p-6, -0x1.eeed88662f0d6p-5, 0x1.3fb7e13c4cecbp-6, -0x1.ef0134884e1d7p-5,
      0x1.3f7bd69c9341ap-6, -0x1.ef0ff5a1d0b04p-5, 0x1.3f35ca30ebc5dp-6, -0x1.ef212c3f7e0dp-5,
      0x1.3ee5bbf644d88p-6, -0x1.ef34d8614998dp-5, 0x1.3e95adb2478fdp-6, -0x1.ef488482f5a32p-5,
      0x1.3e459f64f4e49p-6, -0x1.ef5c30a4821dp-5, 0x1.3e0994a4d7434p-6, -0x1.ef6af1bd9673p-5,
      0x1.3de18d772e76ap-6, -0x1.ef74c7ce447ap-5, 0x1.3db986473107p-6, -0x1.ef7e9ddeead28p-5,
      0x1.3d917f14de6d8p-6, -0x1.ef8873ef8882bp-5, 0x1.3d6977e0376f2p-6, -0x1.ef924a001e80cp-5,
      0x1.3d4170a93cd09p-6, -0x1.ef9c2010adc2ap-5,
     }},
    {"maxq", true,
     {
      0x1.5bcbf2f20e851p+7, -0x1.1ba2997453028p+1, 0x1.53e9eecfb48c9p+3, 0x1.6089764116445p+3,
      -0x1.85885ee24a561p+3, -0x1.20f15e81afe89p+4, -0x1.b76243a8d3f04p-16, -0x1.85167b6b913bcp-14,
      -0x1.e57cd6e9f8b8p-12, 0x1.11e54546c4cb4p-9, -0x1.10e9175b86797p-8, 0x1.1b40939a19d1ep+0,
      -0x1.4dfa318e9bdcbp-1, -0x1.8ad0f612d51d6p-6, 0x1.5532211c82736p-6, -0x1.36549c37bc8e4p+9,
      0x1.7908c63b0e5d8p+8, -0x1.8d2f671861157p-7, 0x1.d77440409a306p-6, -0x1.bb2fcdb5798cep+8,
      0x1.798bcd25e2b8ap+9, -0x1.890ef1c21c405p-9, 0x1.3cd41e9c6fca6p-12, -0x1.4d588fa9fe0bep+5,
      -0x1.1485694d61edcp-10, -0x1.5b3988e8af387p-9, -0x1.6a4da135a46d6p+8,
     },
     {
      0x1.6644401410f16p-4, 0x1.7964daeb2d6f1p-8, -0x1.7e502b346a9e6p-9, 0x1.90ccd78011731p-16,
      0x1.1212af1d218a3p-8, 0x1.e96c99ecbac0ep-11, 0x1.b1bbf302acp+10, 0x1.5c78602d650bcp+7,
      0x1.6644401410f16p-4, 0x1.7964daeb2d6f1p-8, -0x1.7e502b346a9e6p-9, 0x1.90ccd78011731p-16,
      0x1.1212af1d218a3p-8, 0x1.e96c99ecbac0ep-11, 0x1.951a4109fb411p-2, 0x0p+0, 0x0p+0,
      -0x1.3b893104f704cp-2, 0x1.7964daeb2d6f1p-8, -0x1.7e502b346a9e6p-9, -0x1.8ea4f830c1623p+7,
      0x1.39091fe26e51bp+9, -0x0p+0, 0x1.a6991e3e7b54bp+9, -0x1.0d15c120e8ef2p+8, -0x1.029c84b4662p-9,
      0x1.999999999999ap-2, 0x1.08be24daeb9edp+15, 0x1.76d1529160ecap+18, 0x1.eb07b88617f2ap-10,
      0x1.ed0ae20ad58p-9, -0x1.999999999999ap-2, -0x1.1370f396f93c7p+15, -0x1.3453ac1b12262p+19,
      -0x1.503922c472a9ep-9, 0x1.6d3796ee2528bp-9, -0x1.7f212f2e7a27ap-10, -0x1.8ad0f612d51d6p-6,
      0x1.5532211c82736p-6, 0x0p+0, 0x0p+0, 0x1.2p+3, 0x1.795c3e3bda4dbp+3, 0x1.42349330addd2p-6,
      -0x1.ee64bee45dd0ep-5, 0x1.0beb7024fe8a6p-1, 0x1.ec13721e259a2p+13, 0x1.d457d55555555p+20,
      -0x1.06b902fe891c9p+21, -0x1.fb174a03d2092p+17, -0x1.a09f973d9aaffp+18, 0x1.188f6e53a817fp+9,
      -0x1.114d1aca25ap+11, 0x1.09ea097d8b6p+10, 0x1.465f06058bc66p-6, -0x1.ed5eacb19be9fp-5,
      0x1.45fef5f31870ap-6, -0x1.ed764810b218ap-5, 0x1.459ee5d3129bep-6, -0x1.ed8de36f9be5cp-5,
      0x1.453ed5a57cedfp-6, -0x1.eda57ece5aabap-5, 0x1.44dec56a57ca7p-6, -0x1.edbd1a2cec60fp-5,
      0x1.447eb521a5d6cp-6, -0x1.edd4b58b525f7p-5, 0x1.441ea4cb67c98p-6, -0x1.edec50e98b1a2p-5,
      0x1.43be9467a0483p-6, -0x1.ee03ec4797ea8p-5, 0x1.435e83f650aefp-6, -0x1.ee1b87a5783b8p-5,
      0x1.42fe73777afdap-6, -0x1.ee3323032c6f4p-5, 0x1.42a6644cab58bp-6, -0x1.ee48c6c393afcp-5,
      0x1.42565678fd693p-6, -0x1.ee5c72e6ba52fp-5, 0x1.41fc46dfa3bafp-6, -0x1.ee72948e20d2dp-5,
      0x1.4198357caa15ep-6, -0x1.ee8b2bb9b8b07p-5, 0x1.4134240b0cb07p-6, -0x1.eea3c2e520885p-5,
      0x1.40d0128acc25cp-6, -0x1.eebc5a10564e1p-5, 0x1.406c00fbeb54ep-6, -0x1.eed4f13b5b581p-5,
      0x1.4007ef5e6bd05p-6, -0x1.eeed88662f0d6p-5, 0x1.3fb7e13c4cecbp-6, -0x1.ef0134884e1d7p-5,
      0x1.3f7bd69c9341ap-6, -0x1.ef0ff5a1d0b04p-5, 0x1.3f35ca30ebc5dp-6, -0x1.ef212c3f7e0dp-5,
      0x1.3ee5bbf644d88p-6, -0x1.ef34d8614998dp-5, 0x1.3e95adb2478fdp-6, -0x1.ef488482f5a32p-5,
      0x1.3e459f64f4e49p-6, -0x1.ef5c30a4821dp-5, 0x1.3e0994a4d7434p-6, -0x1.ef6af1bd9673p-5,
      0x1.3de18d772e76ap-6, -0x1.ef74c7ce447ap-5, 0x1.3db986473107p-6, -0x1.ef7e9ddeead28p-5,
      0x1.3d917f14de6d8p-6, -0x1.ef8873ef8882bp-5, 0x1.3d6977e0376f2p-6, -0x1.ef924a001e80cp-5,
      0x1.3d4170a93cd09p-6, -0x1.ef9c2010adc2ap-5,
     }},
  };
  return r;
}

TEST(LaunchVehiclePlant, SingleNozzleBitForBitAsBeforeTheKNozzleGeneralisation) {
  for (const RecordedEvaluation& rec : Recorded()) {
    const CaseFile file = LoadCaseFile(std::string(LVLIN_SOURCE_DIR) + "/cases/" + rec.case_name + ".toml");
    VehicleCase c = file.vehicle;
    if (rec.dense) c.model.formulation = ModelParams::Formulation::kDense;
    if (std::string(rec.case_name) == "maxq") c.modes = nullptr;  // recorded when the max q case was rigid
    // Recorded with the attitude channels of the time: a PD and an 8 Hz
    // low-pass, unscheduled.
    const GncChannel recorded = Cascade(Pd(2.0, 0.8, 0.02), LowPass2(2 * std::numbers::pi * 8.0, 0.7));
    c.gnc.pitch = recorded;
    c.gnc.yaw = recorded;
    for (PistonParams& p : c.pistons) {
      ASSERT_GT(p.loop.integral_gain, 0.0) << rec.case_name;  // the shipped cases now integrate
      p.loop = {24.82, 8.2226e4, 0.0, p.loop.rate_limit, p.loop.stroke_limit};
    }
    const LaunchVehiclePlant plant(c);
    Eigen::VectorXd dx(plant.num_tangent());
    const Eigen::VectorXd scale = plant.tangent_scale(plant.InitialState());
    for (int i = 0; i < dx.size(); ++i) dx(i) = 0.3 * std::sin(1.7 * i + 0.4) * scale(i) * 10;  // as recorded
    const Eigen::VectorXd x = plant.Retract(plant.InitialState(), dx);
    const Eval e = EvaluatePlant(plant, file.analysis.flight_time, x);
    ASSERT_EQ(e.xdot.size(), static_cast<Eigen::Index>(rec.xdot.size())) << rec.case_name;
    ASSERT_EQ(e.values.all_computed().size(), static_cast<Eigen::Index>(rec.signals.size())) << rec.case_name;
    for (int i = 0; i < e.xdot.size(); ++i)
      EXPECT_EQ(e.xdot(i), rec.xdot[static_cast<std::size_t>(i)])
          << rec.case_name << (rec.dense ? " dense" : " schur") << " xdot(" << i << ")";
    for (int i = 0; i < e.values.all_computed().size(); ++i)
      EXPECT_EQ(e.values.all_computed()(i), rec.signals[static_cast<std::size_t>(i)])
          << rec.case_name << (rec.dense ? " dense" : " schur") << " signal " << plant.signals().spec(i).name;
  }
}

// ------------------------------------------------------------ K nozzles
const VehicleCase& HeavyLiftCase() {
  static const VehicleCase c = LoadCase(std::string(LVLIN_SOURCE_DIR) + "/cases/heavy_lift.toml");
  return c;
}

TEST(LaunchVehiclePlantK, HeavyLiftNamesStatesAndSignalsPerNozzle) {
  const LaunchVehiclePlant plant(HeavyLiftCase());
  ASSERT_EQ(plant.num_nozzles(), 5);
  EXPECT_EQ(plant.nozzle_prefix(0), "core.");
  EXPECT_EQ(plant.nozzle_prefix(4), "booster4.");
  const auto& t = plant.tangent_specs();
  EXPECT_EQ(t[plant.nozzle_angle(0).dx].name, "core.nozzle.pitch");
  EXPECT_EQ(t[plant.nozzle_rate(2).dx + 1].name, "booster2.nozzle.yaw_rate");
  EXPECT_EQ(t[plant.motor_position(3).dx].name, "booster3.piston1.motor_pos");
  EXPECT_EQ(t[plant.motor_rate(4).dx + 1].name, "booster4.piston2.motor_rate");
  EXPECT_EQ(t[plant.controller().dx].name, "gnc.pitch.x1");
  for (const char* name : {"core.nozzle.pitch", "core.nozzle.hinge_torque.x", "core.piston1.cmd",
                           "booster3.piston2.force", "core.thrust.force", "booster1.piston1.motor_cmd"})
    EXPECT_NO_THROW(plant.signal(name)) << name;
  EXPECT_THROW(plant.signal("nozzle.pitch"), InputError);
  const std::vector<int> cmds = plant.signals().Resolve("gnc.piston_cmd");
  ASSERT_EQ(cmds.size(), 10u);
  EXPECT_EQ(plant.signals().spec(cmds[0]).name, "core.piston1.cmd");
  EXPECT_EQ(plant.signals().spec(cmds[3]).name, "booster1.piston2.cmd");
  EXPECT_EQ(plant.signals().spec(cmds[9]).name, "booster4.piston2.cmd");
  // Each nozzle's own thrust table.
  const Eval e = EvaluatePlant(plant, 105.0, plant.InitialState());
  EXPECT_NEAR(Computed(plant, e, "core.thrust.force"), 1.2e6, 1.0);
  EXPECT_LT(Computed(plant, e, "booster1.thrust.force"), 1.0e6);
}

// Default mixing: pitch and yaw commands deflect every nozzle by the
// command; the roll command deflects the boosters along their pivot offset.
// A positive roll command then makes a negative roll acceleration (as a
// positive pitch command a negative pitch acceleration), and no pitch or yaw.
TEST(LaunchVehiclePlantK, RollMixingGivesANegativeRollMoment) {
  const LaunchVehiclePlant plant(HeavyLiftCase());
  const Eigen::MatrixXd& mix = plant.mixing();
  ASSERT_EQ(mix.rows(), 10);
  ASSERT_EQ(mix.cols(), 3);
  EXPECT_EQ(mix.col(2).head<2>().norm(), 0.0);  // the core is on the axis
  // Nozzle angles per channel command: J_k^-1 times the mixing rows.
  for (int k = 0; k < 5; ++k) {
    const Eigen::Matrix2d J = StrokeJacobian(plant.nozzle_assembly(k).pistons, plant.pivot(k), Eigen::Vector2d::Zero());
    const Eigen::Matrix<double, 2, 3> angles = J.inverse() * mix.block<2, 3>(2 * k, 0);
    EXPECT_LT((angles.leftCols<2>() - Eigen::Matrix2d::Identity()).norm(), 1e-12) << k;
    const Eigen::Vector3d p = plant.pivot(k);
    const double r = std::hypot(p.y(), p.z());
    const Eigen::Vector2d want = r > 0 ? Eigen::Vector2d(p.y() / r, p.z() / r) : Eigen::Vector2d::Zero();
    EXPECT_LT((angles.col(2) - want).norm(), 1e-12) << k;
  }
  // The nozzles at the angles a roll command of 1 mrad asks for.
  // No gravity, no flexseal spring, the rods unloaded (motor screws at the
  // deflected strokes): the thrust alone turns the vehicle.
  VehicleCase c = HeavyLiftCase();
  c.earth.gravity = false;
  for (NozzleAssemblyParams& n : c.nozzles) n.nozzle.stiffness_pitch = n.nozzle.stiffness_yaw = 0;
  const LaunchVehiclePlant free_plant(c);
  Eigen::VectorXd x = free_plant.InitialState();
  const Eval e0 = EvaluatePlant(free_plant, 0.0, x);
  for (int k = 1; k < 5; ++k) {
    const Eigen::Vector3d p = free_plant.pivot(k);
    const Eigen::Vector2d delta = 1e-3 * Eigen::Vector2d(p.y(), p.z()) / std::hypot(p.y(), p.z());
    x.segment<2>(free_plant.nozzle_angle(k).x) = delta;
    for (int i = 0; i < 2; ++i)
      x(free_plant.motor_position(k).x + i) =
          ComputePistonKinematics(c.nozzles[static_cast<std::size_t>(k)].pistons[static_cast<std::size_t>(i)], p,
                                  delta, Eigen::Vector2d::Zero())
              .stroke;
  }
  const Eval e = EvaluatePlant(free_plant, 0.0, x);
  const Eigen::Vector3d w_dot = e.xdot.segment<3>(free_plant.body_rate().x) - e0.xdot.segment<3>(free_plant.body_rate().x);
  // 4 T r delta / Jxx = 4 * 2.2e6 * 3.5 * 1e-3 / 5.2e6 = 5.9e-3 rad/s^2 (the
  // LV's roll inertia without the nozzles is a little smaller: 2 %).
  EXPECT_LT(w_dot.x(), 0.0);
  EXPECT_NEAR(w_dot.x(), -4 * 2.2e6 * 3.5 * 1e-3 / 5.2e6, 0.02 * 5.9e-3);
  EXPECT_LT(std::abs(w_dot.y()), 1e-9 * std::abs(w_dot.x()));
  EXPECT_LT(std::abs(w_dot.z()), 1e-9 * std::abs(w_dot.x()));
}

// The flexible heavy lifter (5 nozzles, 6 modes): the dense Cholesky of the
// whole (16 + 6)^2 matrix and the Schur complement give the same derivative
// at a general perturbed state, and their linear models agree.
TEST(LaunchVehiclePlantK, HeavyLiftDenseAndSchurAgree) {
  VehicleCase c = HeavyLiftCase();
  ASSERT_EQ(c.model.formulation, ModelParams::Formulation::kSchur);
  const LaunchVehiclePlant schur(c);
  ASSERT_EQ(schur.num_modes(), 6);
  c.model.formulation = ModelParams::Formulation::kDense;
  const LaunchVehiclePlant dense(c);
  const Eigen::VectorXd scale = schur.tangent_scale(schur.InitialState());
  Eigen::VectorXd dx(schur.num_tangent());
  for (int i = 0; i < dx.size(); ++i) dx(i) = 3.0 * std::sin(1.3 * i + 0.2) * scale(i);
  const Eigen::VectorXd x = schur.Retract(schur.InitialState(), dx);
  const Eigen::VectorXd a = EvaluatePlant(schur, 0.0, x).xdot, b = EvaluatePlant(dense, 0.0, x).xdot;
  // Block by block (rigid accelerations, each nozzle's, the modes').
  EXPECT_LT((a - b).segment<3>(3).norm(), 1e-10 * b.segment<3>(3).norm());
  EXPECT_LT((a - b).segment<3>(10).norm(), 1e-10 * b.segment<3>(10).norm());
  for (int k = 0; k < 5; ++k)
    EXPECT_LT((a - b).segment<2>(schur.nozzle_rate(k).x).norm(), 1e-10 * b.segment<2>(schur.nozzle_rate(k).x).norm())
        << k;
  const StateBlock er = schur.modal_rates();
  EXPECT_LT((a - b).segment(er.x, er.x_size).norm(), 1e-10 * b.segment(er.x, er.x_size).norm());
  const Eigen::MatrixXd A = TangentJacobian(schur, 0.0, schur.InitialState(), nullptr);
  const Eigen::MatrixXd B = TangentJacobian(dense, 0.0, dense.InitialState(), nullptr);
  EXPECT_LT((A - B).norm(), 1e-10 * B.norm());
}

// Linear against nonlinear: the tangent Jacobian A at the lift-off state
// predicts the derivative at a small perturbation of every state to second
// order: the remainder falls by 4 when the perturbation halves.
TEST(LaunchVehiclePlantK, HeavyLiftLinearModelPredictsTheNonlinearDerivative) {
  const LaunchVehiclePlant plant(HeavyLiftCase());
  const Eigen::VectorXd x0 = plant.InitialState();
  const Eigen::MatrixXd A = TangentJacobian(plant, 0.0, x0, nullptr);
  const Eigen::VectorXd f0 = TangentRate(plant, x0, EvaluatePlant(plant, 0.0, x0).xdot);
  const Eigen::VectorXd scale = plant.tangent_scale(x0);
  Eigen::VectorXd dir(plant.num_tangent());
  for (int i = 0; i < dir.size(); ++i) dir(i) = std::sin(2.3 * i + 0.7) * scale(i);
  // Not the controllers' canonical-form states: at their scale the PD +
  // low-pass outputs saturate the actuators (a limit, not the dynamics).
  dir.segment(plant.controller().dx, plant.controller().dx_size).setZero();
  auto remainder = [&](double eps) {
    const Eigen::VectorXd x = plant.Retract(x0, eps * dir);
    const Eigen::VectorXd f = TangentRate(plant, x, EvaluatePlant(plant, 0.0, x).xdot);
    return std::pair{(f - f0 - A * (eps * dir)).norm(), (A * (eps * dir)).norm()};
  };
  const auto [r1, lin1] = remainder(0.1);
  const auto [r2, lin2] = remainder(0.05);
  EXPECT_LT(r1, 1e-2 * lin1);
  EXPECT_NEAR(r1 / r2, 4.0, 0.4);
}

}  // namespace
}  // namespace lvlin
