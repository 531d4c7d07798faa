// LaunchVehiclePlant against closed forms: free fall, thrust-only vertical
// acceleration, the rigid thrust-moment limit, the hinge reaction, the
// tangent-space Retract/Local pair, symmetric decoupling of pitch and yaw,
// loop openings, the TVC small loop's design point and bad parameters.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "lib/errors.h"
#include "models/launch_vehicle_plant.h"
#include "models/piston.h"
#include "models/reference_vehicles.h"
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
  VehicleCase c = VegaLikeLiftoffCase();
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
  const LaunchVehiclePlant plant(VegaLikeLiftoffCase());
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
  VehicleCase c = VegaLikeLiftoffCase();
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
  const LaunchVehiclePlant plant(VegaLikeLiftoffCase());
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
  const LaunchVehiclePlant plant(VegaLikeLiftoffCase());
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
  VehicleCase c = VegaLikeLiftoffCase();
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
  VehicleCase c = VegaLikeLiftoffCase();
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
  // (models/reference_vehicles.h); body coupling and rod compliance move
  // them a little.
  const LaunchVehiclePlant plant(VegaLikeLiftoffCase());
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
  const LaunchVehiclePlant plant(VegaLikeLiftoffCase());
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
  VehicleCase c = VegaLikeLiftoffCase();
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

TEST(LaunchVehiclePlant, BadParametersNameTheKey) {
  VehicleCase c = VegaLikeLiftoffCase();
  c.source_file = "cases/bad.toml";
  c.nozzle.mass = -1;
  try {
    LaunchVehiclePlant plant(c);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "cases/bad.toml: nozzle.mass: must be non-negative, got -1");
  }
  c = VegaLikeLiftoffCase();
  c.pistons[1].rod_stiffness = 0;
  EXPECT_THROW(LaunchVehiclePlant{c}, InputError);
  c = VegaLikeLiftoffCase();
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
  const VehicleCase c = VegaLikeLiftoffCase();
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

}  // namespace
}  // namespace lvlin
