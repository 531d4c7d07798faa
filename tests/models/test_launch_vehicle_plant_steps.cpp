// The pure steps of LaunchVehiclePlant::Evaluate
// (models/launch_vehicle_plant_steps.h) against hand calculations.

#include <gtest/gtest.h>

#include <cmath>

#include "models/launch_vehicle_plant_steps.h"

namespace lvlin {
namespace {

using plant_steps::AxialNormalAeroForce;
using plant_steps::Gravity;
using plant_steps::GravityGradientTorque;
using plant_steps::ModeDisplacementMoments;
using plant_steps::MotionAt;
using plant_steps::NetThrust;
using plant_steps::PointMotion;
using plant_steps::ThrustInNozzleAxes;

void ExpectVectorNear(const Eigen::Vector3d& got, const Eigen::Vector3d& want, double tol) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got(i), want(i), tol) << "component " << i;
}

// Two modes: mode 1 moves the section along y and turns it about z, mode 2
// along z and about -y. eta = (2, -1) turns it by (0, 0.003, 0.008) rad; the
// point 0.5 m off the axis in y and -0.25 m in z moves by that rotation
// crossed with its offset, (0.003 (-0.25) - 0.008 (0.5), 0, 0) = (-0.00475, 0, 0),
// on top of the section's (0, 0.02, -0.02) m. Likewise the rates:
// eta' = (0.5, 4) turns it at (0, -0.012, 0.002) rad/s, which moves the
// point at (0.003 - 0.001, 0, 0) m/s on top of (0, 0.005, 0.08) m/s.
TEST(PlantSteps, MotionAtIsTheSectionsMotionPlusItsRotationCrossTheOffset) {
  StationModalShape shape;
  shape.displacement.resize(3, 2);
  shape.displacement << 0, 0, 0.01, 0, 0, 0.02;
  shape.rotation.resize(3, 2);
  shape.rotation << 0, 0, 0, -0.003, 0.004, 0;
  const PointMotion m =
      MotionAt(shape, Eigen::Vector3d(0, 0.5, -0.25), Eigen::Vector2d(2, -1), Eigen::Vector2d(0.5, 4));
  ExpectVectorNear(m.rotation, {0, 0.003, 0.008}, 1e-17);
  ExpectVectorNear(m.displacement, {-0.00475, 0.02, -0.02}, 1e-17);
  ExpectVectorNear(m.rotation_rate, {0, -0.012, 0.002}, 1e-17);
  ExpectVectorNear(m.velocity, {0.002, 0.005, 0.08}, 1e-17);
  // On the axis the point moves with the section.
  const PointMotion a = MotionAt(shape, Eigen::Vector3d::Zero(), Eigen::Vector2d(2, -1), Eigen::Vector2d(0.5, 4));
  ExpectVectorNear(a.displacement, {0, 0.02, -0.02}, 0.0);
  ExpectVectorNear(a.velocity, {0, 0.005, 0.08}, 0.0);
}

// Axial flow: the drag is q S ca, q = rho V^2 / 2 = 1500 Pa at 50 m/s and
// 1.2 kg/m^3, so 1500 * 10 * 0.3 = 4500 N aft, and no normal force. With
// v_air = (100, 3, -4) m/s, k = rho S |v| / 2 = 6 sqrt(10025) = 600.7495 kg/s
// and F = -k (0.3 * 100, 2.5 * 3, 2.5 * -4).
TEST(PlantSteps, AxialNormalAeroForceIsTheDynamicPressureTimesTheCoefficients) {
  ExpectVectorNear(AxialNormalAeroForce(1.2, 10.0, 50.0, {50, 0, 0}, 0.3, 2.5), {-4500, 0, 0}, 1e-9);
  const Eigen::Vector3d v_air(100, 3, -4);
  ExpectVectorNear(AxialNormalAeroForce(1.2, 10.0, v_air.norm(), v_air, 0.3, 2.5),
                   {-18022.48595505071, -4505.6214887626775, 6007.495318350237}, 1e-8);
}

