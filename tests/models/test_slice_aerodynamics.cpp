// Slice aerodynamics against closed forms: a consistent split of the
// whole-vehicle model sums to its force and moment to round-off (and the
// sliced plant's state derivative equals the whole-vehicle plant's), the
// local angle of attack carries the pitch rate times the lever arm and the
// gust at the slice's altitude, elastic slope and velocity enter the local
// flow, generalised forces are the virtual work of the slice loads; slices
// in case files (inline and CSV) and their bad-input messages.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "lib/errors.h"
#include "models/case_loader.h"
#include "models/launch_vehicle_plant.h"
#include "tests/utilities/test_vehicle.h"
#include "models/rotation.h"
#include "models/slice_aerodynamics.h"
#include "models/wind.h"
#include "tests/utilities/run_lvlin.h"

namespace lvlin {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kRe = 6378137.0;

// Whole-vehicle tables (in Mach) and the alpha grid (rad) of the split.
const std::vector<double> kMach = {0.0, 0.8, 1.5, 3.0};
const std::vector<double> kCnAlpha = {2.6, 2.9, 3.1, 2.5};
const std::vector<double> kCa = {0.32, 0.33, 0.50, 0.32};
const std::vector<double> kCp = {19.0, 19.6, 19.0, 17.8};
const std::vector<double> kAlphaDeg = {0.0, 0.1, 1.0, 2.0, 5.0, 10.0, 20.0};

AeroParams WholeVehicle() {
  AeroParams a;
  a.reference_area = 7.0686;
  a.cn_alpha = Table1D(kMach, kCnAlpha);
  a.ca = Table1D(kMach, kCa);
  a.cp_station = Table1D(kMach, kCp);
  return a;
}

// Table2D(Mach, alpha) with value f(mach index, alpha in rad).
template <class F>
Table2D Grid(F f) {
  std::vector<double> alpha;
  for (double d : kAlphaDeg) alpha.push_back(d * kDeg);
  Eigen::MatrixXd z(kMach.size(), alpha.size());
  for (size_t m = 0; m < kMach.size(); ++m)
    for (size_t j = 0; j < alpha.size(); ++j) z(m, j) = f(m, alpha[j]);
  return Table2D(kMach, alpha, z);
}

// Three slices (nose, body, aft flare) whose normal forces are fractions of
// the whole vehicle's at every Mach node, placed so that their forces plus a
// pitching moment of the middle slice put the resultant at the whole
// vehicle's centre of pressure:
//   CN_i = f_i S / S_i CN_alpha sin(alpha),  CA_i = g_i S / S_i CA cos(alpha),
//   CM_2 = c (S / (S_2 L_2)) CN_alpha sin(alpha),
//   sum f_i x_i + c = x_cp  (per Mach node, solved for c).
std::vector<AeroSliceParams> ConsistentSplit(const AeroParams& whole) {
  const double S = whole.reference_area;
  const std::array<double, 3> x = {27.0, 15.0, 4.0}, f = {0.55, 0.15, 0.30}, g = {0.5, 0.2, 0.3},
                              area = {5.0, 7.0686, 9.0}, length = {4.0, 12.0, 3.0};
  std::vector<AeroSliceParams> slices;
  for (int i = 2; i >= 0; --i) {  // increasing station
    AeroSliceParams s;
    s.station = x[i];
    s.length = length[i];
    s.reference_area = area[i];
    s.cn = Grid([&](size_t m, double a) { return f[i] * S / area[i] * kCnAlpha[m] * std::sin(a); });
    s.ca = Grid([&](size_t m, double a) { return g[i] * S / area[i] * kCa[m] * std::cos(a); });
    s.cm = Grid([&](size_t m, double a) {
      if (i != 1) return 0.0;
      const double c = kCp[m] - (f[0] * x[0] + f[1] * x[1] + f[2] * x[2]);  // moment arm (m)
      return c * S / (area[i] * length[i]) * kCnAlpha[m] * std::sin(a);
    });
    slices.push_back(std::move(s));
  }
  return slices;
}

// The plant's whole-vehicle law (vehicle_params.h, AeroParams): force at the
// centre of pressure from the air velocity v (B).
void WholeVehicleLoads(const AeroParams& a, const Eigen::Vector3d& v, double rho, double sound,
                       const Eigen::Vector3d& c, Eigen::Vector3d* force, Eigen::Vector3d* moment) {
  const double V = v.norm(), mach = V / sound;
  const double k = 0.5 * rho * a.reference_area * V;
  *force = Eigen::Vector3d(-k * a.ca(mach) * v.x(), -k * a.cn_alpha(mach) * v.y(),
                           -k * a.cn_alpha(mach) * v.z());
  *moment = (Eigen::Vector3d(a.cp_station(mach), 0, 0) - c).cross(*force);
}

SliceFlowInput Flow(const Eigen::Vector3d& v_I, double rho = 0.9, double sound = 300.0) {
  SliceFlowInput f;
  f.velocity_I = v_I;
  f.density_kg_m3 = rho;
  f.speed_of_sound_m_s = sound;
  f.origin_from_earth_centre_I = Eigen::Vector3d(kRe + 3000.0, 0, 0);
  f.earth_radius = kRe;
  return f;
}

TEST(SliceAerodynamics, ConsistentSplitSumsToWholeVehicleToRoundOff) {
  const AeroParams whole = WholeVehicle();
  const SliceAerodynamics slices(ConsistentSplit(whole));
  const Eigen::Vector3d c(12.3, 0.01, -0.02);  // a CG off the axis
  const double sound = 300.0;
  int checked = 0;
  // Every Mach node and several alpha nodes, in the pitch plane, the yaw plane
  // and a plane in between (total angle of attack on the node).
  for (double mach : kMach) {
    if (mach == 0.0) continue;
    for (double a_deg : {0.0, 0.1, 2.0, 10.0})
      for (double phi_deg : {0.0, 90.0, 30.0, -135.0}) {
        const double a = a_deg * kDeg, phi = phi_deg * kDeg, V = mach * sound;
        const Eigen::Vector3d v(V * std::cos(a), V * std::sin(a) * std::sin(phi),
                                V * std::sin(a) * std::cos(phi));
        const SliceAeroLoads loads = slices.Evaluate(Flow(v, 0.9, sound), c);
        Eigen::Vector3d F, M;
        WholeVehicleLoads(whole, v, 0.9, sound, c, &F, &M);
        const double scale_f = 0.5 * 0.9 * V * V * whole.reference_area * 3.0;  // ~ q S CN
        EXPECT_LT((loads.force_B - F).norm(), 1e-13 * scale_f) << mach << " " << a_deg << " " << phi_deg;
        EXPECT_LT((loads.moment_B - M).norm(), 1e-13 * scale_f * 20.0) << mach << " " << a_deg;
        ++checked;
      }
  }
  EXPECT_EQ(checked, 3 * 4 * 4);
}

TEST(SliceAerodynamics, LocalAlphaIncludesPitchRateTimesLeverArm) {
  const SliceAerodynamics slices(ConsistentSplit(WholeVehicle()));
  // Flying along x_B at V with pitch rate q: a slice at station x sees the
  // normal velocity w = -q x (omega x p), alpha_local = atan(-q x / V).
  const double V = 400.0, q = 0.05;
  SliceFlowInput flow = Flow({V, 0, 0});
  flow.omega_B = {0, q, 0};
  const SliceAeroLoads loads = slices.Evaluate(flow, Eigen::Vector3d::Zero());
  for (int i = 0; i < slices.size(); ++i) {
    const double x = slices.slices()[i].station;
    EXPECT_NEAR(loads.slices[i].alpha_local, std::atan(-q * x / V), 1e-9) << i;
    EXPECT_NEAR(loads.slices[i].beta_local, 0.0, 1e-15);
    EXPECT_NEAR(loads.slices[i].alpha_total, std::atan(q * x / V), 1e-14);
  }
  // Yaw rate r: v = r x, beta_local = atan(r x / V).
  flow.omega_B = {0, 0, q};
  const SliceAeroLoads yaw = slices.Evaluate(flow, Eigen::Vector3d::Zero());
  for (int i = 0; i < slices.size(); ++i)
    EXPECT_NEAR(yaw.slices[i].beta_local, std::atan(q * slices.slices()[i].station / V), 1e-9) << i;
}

// Rate x lever arm is the aerodynamic pitch damping a whole-vehicle model
// lacks: at zero incidence dM_y/dq = -1/2 rho V sum_i S_i CN_alpha,i (x_i - c)^2
// - 1/2 rho V sum_i S_i L_i CM_alpha,i (x_i - c) about c (strip theory),
// and the normal force shifts by
// dF_z/dq = 1/2 rho V sum_i S_i CN_alpha,i (x_i - c).
TEST(SliceAerodynamics, PitchRateGivesStripTheoryDamping) {
  const AeroParams whole = WholeVehicle();
  const SliceAerodynamics slices(ConsistentSplit(whole));
  const double V = 450.0, rho = 0.9, sound = 300.0, h = 1e-5;  // Mach 1.5, a node
  const Eigen::Vector3d c(13.0, 0, 0);
  auto loads = [&](double q) {
    SliceFlowInput f = Flow({V, 0, 0}, rho, sound);
    f.velocity_I = Eigen::Vector3d(V, 0, 0) - Eigen::Vector3d(0, q, 0).cross(c);  // the point c flies at V
    f.omega_B = {0, q, 0};
    return slices.Evaluate(f, c);
  };
  const SliceAeroLoads plus = loads(h), minus = loads(-h);
  double m_q = 0, f_q = 0;
  for (const AeroSliceParams& s : slices.slices()) {
    // CN_alpha,i at Mach 1.5 (the slope of the first alpha cell: sin(0.1 deg)/0.1 deg of the nodes).
    const double a1 = 0.1 * kDeg, slope = s.cn(1.5, a1) / a1;
    m_q -= 0.5 * rho * V * s.reference_area * slope * (s.station - c.x()) * (s.station - c.x());
    f_q += 0.5 * rho * V * s.reference_area * slope * (s.station - c.x());
    // The slice's own couple q S L CM turns with its local alpha too.
    m_q -= 0.5 * rho * V * s.reference_area * s.length * s.cm(1.5, a1) / a1 * (s.station - c.x());
  }
  EXPECT_NEAR((plus.moment_B.y() - minus.moment_B.y()) / (2 * h), m_q, 1e-6 * std::abs(m_q));
  EXPECT_NEAR((plus.force_B.z() - minus.force_B.z()) / (2 * h), f_q, 1e-6 * std::abs(m_q) / 10.0);
  EXPECT_LT(m_q, 0.0);  // damping
}

TEST(SliceAerodynamics, GustAtTheSliceAltitudeChangesAlphaByAtanGustOverV) {
  const SliceAerodynamics slices(ConsistentSplit(WholeVehicle()));
  GustParams gust{9.0, 3500.0, 600.0, 0.0};  // from the north: air moves along -z_I
  WindField wind;
  wind.SetGust(gust);
  // Vertical flight (B = I), the origin 20 m below the gust centre: slices
  // at stations 4, 15, 27 m are at 3484, 3495, 3507 m.
  const double V = 420.0;
  SliceFlowInput flow = Flow({V, 0, 0});
  flow.origin_from_earth_centre_I = Eigen::Vector3d(kRe + 3480.0, 0, 0);
  const SliceAeroLoads calm = slices.Evaluate(flow, Eigen::Vector3d::Zero());
  flow.wind_I = [&](double h) { return wind.VelocityInertial(h); };
  const SliceAeroLoads gusty = slices.Evaluate(flow, Eigen::Vector3d::Zero());
  for (int i = 0; i < slices.size(); ++i) {
    const double h = 3480.0 + slices.slices()[i].station;
    const double vg = 4.5 * (1 - std::cos(2 * std::numbers::pi * (h - 3500.0 + 300.0) / 600.0));
    EXPECT_NEAR(gusty.slices[i].altitude, h, 1e-6);
    EXPECT_NEAR(gusty.slices[i].alpha_local - calm.slices[i].alpha_local, std::atan(vg / V), 1e-9) << i;
    EXPECT_NEAR(gusty.slices[i].beta_local, 0.0, 1e-15);
  }
  // At the centre the full 9 m/s: a slice exactly at 3500 m.
  flow.origin_from_earth_centre_I = Eigen::Vector3d(kRe + 3500.0 - 15.0, 0, 0);
  EXPECT_NEAR(slices.Evaluate(flow, Eigen::Vector3d::Zero()).slices[1].alpha_local, std::atan(9.0 / V),
              1e-9);
}

TEST(SliceAerodynamics, ElasticSlopeAndVelocityEnterTheLocalFlow) {
  const SliceAerodynamics slices(ConsistentSplit(WholeVehicle()));
  const double V = 300.0;
  const SliceFlowInput flow = Flow({V, 0, 0});
  std::vector<SliceElasticState> el(3);
  // Pitch-plane bending at slice 1: the axis tilts towards +z_B by slope s
  // (rotation -s about y_B) and moves at w_el along +z_B:
  //   alpha_local = atan2(w_el cos s - V sin s, V cos s + w_el sin s) = atan(w_el / V) - s.
  const double s = 0.01, w_el = 2.0;
  el[1].rotation = {0, -s, 0};
  el[1].velocity = {0, 0, w_el};
  el[1].displacement = {0, 0, 0.05};
  const SliceAeroLoads loads = slices.Evaluate(flow, Eigen::Vector3d::Zero(), el);
  EXPECT_NEAR(loads.slices[1].alpha_local, std::atan(w_el / V) - s, 1e-9);
  EXPECT_NEAR(loads.slices[0].alpha_local, 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(loads.slices[1].point_B.z(), 0.05);
  // The normal force follows the deflected axis: it is normal to it in S and
  // turned back to B, so its B components hold the axial force tilted by s.
  const SliceAeroLoads rigid = slices.Evaluate(flow, Eigen::Vector3d::Zero());
  EXPECT_GT(std::abs(loads.slices[1].force_B.z()), 1.0);
  EXPECT_NEAR(rigid.slices[1].force_B.z(), 0.0, 1e-12);
  // Yaw-plane: rotation +s about z_B tilts the axis to +y_B: beta = -s.
  std::vector<SliceElasticState> yaw(3);
  yaw[2].rotation = {0, 0, s};
  EXPECT_NEAR(slices.Evaluate(flow, Eigen::Vector3d::Zero(), yaw).slices[2].beta_local, -s, 1e-9);
  EXPECT_THROW(slices.Evaluate(flow, Eigen::Vector3d::Zero(), std::vector<SliceElasticState>(2)),
               std::invalid_argument);
}

TEST(SliceAerodynamics, LoadsAreSmoothThroughZeroIncidenceAndZeroAirspeed) {
  const SliceAerodynamics slices(ConsistentSplit(WholeVehicle()));
  // Zero airspeed: no load, finite angles.
  const SliceAeroLoads rest = slices.Evaluate(Flow(Eigen::Vector3d::Zero()), Eigen::Vector3d::Zero());
  EXPECT_EQ(rest.force_B.norm(), 0.0);
  EXPECT_EQ(rest.slices[0].alpha_local, 0.0);
  // dF_z/dw at w = 0 by central differences equals the slope q S CN_alpha / V
  // of the linear law, from both sides of zero incidence alike.
  const double V = 250.0, h = 1e-4;
  auto fz = [&](double w) {
    return slices.Evaluate(Flow({V, 0, w}), Eigen::Vector3d::Zero()).force_B.z();
  };
  const AeroParams whole = WholeVehicle();
  const double mach = V / 300.0;
  const double expected = -0.5 * 0.9 * whole.reference_area * V * whole.cn_alpha(mach);
  EXPECT_NEAR((fz(h) - fz(-h)) / (2 * h), expected, 1e-6 * std::abs(expected));
  EXPECT_NEAR((fz(h) - fz(0)) / h, expected, 1e-5 * std::abs(expected));
}

TEST(SliceAerodynamics, GeneralizedForceIsTheVirtualWorkOfTheSliceLoads) {
  const SliceAerodynamics slices(ConsistentSplit(WholeVehicle()));
  const SliceAeroLoads loads =
      slices.Evaluate(Flow({300.0, 10.0, 20.0}), Eigen::Vector3d::Zero());
  // Two modes: a pitch-plane one and a yaw-plane one, by hand.
  std::vector<StationModalShape> shape(3);
  std::vector<const StationModalShape*> ptr;
  double expected0 = 0, expected1 = 0;
  for (int i = 0; i < 3; ++i) {
    const double d = 0.1 * (i + 1), g = -0.02 * (i + 2);
    shape[i].displacement = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, 2);
    shape[i].rotation = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, 2);
    shape[i].displacement(2, 0) = d;
    shape[i].rotation(1, 0) = -g;
    shape[i].displacement(1, 1) = 2 * d;
    shape[i].rotation(2, 1) = g;
    expected0 += d * loads.slices[i].force_B.z() - g * loads.slices[i].moment_B.y();
    expected1 += 2 * d * loads.slices[i].force_B.y() + g * loads.slices[i].moment_B.z();
    ptr.push_back(&shape[i]);
  }
  const Eigen::VectorXd q = SliceGeneralizedForce(loads, ptr);
  ASSERT_EQ(q.size(), 2);
  EXPECT_NEAR(q(0), expected0, 1e-9 * std::abs(expected0));
  EXPECT_NEAR(q(1), expected1, 1e-9 * std::abs(expected1));
  EXPECT_NE(expected0, 0.0);
}

