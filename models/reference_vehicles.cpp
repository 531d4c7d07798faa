#include "models/reference_vehicles.h"

#include <numbers>

#include "models/piston.h"

namespace lvlin {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Table1D Tab(std::vector<double> x, std::vector<double> y) { return Table1D(std::move(x), std::move(y)); }

}  // namespace

TvcLoopParams DesignTvcLoop(double omega, double zeta, double mass, double load_stiffness,
                            double load_damping, bool integral) {
  TvcLoopParams loop;
  const double p = integral ? load_stiffness / (2.0 * zeta * omega * mass) : 0.0;
  loop.rate_gain = mass * (2.0 * zeta * omega + p) - load_damping;
  loop.position_gain = (mass * (omega * omega + 2.0 * zeta * omega * p) - load_stiffness) / loop.rate_gain;
  loop.integral_gain = mass * omega * omega * p / loop.rate_gain;
  return loop;
}

VehicleCase VegaLikeLiftoffCase() {
  VehicleCase c;
  c.name = "vega-like-liftoff";
  const std::vector<double> t = {0, 20, 40, 60, 80, 100, 107};
  c.mass.mass = Tab(t, {137000, 120500, 104500, 88500, 73000, 59500, 56000});
  c.mass.cg_station = Tab({0, 107}, {12.0, 17.0});
  Eigen::MatrixXd inertia(2, 6);
  inertia << 1.6e5, 8.0e6, 8.0e6, 0, 0, 0,  //
      0.9e5, 5.5e6, 5.5e6, 0, 0, 0;
  c.mass.inertia = TableVec({0, 107}, inertia);

  c.thrust.thrust = Tab({0, 7, 20, 60, 90, 100, 107}, {2.2e6, 2.45e6, 2.25e6, 1.95e6, 1.6e6, 1.1e6, 0.2e6});

  NozzleParams& n = c.nozzle;
  n.pivot_station = 2.0;
  n.mass = 800;
  n.cg_offset = 0.9;
  const double i0 = 1400.0 - n.mass * n.cg_offset * n.cg_offset;  // 752 kg m^2 about the CG
  n.inertia_cg = Eigen::Vector3d(400, i0, i0).asDiagonal();
  n.stiffness_pitch = n.stiffness_yaw = 8.709e5;
  n.damping_pitch = n.damping_yaw = 9.97e3;

  const double arm = 1.35;
  const Eigen::Vector3d pivot(n.pivot_station, 0, 0);
  // piston1: yaw (radial +y_B); piston2: pitch (radial -z_B).
  const std::array<Eigen::Vector3d, 2> radial = {Eigen::Vector3d(0, arm, 0), Eigen::Vector3d(0, 0, -arm)};
  MotorParams motor;  // 2e-3 kg m^2, 10 mm lead
  const double m_load = 1400.0 / (arm * arm);
  const double k_load = n.stiffness_pitch / (arm * arm);
  const double c_load = n.damping_pitch / (arm * arm);
  const TvcLoopParams loop =
      DesignTvcLoop(2.0 * std::numbers::pi * 6.4, 0.7, MotorEquivalentMass(motor) + m_load, k_load, c_load);
  for (int i = 0; i < 2; ++i) {
    PistonParams& p = c.pistons[i];
    p.attach = pivot + radial[i];
    p.anchor = pivot + radial[i] + Eigen::Vector3d(1.2, 0, 0);
    p.rod_stiffness = 1.0e8;
    p.rod_damping = 2.0e4;
    p.motor = motor;
    p.loop = loop;
    p.loop.stroke_limit = 0.141;
    p.loop.rate_limit = 0.4;
  }

  AeroParams& a = c.aero;
  a.reference_area = std::numbers::pi * 1.5 * 1.5;
  a.cn_alpha = Tab({0, 0.8, 1.0, 1.5, 2.5, 4.0}, {2.3, 2.5, 2.9, 3.0, 2.7, 2.5});
  a.ca = Tab({0, 0.8, 1.05, 1.5, 2.5, 4.0}, {0.35, 0.38, 0.75, 0.60, 0.45, 0.35});
  a.cp_station = Tab({0, 1.0, 2.0, 4.0}, {20.5, 19.5, 19.0, 18.5});

  c.imu.station = 26.0;

  c.gnc.pitch = Pd(2.0, 0.8, 0.02);
  c.gnc.yaw = Pd(2.0, 0.8, 0.02);
  c.gnc.roll = Gain(0);
  c.gnc.pitch_programme =
      Tab({0, 5, 15, 30, 50, 75, 107}, {0, 0, 5 * kDeg, 18 * kDeg, 35 * kDeg, 50 * kDeg, 62 * kDeg});

  c.launch.azimuth = 0;
  return c;
}

}  // namespace lvlin