// 2.2 MN in vacuum, 1.5 m^2 of exit at sea level (101325 Pa): 151987.5 N
// less; a thrust below the pressure term gives none, not a pull.
TEST(PlantSteps, NetThrustLosesThePressureTimesTheExitAreaAndNeverPulls) {
  EXPECT_DOUBLE_EQ(NetThrust(2.2e6, 101325.0, 1.5), 2048012.5);
  EXPECT_EQ(NetThrust(2.2e6, 0.0, 1.5), 2.2e6);
  EXPECT_EQ(NetThrust(1.0e3, 1.0e5, 1.0), 0.0);
}

// Ry(p) Rz(y) x_N = (cos p cos y, sin y, -sin p cos y): a positive pitch
// misalignment tips the thrust to -z_N, a positive yaw one to +y_N.
TEST(PlantSteps, ThrustInNozzleAxesTurnsTheThrustByTheMisalignment) {
  ExpectVectorNear(ThrustInNozzleAxes(1e6, 0.0, 0.0), {1e6, 0, 0}, 0.0);
  ExpectVectorNear(ThrustInNozzleAxes(1e6, 0.01, -0.02), {999750.0170828264, -19998.66669333308, -9997.833434164497},
                   1e-8);
}

// The central field: mu / r^2 toward the Earth's centre, 9.817 m/s^2 at
// 1 km above a 6371 km Earth; the same size in any direction.
TEST(PlantSteps, GravityPointsToTheCentreWithMuOverRSquared) {
  const double mu = 3.986004418e14, r = 6.372e6;
  const double g = mu / (r * r);
  EXPECT_NEAR(g, 9.8172, 1e-4);
  ExpectVectorNear(Gravity(mu, {r, 0, 0}), {-g, 0, 0}, 1e-12);
  const Eigen::Vector3d u = Eigen::Vector3d(2, -1, 3).normalized();
  ExpectVectorNear(Gravity(mu, r * u), -g * u, 1e-12);
}

// The classic gravity-gradient torque: with the CG at angle theta from x_B
// in the x-y plane, J = diag(A, B, C), the torque about z is
// 3 mu / R^3 (B - A) sin theta cos theta (and none about x or y); along a
// principal axis there is none.
TEST(PlantSteps, GravityGradientTorqueMatchesThePlanarClosedForm) {
  const double mu = 3.986004418e14, R = 6.5e6, theta = 0.3;
  const Eigen::Matrix3d J = Eigen::Vector3d(1.2e5, 8.0e6, 8.1e6).asDiagonal();
  const Eigen::Vector3d r_B(R * std::cos(theta), R * std::sin(theta), 0);
  const double tz = 3 * mu / (R * R * R) * (8.0e6 - 1.2e5) * std::sin(theta) * std::cos(theta);
  EXPECT_NEAR(tz, 9.687, 1e-3);  // N m: small against the thrust's ~1e6 N m
  ExpectVectorNear(GravityGradientTorque(mu, r_B, J), {0, 0, tz}, 1e-12 * tz);
  ExpectVectorNear(GravityGradientTorque(mu, {0, R, 0}, J), {0, 0, 0}, 0.0);
}

// Three modes, two load stations: pitch1 (100, 200) N m per unit eta, yaw1
// (10, 20), pitch2 a moment at the first station only (7). With eta =
// (0.5, -2, 3): station 0 has 100 * 0.5 + 7 * 3 = 71 in pitch and
// 10 * -2 = -20 in yaw, station 1 200 * 0.5 = 100 and 20 * -2 = -40.
TEST(PlantSteps, ModeDisplacementMomentsSumEachPlanesModes) {
  ModalCondition c;
  auto add = [&](BendingPlane plane, Eigen::VectorXd moment) {
    BendingMode& m = c.modes.emplace_back();
    m.plane = plane;
    m.bending_moment = std::move(moment);
  };
  add(BendingPlane::kPitch, Eigen::Vector2d(100, 200));
  add(BendingPlane::kYaw, Eigen::Vector2d(10, 20));
  add(BendingPlane::kPitch, Eigen::VectorXd::Constant(1, 7.0));
  const Eigen::Vector3d eta(0.5, -2, 3);
  EXPECT_EQ(ModeDisplacementMoments(c, eta, 0), Eigen::Vector2d(71, -20));
  EXPECT_EQ(ModeDisplacementMoments(c, eta, 1), Eigen::Vector2d(100, -40));
}

}  // namespace
}  // namespace lvlin
