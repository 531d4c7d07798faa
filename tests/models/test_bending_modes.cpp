// Elastic kinematics and generalised forces of the bending modes
// (models/bending_modes.h).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "lib/errors.h"
#include "models/bending_modes.h"

namespace lvlin {
namespace {

// G7 Appendix A, t = 72 s, mode 1 (docs/references.md section 2): omega 18.9 rad/s,
// generalised mass 23204 kg, shape 1 at the swivel, sigma -0.2126 there;
// sigma 0.01444 at SN400 and -0.17815 at SN966 (lvlin slope = sigma).
// A yaw twin of the same mode.
BendingModes G7Mode1() {
  ModalCondition c;
  c.source = "g7.csv";
  for (BendingPlane plane : {BendingPlane::kPitch, BendingPlane::kYaw}) {
    BendingMode m;
    m.name = plane == BendingPlane::kPitch ? "pitch1" : "yaw1";
    m.plane = plane;
    m.omega_rad_s = 18.9;
    m.damping_ratio = 0.005;
    m.input_generalized_mass_kg = 23204;
    m.displacement = Eigen::Vector3d(0, 0, 1);
    m.slope = Eigen::Vector3d(0.01444, -0.17815, -0.2126);
    NormalizeToUnitModalMass(m);
    c.modes.push_back(m);
  }
  return BendingModes(c, {"sn400", "sn966", "pivot"});
}

TEST(BendingModes, ShapesFollowTheBodyAxes) {
  const BendingModes b = G7Mode1();
  const double r = 1 / std::sqrt(23204.0);
  const StationModalShape& p = b.At("pivot");
  // pitch: along z_B, rotation about y_B = -slope; yaw: along y_B, about z_B = +slope
  EXPECT_DOUBLE_EQ(p.displacement(2, 0), r);
  EXPECT_EQ(p.displacement(1, 0), 0.0);
  EXPECT_DOUBLE_EQ(p.rotation(1, 0), 0.2126 * r);
  EXPECT_DOUBLE_EQ(p.displacement(1, 1), r);
  EXPECT_DOUBLE_EQ(p.rotation(2, 1), -0.2126 * r);
  EXPECT_EQ(p.rotation.row(0).norm() + p.displacement.row(0).norm(), 0.0);
  // Same geometric slope seen by the two planes: the tilted axis tangent
  // (1, dw_y/dx, dw_z/dx) = x_B + theta x x_B in both.
  const Eigen::Vector3d x(1, 0, 0);
  const Eigen::Vector3d tilt_pitch = p.rotation.col(0).cross(x);
  EXPECT_DOUBLE_EQ(tilt_pitch(2), -0.2126 * r);  // dw_z/dx = slope
  const Eigen::Vector3d tilt_yaw = p.rotation.col(1).cross(x);
  EXPECT_DOUBLE_EQ(tilt_yaw(1), -0.2126 * r);    // dw_y/dx = slope
}

TEST(BendingModes, LateralForceAtThePivotGivesG7Equation28) {
  const BendingModes b = G7Mode1();
  const double thrust = 1.521e6, delta = 0.01;  // G7 t = 72 s gimballed thrust (N), 0.01 rad
  const Eigen::Vector3d force(0, 0, thrust * delta);
  const Eigen::VectorXd q = BendingModes::GeneralizedForce(b.At("pivot"), force, Eigen::Vector3d::Zero());
  // q_G7'' = T_c delta / M with q_G7 = eta / sqrt(M): eta'' = sqrt(M) T_c delta / M.
  const Eigen::VectorXd eta_dd = b.Acceleration(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2), q);
  EXPECT_NEAR(eta_dd(0) / std::sqrt(23204.0), thrust * delta / 23204.0, 1e-12);
  EXPECT_EQ(eta_dd(1), 0.0);  // the yaw mode feels no z force
  // Moment about y_B: Q = -slope * M_y.
  const Eigen::VectorXd qm = BendingModes::GeneralizedForce(b.At("sn966"), Eigen::Vector3d::Zero(),
                                                            Eigen::Vector3d(0, 1000.0, 0));
  EXPECT_NEAR(qm(0), 0.17815 * 1000.0 / std::sqrt(23204.0), 1e-12);
  // Stiffness and damping terms.
  const Eigen::VectorXd acc = b.Acceleration(Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.0, 2.0),
                                             Eigen::VectorXd::Zero(2));
  EXPECT_DOUBLE_EQ(acc(0), -18.9 * 18.9);
  EXPECT_DOUBLE_EQ(acc(1), -2 * 0.005 * 18.9 * 2.0);
}

TEST(BendingModes, GyroRotationChangesSignAcrossTheSlopeNode) {
  // Shape cos(2 pi x / L): slope -2 pi/L sin(2 pi x / L) vanishes at x = L/2,
  // so gyros just aft and just forward of it see opposite elastic rotations.
  const double L = 30.0;
  ModalCondition c;
  BendingMode m;
  m.name = "pitch2";
  m.omega_rad_s = 40.0;
  std::vector<std::string> names;
  const std::vector<double> xs = {14.0, 16.0};
  m.displacement.resize(2);
  m.slope.resize(2);
  for (int s = 0; s < 2; ++s) {
    m.displacement(s) = std::cos(2 * std::numbers::pi * xs[static_cast<std::size_t>(s)] / L);
    m.slope(s) = -2 * std::numbers::pi / L * std::sin(2 * std::numbers::pi * xs[static_cast<std::size_t>(s)] / L);
  }
  c.modes.push_back(m);
  const BendingModes b(c, {"gyro_aft", "gyro_fwd"});
  EXPECT_LT(b.At("gyro_aft").rotation(1, 0) * b.At("gyro_fwd").rotation(1, 0), 0.0);
}

TEST(BendingModes, UnknownStationIsReported) {
  const BendingModes b = G7Mode1();
  try {
    b.At("imu");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "g7.csv: imu: the modal data give no shape at this station (modes.stations: sn400, "
                           "sn966, pivot)");
  }
  EXPECT_EQ(BendingModes().num_modes(), 0);
}

}  // namespace
}  // namespace lvlin