// The calls a flexible plant makes: elastic states from modal coordinates
// at the stations named like the slices, and the generalised forces of the
// slice loads through the same shapes.
TEST(SliceAerodynamics, ElasticStatesAndGeneralizedForceFromBendingModes) {
  const SliceAerodynamics slices(ConsistentSplit(WholeVehicle()));
  ModalCondition c;
  BendingMode pitch, yaw;
  pitch.name = "pitch1";
  pitch.plane = BendingPlane::kPitch;
  yaw.name = "yaw1";
  yaw.plane = BendingPlane::kYaw;
  for (BendingMode* m : {&pitch, &yaw}) {
    m->omega_rad_s = 20.0;
    m->displacement = Eigen::Vector4d(0.010, -0.004, 0.006, 0.002);  // slice01..03, imu
    m->slope = Eigen::Vector4d(-0.001, 0.0005, 0.002, 0.0);
    c.modes.push_back(*m);
  }
  const BendingModes modes(c, {"slice01", "slice02", "slice03", "imu"});
  const Eigen::Vector2d eta(3.0, -2.0), eta_dot(40.0, 25.0);
  const std::vector<SliceElasticState> el = slices.ElasticStates(modes, eta, eta_dot);
  ASSERT_EQ(el.size(), 3u);
  // slice02 (index 1): pitch plane along z_B, yaw plane along y_B.
  EXPECT_DOUBLE_EQ(el[1].displacement.z(), -0.004 * 3.0);
  EXPECT_DOUBLE_EQ(el[1].displacement.y(), -0.004 * -2.0);
  EXPECT_DOUBLE_EQ(el[1].rotation.y(), -0.0005 * 3.0);  // theta_y = -dw_z/dx
  EXPECT_DOUBLE_EQ(el[1].rotation.z(), 0.0005 * -2.0);  // theta_z = +dw_y/dx
  EXPECT_DOUBLE_EQ(el[1].velocity.z(), -0.004 * 40.0);
  // The flexible slice flow: the elastic velocity adds to w (atan(w_el / V)
  // less the slope, as in ElasticSlopeAndVelocityEnterTheLocalFlow).
  const double V = 300.0;
  const SliceAeroLoads loads = slices.Evaluate(Flow({V, 0, 0}), Eigen::Vector3d::Zero(), el);
  EXPECT_NEAR(loads.slices[1].alpha_local, std::atan(-0.004 * 40.0 / V) + (-0.0005 * 3.0), 1e-6);
  const Eigen::VectorXd q = slices.GeneralizedForce(modes, loads);
  ASSERT_EQ(q.size(), 2);
  double q0 = 0, q1 = 0;
  for (int i = 0; i < 3; ++i) {
    const StationModalShape& sh = modes.At(SliceName(i, 3));
    q0 += sh.displacement.col(0).dot(loads.slices[i].force_B) + sh.rotation.col(0).dot(loads.slices[i].moment_B);
    q1 += sh.displacement.col(1).dot(loads.slices[i].force_B) + sh.rotation.col(1).dot(loads.slices[i].moment_B);
  }
  EXPECT_NEAR(q(0), q0, 1e-12 * std::abs(q0));
  EXPECT_NEAR(q(1), q1, 1e-12 * std::abs(q1) + 1e-12);
  EXPECT_NE(q0, 0.0);
  // Rigid vehicle: no modes, no elastic motion, no generalised force.
  EXPECT_EQ(slices.ElasticStates(BendingModes(), Eigen::VectorXd(), Eigen::VectorXd())[2].displacement.norm(), 0.0);
  EXPECT_EQ(slices.GeneralizedForce(BendingModes(), loads).size(), 0);
  // Modal data without the slice stations: the plant's InputError.
  const BendingModes other(c, {"a", "b", "c", "imu"});
  EXPECT_THROW(slices.ElasticStates(other, eta, eta_dot), InputError);
}

TEST(SliceAerodynamics, NamesAndBadSlices) {
  EXPECT_EQ(SliceName(6, 30), "slice07");
  EXPECT_EQ(SliceName(29, 30), "slice30");
  EXPECT_EQ(SliceName(6, 120), "slice007");
  const std::vector<AeroSliceParams> good = ConsistentSplit(WholeVehicle());
  EXPECT_EQ(SliceAerodynamics(good).slices()[2].name, "slice03");
  auto message = [](std::vector<AeroSliceParams> s) {
    try {
      SliceAerodynamics a(std::move(s), "case.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto bad = good;
  bad[2].station = 15.0;
  EXPECT_EQ(message(bad),
            "case.toml: aero.slice[2].station_m: must exceed the previous slice's station (15 m), got 15");
  bad = good;
  bad[1].reference_area = 0;
  EXPECT_EQ(message(bad), "case.toml: aero.slice[1].reference_area_m2: must be positive, got 0");
  bad = good;
  bad[0].length = std::nan("");
  EXPECT_EQ(message(bad), "case.toml: aero.slice[0].length_m: must be positive, got nan");
  bad = good;
  bad[0].cm = Table2D();
  EXPECT_EQ(message(bad), "case.toml: aero.slice[0].cm: missing table");
  bad = good;
  bad[0].cn = Table2D({0.0, 1.0}, {0.0, 0.1}, Eigen::Matrix2d{{0.1, 0.3}, {0.0, 0.3}});
  EXPECT_EQ(message(bad),
            "case.toml: aero.slice[0].cn: must be 0 at 0 deg angle of attack (axisymmetric slice), got 0.1 at Mach 0");
  bad = good;
  bad[0].ca = Table2D({0.0, 1.0}, {-0.1, 0.1}, Eigen::Matrix2d{{0.1, 0.3}, {0.0, 0.3}});
  EXPECT_EQ(message(bad),
            "case.toml: aero.slice[0].ca: the angle-of-attack grid must start at 0 deg (total angle of attack), got -5.729577951 deg");
}

// ------------------------------------------------------------ in the plant

// Splits a whole-vehicle model into three slices at stations x (per Mach
// node m: fractions f with sum 1 and sum f x = x_cp(M)), exact at the nodes.
std::vector<AeroSliceParams> SplitWholeVehicle(const AeroParams& a, const std::array<double, 3>& x) {
  const std::vector<double>& mach = a.cn_alpha.x();
  std::vector<double> alpha;
  for (double d : kAlphaDeg) alpha.push_back(d * kDeg);
  std::vector<AeroSliceParams> out(3);
  for (int i = 0; i < 3; ++i) {
    Eigen::MatrixXd cn(mach.size(), alpha.size()), ca(mach.size(), alpha.size());
    for (size_t m = 0; m < mach.size(); ++m) {
      const double M = mach[m], xcp = a.cp_station(M), f1 = 0.2;  // slice 1 fixed share
      const double f2 = (xcp - f1 * x[1] - (1 - f1) * x[0]) / (x[2] - x[0]), f0 = 1 - f1 - f2;
      const std::array<double, 3> f = {f0, f1, f2};
      for (size_t j = 0; j < alpha.size(); ++j) {
        cn(m, j) = f[i] * a.cn_alpha(M) * std::sin(alpha[j]);
        ca(m, j) = (i == 0 ? 0.7 : 0.15) * a.ca(M) * std::cos(alpha[j]);
      }
    }
    out[i].station = x[i];
    out[i].length = 2.0;
    out[i].reference_area = a.reference_area;
    out[i].cn = Table2D(mach, alpha, cn);
    out[i].ca = Table2D(mach, alpha, ca);
    out[i].cm = Table2D(mach, alpha, Eigen::MatrixXd::Zero(mach.size(), alpha.size()));
  }
  return out;
}

// A state of `plant` at altitude h with the CG's air velocity in B of Mach
// `mach` at total angle of attack `alpha` in the plane at `phi` from z_B,
// and body rate `omega`.
Eigen::VectorXd StateAt(const LaunchVehiclePlant& plant, double t, double h, double mach, double alpha,
                        double phi, const Eigen::Vector3d& omega = Eigen::Vector3d::Zero()) {
  InitialStateParams init;
  init.time = t;
  init.pitch = 0.3;
  init.position = Eigen::Vector3d(h, 0, 0);
  init.body_rate = omega;
  const VehicleCase& vc = plant.vehicle();
  const Eigen::Matrix3d R_IB = plant.R_IL() * RotationFromPitchYawRoll(init.pitch, 0, 0);
  const Eigen::Vector3d cg = plant.CompositeCgAt(t);
  const double altitude =
      (Eigen::Vector3d(vc.earth.radius + vc.launch.site_altitude + h, 0, 0) + R_IB * cg).norm() - vc.earth.radius;
  const double V = mach * vc.environment.atmosphere.At(altitude).speed_of_sound_m_s;
  const Eigen::Vector3d v_B(V * std::cos(alpha), V * std::sin(alpha) * std::sin(phi),
                            V * std::sin(alpha) * std::cos(phi));
  init.velocity = R_IB * (v_B - omega.cross(cg));  // of the body origin
  return plant.StateFrom(init);
}

Eigen::VectorXd Derivative(const LaunchVehiclePlant& plant, double t, const Eigen::VectorXd& x,
                           SignalValues* values = nullptr) {
  SignalValues local;
  Eigen::VectorXd xdot(plant.num_states());
  plant.Evaluate(t, x, nullptr, values ? values : &local, &xdot);
  return xdot;
}

TEST(SliceAerodynamicsInPlant, ConsistentSplitGivesTheWholeVehiclePlantsDerivative) {
  VehicleCase whole = testing::TestVehicle();
  whole.environment.wind = WindField();  // calm: every slice in the same stream
  VehicleCase sliced = whole;
  sliced.aero.slices = SplitWholeVehicle(whole.aero, {4.0, 15.0, 27.0});
  const LaunchVehiclePlant pw(whole), ps(sliced);
  ASSERT_EQ(ps.slice_aerodynamics().size(), 3);
  int checked = 0;
  for (double mach : whole.aero.cn_alpha.x()) {
    if (mach == 0.0) continue;
    for (double a_deg : {2.0, 10.0})
      for (double phi_deg : {0.0, 90.0, 30.0}) {
        const Eigen::VectorXd x = StateAt(pw, 40.0, 9000.0, mach, a_deg * kDeg, phi_deg * kDeg);
        const Eigen::VectorXd dw = Derivative(pw, 40.0, x), ds = Derivative(ps, 40.0, x);
        for (int k = 0; k < dw.size(); ++k)
          EXPECT_NEAR(ds(k), dw(k), 1e-12 * std::abs(dw(k)) + 1e-12)
              << "state " << k << " Mach " << mach << " alpha " << a_deg << " phi " << phi_deg;
        ++checked;
      }
  }
  EXPECT_EQ(checked, 6 * static_cast<int>(whole.aero.cn_alpha.x().size() - 1));
  // And the aerodynamics matter here: without them the derivative differs.
  VehicleCase none = whole;
  none.aero.enabled = false;
  const Eigen::VectorXd x = StateAt(pw, 40.0, 9000.0, 1.5, 2.0 * kDeg, 0.0);
  EXPECT_GT((Derivative(LaunchVehiclePlant(none), 40.0, x) - Derivative(pw, 40.0, x)).norm(), 1.0);
}

TEST(SliceAerodynamicsInPlant, SliceAlphaSignalsCarryThePitchRateLeverArm) {
  VehicleCase vc = testing::TestVehicle();
  vc.environment.wind = WindField();
  vc.aero.slices = SplitWholeVehicle(vc.aero, {4.0, 15.0, 27.0});
  const LaunchVehiclePlant plant(vc);
  const double q = 0.04, t = 40.0;
  const Eigen::VectorXd x = StateAt(plant, t, 9000.0, 1.5, 0.0, 0.0, {0, q, 0});
  SignalValues values;
  Derivative(plant, t, x, &values);
  const double V = values.computed(plant.signal("body.speed"));  // CG speed (calm air: airspeed)
  const double x_cg = plant.CompositeCgAt(t).x();
  for (int i = 0; i < 3; ++i) {
    const double station = plant.slice_aerodynamics().slices()[i].station;
    const std::string name = SliceName(i, 3);
    EXPECT_NEAR(values.computed(plant.signal(name + ".alpha_local")), std::atan(-q * (station - x_cg) / V), 1e-8)
        << name;
    EXPECT_NEAR(values.computed(plant.signal(name + ".beta_local")), 0.0, 1e-12);
    EXPECT_EQ(plant.signals().spec(plant.signal(name + ".alpha_local")).unit, "rad");
  }
  EXPECT_NEAR(values.computed(plant.signal("aero.alpha")), 0.0, 1e-12);
}

// An integrator's stage asks for the state derivative alone: the slices'
// local angles (readouts) are skipped, the derivative is the same bits.
TEST(SliceAerodynamicsInPlant, ADerivativeOnlyEvaluationSkipsTheLocalAnglesAndKeepsTheDerivative) {
  const LaunchVehiclePlant plant(LoadCase(std::string(LVLIN_SOURCE_DIR) + "/cases/liftoff.toml"));
  ASSERT_GT(plant.slice_aerodynamics().size(), 0);
  const double t = 40.0;
  Eigen::VectorXd x = plant.InitialState();
  x.segment<3>(3) = Eigen::Vector3d(300.0, 12.0, -9.0);  // air at an incidence
  SignalValues all, derivative_only;
  derivative_only.set_readouts_wanted(false);
  Eigen::VectorXd xdot_all, xdot_only;
  plant.Evaluate(t, x, nullptr, &all, &xdot_all);
  plant.Evaluate(t, x, nullptr, &derivative_only, &xdot_only);
  ASSERT_EQ(xdot_all.size(), xdot_only.size());
  for (Eigen::Index i = 0; i < xdot_all.size(); ++i) EXPECT_EQ(xdot_all(i), xdot_only(i)) << i;
  const int alpha = plant.signal(plant.slice_aerodynamics().slices()[0].name + ".alpha_local");
  EXPECT_GT(std::abs(all.computed(alpha)), 1e-3);
  EXPECT_EQ(derivative_only.computed(alpha), 0.0);
  EXPECT_FALSE(derivative_only.readouts_wanted());  // Reset keeps it
}

TEST(SliceAerodynamicsInPlant, ShippedSlicesSumToTheShippedWholeVehicleTables) {
  // cases/vega_slices.csv is written with 10 significant digits: the sliced
  // lift-off case reproduces its own whole-vehicle model to about 1e-10.
  VehicleCase sliced = LoadCase(fs::path(LVLIN_SOURCE_DIR) / "cases" / "liftoff.toml");
  ASSERT_EQ(sliced.aero.slices.size(), 30u);
  EXPECT_EQ(sliced.aero.slices[6].name, "slice07");
  sliced.environment.wind = WindField();
  sliced.modes.reset();  // rigid: the whole-vehicle model has no modal forces
  VehicleCase whole = sliced;
  whole.aero.slices.clear();
  const LaunchVehiclePlant pw(whole), ps(sliced);
  for (double mach : {0.5, 1.05, 1.5, 3.0})
    for (double a_deg : {1.0, 5.0}) {
      const Eigen::VectorXd x = StateAt(pw, 45.0, 11000.0, mach, a_deg * kDeg, 0.4);
      const Eigen::VectorXd dw = Derivative(pw, 45.0, x), ds = Derivative(ps, 45.0, x);
      const StateBlock rate = pw.body_rate(), vel = pw.velocity();
      EXPECT_LT((ds - dw).segment(rate.x, 3).norm(), 1e-9 * dw.segment(rate.x, 3).norm()) << mach;
      EXPECT_LT((ds - dw).segment(vel.x, 3).norm(), 1e-9 * dw.segment(vel.x, 3).norm()) << mach;
    }
}

// ------------------------------------------------------------ case files

// A copy of the shipped cases folder where `edit` changes one file.
fs::path EditedCases(const std::string& name, const std::string& file,
                     const std::function<std::string(std::string)>& edit) {
  const fs::path dir = testing::FreshTempDir("slices_" + name);
  fs::copy(fs::path(LVLIN_SOURCE_DIR) / "cases", dir, fs::copy_options::recursive);
  std::ifstream in(dir / file);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  in.close();
  std::ofstream(dir / file) << edit(text);
  return dir;
}

std::string LoadError(const fs::path& toml) {
  try {
    LoadCase(toml);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// Replaces every `from` in the rows of one slice of the CSV (field by field).
std::string EditSliceRows(std::string text, int slice, int column, const std::string& value,
                          int only_row = -1) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  int row = 0;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#' && line.rfind(std::to_string(slice) + ",", 0) == 0 &&
        (only_row < 0 || row++ == only_row)) {
      std::vector<std::string> f;
      std::stringstream ls(line);
      for (std::string cell; std::getline(ls, cell, ',');) f.push_back(cell);
      f[column] = " " + value;
      line.clear();
      for (size_t k = 0; k < f.size(); ++k) line += (k ? "," : "") + f[k];
    }
    out << line << "\n";
  }
  return out.str();
}

// Line of the first row of a slice in the shipped CSV: 12 header lines, then
// 70 rows (10 Mach x 7 alpha) per slice.
int FirstLine(int slice) { return 13 + 70 * (slice - 1); }

TEST(SliceCaseFiles, CsvSlicesBadInputNamesFileLineAndColumn) {
  auto csv_case = [](const std::string& name, const std::function<std::string(std::string)>& edit) {
    return EditedCases(name, "vega_slices.csv", edit);
  };
  fs::path dir = csv_case("unsorted", [](std::string t) { return EditSliceRows(t, 5, 1, "4.0"); });
  EXPECT_EQ(LoadError(dir / "liftoff.toml"),
            (dir / "vega_slices.csv").string() + ":" + std::to_string(FirstLine(5)) +
                ": station_m: must exceed the previous slice's station (4.2 m), got 4");
  dir = csv_case("area", [](std::string t) { return EditSliceRows(t, 3, 3, "0", 4); });
  EXPECT_EQ(LoadError(dir / "liftoff.toml"), (dir / "vega_slices.csv").string() + ":" +
                                                 std::to_string(FirstLine(3) + 4) +
                                                 ": reference_area_m2: must be positive, got 0");
  dir = csv_case("nan", [](std::string t) { return EditSliceRows(t, 2, 6, "nan", 9); });
  EXPECT_EQ(LoadError(dir / "liftoff.toml"), (dir / "vega_slices.csv").string() + ":" +
                                                 std::to_string(FirstLine(2) + 9) + ": cn: must be finite, got nan");
  dir = csv_case("cn0", [](std::string t) { return EditSliceRows(t, 30, 6, "0.01", 0); });
  EXPECT_EQ(LoadError(dir / "liftoff.toml"),
            (dir / "vega_slices.csv").string() + ":" + std::to_string(FirstLine(30)) +
                ": cn: must be 0 at 0 deg angle of attack (axisymmetric slice), got 0.01 at Mach 0");
  dir = csv_case("alpha", [](std::string t) { return EditSliceRows(t, 4, 5, "3", 8); });
  EXPECT_EQ(LoadError(dir / "liftoff.toml"),
            (dir / "vega_slices.csv").string() + ":" + std::to_string(FirstLine(4) + 8) +
                ": alpha_deg: expected 0.1 (the angles of attack of the slice's first Mach), got 3");
  dir = csv_case("order", [](std::string t) { return EditSliceRows(t, 7, 0, "8"); });
  EXPECT_EQ(LoadError(dir / "liftoff.toml"),
            (dir / "vega_slices.csv").string() + ":" + std::to_string(FirstLine(7)) +
                ": slice: expected slice 7 (slices numbered 1, 2, ... in order, rows of a slice together), got 8");
  // A missing table: no cn column.
  dir = csv_case("nocn", [](std::string t) {
    const size_t h = t.find("alpha_deg, cn, ca");
    t.replace(h, 17, "alpha_deg, cx, ca");
    return t;
  });
  EXPECT_EQ(LoadError(dir / "liftoff.toml"),
            (dir / "vega_slices.csv").string() +
                ":12: cn: no such column; columns are slice, station_m, length_m, reference_area_m2, mach, "
                "alpha_deg, cx, ca");
}

// The lift-off case with its CSV slices replaced by inline tables.
std::string InlineSlices(std::string toml, const std::string& slices) {
  const std::string csv = "[aero.slices]\ncsv = \"vega_slices.csv\"\n";
  const size_t at = toml.find(csv);
  if (at == std::string::npos) return "[aero.slices] block not found";
  toml.replace(at, csv.size(), slices);
  return toml;
}

constexpr const char* kTwoSlices = R"([[aero.slice]]
station_m = 8.0
length_m = 16.0
reference_area_m2 = 7.0686
mach = [0.0, 2.0]
alpha_deg = [0.0, 10.0]
cn = [[0.0, 0.1], [0.0, 0.12]]
ca = [[0.3, 0.3], [0.4, 0.4]]

[[aero.slice]]
station_m = 24.0
length_m = 12.0
reference_area_m2 = 7.0686
mach = [0.0, 2.0]
alpha_deg = [0.0, 10.0]
cn = [[0.0, 0.3], [0.0, 0.35]]
ca = [[0.1, 0.1], [0.1, 0.1]]
cm = [[0.0, -0.01], [0.0, -0.02]]
)";

// Line of the n-th occurrence of `key` in `text` (1-based lines).
int LineOf(const std::string& text, const std::string& key, int occurrence = 1) {
  size_t pos = 0;
  for (int k = 0; k < occurrence; ++k) pos = text.find(key, k ? pos + 1 : 0);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

TEST(SliceCaseFiles, InlineSlicesLoadAndBadInputNamesLineAndKey) {
  auto inline_case = [](const std::string& name, const std::string& from, const std::string& to) {
    return EditedCases(name, "liftoff.toml", [&](std::string t) {
      std::string s = kTwoSlices;
      if (!from.empty()) s.replace(s.find(from), from.size(), to);
      return InlineSlices(t, s);
    });
  };
  fs::path dir = inline_case("ok", "", "");
  const VehicleCase vc = LoadCase(dir / "liftoff.toml");
  ASSERT_EQ(vc.aero.slices.size(), 2u);
  EXPECT_EQ(vc.aero.slices[1].name, "slice02");
  EXPECT_DOUBLE_EQ(vc.aero.slices[1].cm(2.0, 10.0 * kDeg), -0.02);
  EXPECT_DOUBLE_EQ(vc.aero.slices[0].cm(1.0, 5.0 * kDeg), 0.0);  // default
  EXPECT_DOUBLE_EQ(vc.aero.slices[0].cn(1.0, 5.0 * kDeg), 0.5 * 0.5 * (0.1 + 0.12));
  std::ifstream in(dir / "liftoff.toml");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string file = (dir / "liftoff.toml").string();

  dir = inline_case("unsorted", "station_m = 24.0", "station_m = 8.0");
  EXPECT_EQ(LoadError(dir / "liftoff.toml"),
            (dir / "liftoff.toml").string() + ":" + std::to_string(LineOf(text, "station_m = 24.0")) +
                ": aero.slice[1].station_m: must exceed the previous slice's station (8 m), got 8");
  dir = inline_case("area", "reference_area_m2 = 7.0686\nmach", "reference_area_m2 = -1.0\nmach");
  EXPECT_EQ(LoadError(dir / "liftoff.toml"),
            (dir / "liftoff.toml").string() + ":" + std::to_string(LineOf(text, "reference_area_m2 = 7.0686\nmach")) +
                ": aero.slice[0].reference_area_m2: must be positive, got -1");
  dir = inline_case("nan", "length_m = 12.0", "length_m = nan");
  EXPECT_EQ(LoadError(dir / "liftoff.toml").substr(0, (dir / "liftoff.toml").string().size() + 5 + 25),
            (dir / "liftoff.toml").string() + ":" + std::to_string(LineOf(text, "length_m = 12.0")) +
                ": aero.slice[1].length_m: ");
  dir = inline_case("missing", "ca = [[0.3, 0.3], [0.4, 0.4]]\n", "");
  EXPECT_EQ(LoadError(dir / "liftoff.toml"),
            (dir / "liftoff.toml").string() + ":" + std::to_string(LineOf(text, "[[aero.slice]]")) +
                ": aero.slice[0].ca: missing required key");  // 'cn', read already, is no misspelling
  dir = inline_case("cn0", "cn = [[0.0, 0.3]", "cn = [[0.2, 0.3]");
  EXPECT_EQ(LoadError(dir / "liftoff.toml"),
            (dir / "liftoff.toml").string() + ":" + std::to_string(LineOf(text, "cn = [[0.0, 0.3]")) +
                ": aero.slice[1].cn: must be 0 at 0 deg angle of attack (axisymmetric slice), got 0.2 at Mach 0");
  dir = inline_case("shape", "cn = [[0.0, 0.3], [0.0, 0.35]]", "cn = [[0.0, 0.3]]");
  EXPECT_NE(LoadError(dir / "liftoff.toml").find(":" + std::to_string(LineOf(text, "cn = [[0.0, 0.3]")) +
                                                 ": aero.slice[1].cn: expected a 2 x 2 matrix"),
            std::string::npos)
      << LoadError(dir / "liftoff.toml");
  (void)file;
}

TEST(SliceCaseFiles, CheckCommandExitsTwoOnBadSlices) {
  const fs::path dir = EditedCases("cli", "vega_slices.csv", [](std::string t) { return EditSliceRows(t, 5, 1, "4.0"); });
  const std::string cmd = std::string(LVLIN_EXE) + " check '" + (dir / "liftoff.toml").string() + "' > '" +
                          (dir / "out.txt").string() + "' 2> '" + (dir / "err.txt").string() + "'";
  const int raw = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 2);
  std::ifstream err(dir / "err.txt");
  const std::string text((std::istreambuf_iterator<char>(err)), {});
  EXPECT_EQ(text, "lvlin: error: " + (dir / "vega_slices.csv").string() + ":" + std::to_string(FirstLine(5)) +
                      ": station_m: must exceed the previous slice's station (4.2 m), got 4\n");
}

}  // namespace
}  // namespace lvlin
