// Bending modes inside the nonlinear launcher plant
// (models/launch_vehicle_plant.h, models/lv_nozzle_dynamics.h): the rigid
// limit, the two mass-matrix formulations, the modal eigenvalues of the
// linearised vehicle, the gyro's view of the slope, linear against
// nonlinear, sensors, loads and input errors. Modal data: a free-free
// uniform beam (tests/models/flexible_fixtures.h) on the VEGA-like vehicle.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <memory>
#include <random>

#include "analysis/eigen_table.h"
#include "app/case_file.h"
#include "app/run_case.h"
#include "lib/errors.h"
#include "linearize/linearize.h"
#include "linearize/trim.h"
#include "models/case_loader.h"
#include "models/launch_vehicle_plant.h"
#include "tests/utilities/test_vehicle.h"
#include "tests/linearize/small_signal_step.h"
#include "tests/models/flexible_fixtures.h"

namespace lvlin {
namespace {

using cd = std::complex<double>;
using testing::BeamModalData;
using testing::BeamSpec;
using testing::PlantStations;

std::string Sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

cd Transfer(const LinearModel& m, int out, int in, cd s) {
  const int n = m.num_states();
  const Eigen::MatrixXcd sI_A = s * Eigen::MatrixXcd::Identity(n, n) - m.A.cast<cd>();
  const Eigen::VectorXcd x = sI_A.partialPivLu().solve(m.B.col(in).cast<cd>().eval());
  return (m.C.row(out).cast<cd>() * x)(0) + m.D(out, in);
}

VehicleCase FlexibleCase(ModalData data) {
  VehicleCase c = testing::TestVehicle();
  c.modes = std::make_shared<const ModalData>(std::move(data));
  return c;
}

// A state away from trim: every tangent coordinate perturbed by a fraction of its scale.
Eigen::VectorXd PerturbedState(const LaunchVehiclePlant& plant, unsigned seed, double size = 3.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::VectorXd x0 = plant.InitialState();
  const Eigen::VectorXd s = plant.tangent_scale(x0);
  Eigen::VectorXd dx(plant.num_tangent());
  for (int i = 0; i < dx.size(); ++i) dx(i) = size * s(i) * u(rng);
  dx.segment<2>(plant.nozzle_angle().dx) = Eigen::Vector2d(0.05, -0.03);  // rad
  return plant.Retract(x0, dx);
}

TEST(FlexiblePlant, StatesAndSignalsAreNamedAfterTheModes) {
  const LaunchVehiclePlant plant(FlexibleCase(BeamModalData(BeamSpec{}, PlantStations())));
  ASSERT_EQ(plant.num_modes(), 6);
  const VehicleCase rigid = testing::TestVehicle();
  const LaunchVehiclePlant rigid_plant(rigid);
  EXPECT_EQ(plant.num_tangent(), rigid_plant.num_tangent() + 12);
  EXPECT_EQ(plant.num_states(), rigid_plant.num_states() + 12);
  const StateBlock q = plant.modal_coordinates(), r = plant.modal_rates();
  EXPECT_EQ(q.dx_size, 6);
  EXPECT_EQ(plant.tangent_specs()[q.dx].name, "mode.pitch1.eta");
  EXPECT_EQ(plant.tangent_specs()[q.dx + 3].name, "mode.yaw1.eta");
  EXPECT_EQ(plant.tangent_specs()[r.dx + 2].name, "mode.pitch3.eta_rate");
  EXPECT_EQ(plant.tangent_specs()[r.dx].unit, "sqrt(kg)*m/s");
  EXPECT_TRUE(plant.signals().Find("mode.yaw2.eta").has_value());
}

// Modal data with no modes are the rigid vehicle, bit for bit (state,
// derivative and every signal).
TEST(FlexiblePlant, ZeroModesReproduceTheRigidPlantExactly) {
  VehicleCase rigid = testing::TestVehicle();
  rigid.initial.velocity = {120, 3, -2};
  ModalData none;
  for (const auto& s : PlantStations()) none.stations.push_back(s.first);
  none.conditions.push_back(ModalCondition{0.0, {}, "none"});
  VehicleCase empty = rigid;
  empty.modes = std::make_shared<const ModalData>(none);
  for (auto f : {ModelParams::Formulation::kSchur, ModelParams::Formulation::kDense}) {
    empty.model.formulation = f;
    const LaunchVehiclePlant a(rigid), b(empty);
    ASSERT_EQ(a.num_states(), b.num_states());
    ASSERT_EQ(b.num_modes(), 0);
    for (unsigned seed : {1u, 2u, 3u}) {
      const Eigen::VectorXd x = PerturbedState(a, seed);
      SignalValues va, vb;
      Eigen::VectorXd da, db;
      a.Evaluate(12.0, x, nullptr, &va, &da);
      b.Evaluate(12.0, x, nullptr, &vb, &db);
      for (int i = 0; i < da.size(); ++i) EXPECT_EQ(da(i), db(i)) << i;
      for (int i = 0; i < va.all_computed().size(); ++i) EXPECT_EQ(va.computed(i), vb.computed(i)) << i;
    }
  }
}

// Dense Cholesky of the whole bordered matrix and the Schur complement of its
// identity block give the same derivative to 1e-10 (relative, per block).
TEST(FlexiblePlant, DenseAndSchurFormulationsAgreeTo1e10) {
  BeamSpec spec;
  spec.modes_per_plane = 4;
  VehicleCase c = FlexibleCase(BeamModalData(spec, PlantStations(), {0.0, 100.0}, {1.0, 1.4}));
  c.initial.velocity = {150, 2, -1};
  c.initial.position = {3000, 0, 0};
  c.initial.body_rate = {0.02, -0.05, 0.03};
  const LaunchVehiclePlant schur(c);
  c.model.formulation = ModelParams::Formulation::kDense;
  const LaunchVehiclePlant dense(c);
  double worst = 0;
  for (unsigned seed : {4u, 5u, 6u, 7u}) {
    const Eigen::VectorXd x = PerturbedState(schur, seed);
    SignalValues va, vb;
    Eigen::VectorXd da, db;
    schur.Evaluate(33.0, x, nullptr, &va, &da);
    dense.Evaluate(33.0, x, nullptr, &vb, &db);
    auto block = [&](StateBlock b) {
      const double size = da.segment(b.x, b.x_size).cwiseAbs().maxCoeff();
      ASSERT_GT(size, 0.0);
      const double e = (da.segment(b.x, b.x_size) - db.segment(b.x, b.x_size)).cwiseAbs().maxCoeff() / size;
      EXPECT_LT(e, 1e-10);
      worst = std::max(worst, e);
    };
    block(schur.velocity());
    block(schur.body_rate());
    block(schur.nozzle_rate());
    block(schur.modal_rates());
    const double h = (va.all_computed() - vb.all_computed()).cwiseAbs().maxCoeff();
    EXPECT_LT(h, 1e-10 * va.all_computed().cwiseAbs().maxCoeff());
  }
  RecordProperty("worst_relative_difference", Sci(worst));
}

// Both formulations give the same linear model of the shipped flexible
// lift-off case (30 slices, 3 modes per plane), trimmed the same way.
TEST(FlexiblePlant, DenseAndSchurGiveTheSameLinearModelOfTheLiftoffCase) {
  const CaseFile file = LoadCaseFile(std::string(LVLIN_SOURCE_DIR) + "/cases/liftoff.toml");
  VehicleCase c = file.vehicle;
  ASSERT_EQ(c.model.formulation, ModelParams::Formulation::kSchur);
  const LaunchVehiclePlant schur(c);
  c.model.formulation = ModelParams::Formulation::kDense;
  const LaunchVehiclePlant dense(c);
  ASSERT_EQ(schur.num_modes(), 6);
  const TrimResult tr = Trim(schur, 0.0, schur.InitialState(), LauncherTrimProblem(schur));
  LinearizationRequest req;
  req.inputs = file.analysis.inputs;
  req.outputs = file.analysis.outputs;
  req.openings = file.analysis.openings;
  const LinearModel a = Linearize(schur, tr.point, req), b = Linearize(dense, tr.point, req);
  auto rel = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    return (x - y).cwiseAbs().maxCoeff() / std::max(x.cwiseAbs().maxCoeff(), 1e-300);
  };
  // Central differences of two derivatives equal to round-off: the models
  // agree to the differencing noise (steps 1e-6 of the scales).
  EXPECT_LT(rel(a.A, b.A), 1e-8);
  EXPECT_LT(rel(a.B, b.B), 1e-8);
  EXPECT_LT(rel(a.C, b.C), 1e-8);
  RecordProperty("relative_difference_A", Sci(rel(a.A, b.A)));
  // The lift-off bending modes are in the eigen table, near their input
  // frequencies (thrust, nozzle and actuator coupling move them a little).
  const std::vector<EigenEntry> table = ComputeEigenTable(a, 1);
  const ModalCondition m = schur.ModesAt(0.0).condition();
  for (const BendingMode& mode : m.modes) {
    const double f = mode.omega_rad_s / (2 * M_PI);
    bool found = false;
    for (const EigenEntry& e : table)
      if (!e.dominant.empty() && e.dominant[0].rfind("mode." + mode.name + ".", 0) == 0 &&
          std::abs(e.freq_hz - f) < 0.1 * f)
        found = true;
    EXPECT_TRUE(found) << mode.name << " at " << f << " Hz";
  }
}

// The bordered mass matrix is symmetric positive definite with the identity
// modal block, and the nozzle rows carry the nozzle's inertial coupling to the
// modes: G^T (m [c]x V_e + J Phi_theta), which at zero deflection is, for a
// pitch mode, m l_n d(P) + (J_n + m l_n^2) g(P) (the nozzle's first and second
// moments about the pivot times the pivot displacement and slope).
TEST(FlexiblePlant, MassMatrixIsBorderedWithTheNozzleCoupling) {
  const VehicleCase c = FlexibleCase(BeamModalData(BeamSpec{}, PlantStations()));
  const LaunchVehiclePlant plant(c);
  const BendingModes modes = plant.ModesAt(0.0);
  LvModalState ms;
  ms.pivot_displacement = {modes.At("pivot").displacement};
  ms.pivot_rotation = {modes.At("pivot").rotation};
  ms.omega = modes.omega_rad_s();
  ms.zeta = modes.damping_ratio();
  ms.eta = Eigen::VectorXd::Zero(6);
  ms.eta_rate = Eigen::VectorXd::Zero(6);
  LvNozzleMotion motion;
  const LvNozzleKane kane(plant.MassPropertiesAt(0.0), motion, &ms);
  const Eigen::MatrixXd M = kane.FullMassMatrix();
  EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-9 * M.cwiseAbs().maxCoeff());
  EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(M).info(), Eigen::Success);
  EXPECT_TRUE(M.bottomRightCorner(6, 6).isIdentity(0.0));
  const NozzleParams& nz = c.nozzle;
  const double m = nz.mass, l = nz.cg_offset, Jp = nz.inertia_cg(1, 1) + m * l * l;
  // Zero deflection: no coupling of the rigid rows (mean axes).
  EXPECT_LT(kane.coupling_matrix().topRows<6>().cwiseAbs().maxCoeff(), 1e-12);
  const BendingMode& p1 = modes.condition().modes[0];
  // Nozzle pitch row: G_0 = y_B. Per unit delta_pitch' the nozzle CG moves
  // l along z_B and turns at 1 about y_B; per unit eta' (pitch mode,
  // theta_y = -g) it moves d - l g along z_B and turns at -g: the coupling
  // is m l (d - l g) - J_cg g = m l d - J_pivot g.
  const double want = m * l * p1.displacement(0) - Jp * p1.slope(0);
  EXPECT_NEAR(kane.coupling_matrix()(6, 0), want, 1e-9 * std::abs(want));
}

// Nozzle clamped, no aerodynamics, thrust or gravity, GNC off: the free-free
// vehicle's linear model has exactly the input modes (interpolated at
// t = 50 s between conditions at 0 and 100 s, frequencies x1 and x1.5). The
// modes are of the vehicle with the nozzle locked (mean axes), so with the
// nozzle clamped nothing else couples to them; the aft skirt between pivot
// and piston anchors is rigid (anchor shapes continue the pivot section), so
// the actuator strokes do not see the modes either.
TEST(FlexiblePlant, ClampedNozzleEigenTableRecoversEveryModalFrequencyAndDamping) {
  BeamSpec spec;
  spec.modes_per_plane = 4;
  ModalData data = BeamModalData(spec, PlantStations(), {0.0, 100.0}, {1.0, 1.5});
  testing::RigidAftSkirt(data);
  VehicleCase c = FlexibleCase(data);
  c.nozzle.clamped = true;
  c.aero.enabled = false;
  c.earth.gravity = false;
  c.gnc.enabled = false;
  c.thrust.thrust = Table1D::Constant(0.0);
  const LaunchVehiclePlant plant(c);
  const double t = 50.0;
  LinearizationRequest req;
  req.inputs = {"piston1.cmd"};
  req.outputs = {"imu.rate.q"};
  const LinearModel lm = Linearize(plant, t, plant.InitialState(), req);
  const std::vector<EigenEntry> table = ComputeEigenTable(lm, 2);
  const ModalCondition mid = plant.ModesAt(t).condition();
  ASSERT_EQ(mid.modes.size(), 8u);
  double worst_f = 0, worst_z = 0;
  for (const BendingMode& m : mid.modes) {
    const double f = m.omega_rad_s / (2 * M_PI);
    EXPECT_NEAR(m.omega_rad_s, 1.25 * BeamModalData(spec, PlantStations()).conditions[0].modes[&m - &mid.modes[0]].omega_rad_s,
                1e-9 * m.omega_rad_s);
    const EigenEntry* best = nullptr;
    for (const EigenEntry& e : table)
      if (e.value.imag() > 0 && (!best || std::abs(e.freq_hz - f) < std::abs(best->freq_hz - f))) best = &e;
    ASSERT_NE(best, nullptr);
    const double ef = std::abs(best->freq_hz - f) / f, ez = std::abs(best->damping - m.damping_ratio) / m.damping_ratio;
    EXPECT_LT(ef, 1e-6) << m.name;
    EXPECT_LT(ez, 1e-6) << m.name;
    worst_f = std::max(worst_f, ef);
    worst_z = std::max(worst_z, ez);
    // The eigenvector is the mode's ("bending 1 pitch" in the table).
    ASSERT_FALSE(best->dominant.empty());
    EXPECT_EQ(best->dominant[0].rfind("mode." + m.name + ".eta", 0), 0u) << best->dominant[0];
  }
  RecordProperty("worst_relative_frequency_error", Sci(worst_f));
  RecordProperty("worst_relative_damping_error", Sci(worst_z));
}

// The rate gyro sees the slope of the mode at its station. Mode 1 of a
// free-free beam has its slope node at mid-length (15 m): gyros at 13 m and
// 17 m see its contribution with opposite signs. The rest of the vehicle
// is the same in both plants (the IMU station enters only the sensor), so the
// bending part of imu.rate.q / piston2.cmd at the mode, G_imu - G_body,
// reverses, in proportion to the slopes.
TEST(FlexiblePlant, RateGyroBendingContributionChangesSignAcrossTheSlopeNode) {
  auto bending_part = [](double imu_station, double* slope) {
    VehicleCase c = FlexibleCase(BeamModalData(BeamSpec{}, PlantStations(imu_station)));
    c.imu.station = imu_station;
    const LaunchVehiclePlant plant(c);
    const TrimResult tr = Trim(plant, 0.0, plant.InitialState(), LauncherTrimProblem(plant));
    LinearizationRequest req;
    req.inputs = {"piston2.cmd"};
    req.outputs = {"imu.rate.q", "body.rate.q"};
    req.openings = {"gnc.piston_cmd"};
    const LinearModel m = Linearize(plant, tr.point, req);
    const BendingMode p1 = plant.ModesAt(0.0).condition().modes[0];
    *slope = p1.slope(3);
    // At the damped mode (its frequency is barely moved by the coupling).
    const cd s(0, p1.omega_rad_s);
    return Transfer(m, 0, 0, s) - Transfer(m, 1, 0, s);
  };
  double g13 = 0, g17 = 0;
  const cd d13 = bending_part(13.0, &g13), d17 = bending_part(17.0, &g17);
  ASSERT_LT(g13 * g17, 0.0);
  RecordProperty("bending_part_13m", std::to_string(d13.real()) + " " + std::to_string(d13.imag()));
  RecordProperty("bending_part_17m", std::to_string(d17.real()) + " " + std::to_string(d17.imag()));
  EXPECT_LT((d13 * std::conj(d17)).real(), 0.0);
  // Only pitch mode 1 reverses between the stations' slopes (modes 2, 3 have
  // other slopes), so compare with the mode-1 share: nearly equal and opposite.
  EXPECT_NEAR(std::abs(d13) / std::abs(d17), std::abs(g13 / g17), 0.2 * std::abs(g13 / g17));
}

// A 1e-4 m step on piston1.cmd, GNC open, frozen time, with 3 modes per
// plane: the linear model's output deviations match the nonlinear
// simulation's within 1% of their peak over 1.5 s (RK4 on both).
TEST(FlexiblePlant, LinearMatchesNonlinearForASmallPistonStepWithModes) {
  const LaunchVehiclePlant plant(FlexibleCase(BeamModalData(BeamSpec{}, PlantStations())));
  const TrimResult tr = Trim(plant, 0.0, plant.InitialState(), LauncherTrimProblem(plant));
  const std::vector<std::string> outs = {"nozzle.yaw", "body.yaw", "piston1.force", "imu.rate.r", "imu.att.yaw",
                                         "mode.yaw1.eta"};
  LinearizationRequest req;
  req.inputs = {"piston1.cmd"};
  req.outputs = outs;
  req.openings = {"gnc.piston_cmd"};
  const LinearModel m = Linearize(plant, tr.point, req);
  testing::ExpectLinearMatchesNonlinear(
      testing::CompareSmallStep(plant, tr.point, m, "piston1.cmd", outs, "gnc.piston_cmd", 1e-4, 2.5e-4, 6000),
      0.01);
}

// Thrust follows the elastic slope at the pivot: with a static modal
// coordinate and the nozzle at zero, the lateral thrust component is
// -T theta_y... seen as the modal force T d(P) (g(P)) per unit eta, the
// thrust-follower term of G7 Eq. 28 (-T sigma_T q / M_i). Checked on the
// modal acceleration of a clamped, massless nozzle, no gravity or aero,
// against the closed form eta'' = -omega^2 eta + T d(P) g(P) eta.
TEST(FlexiblePlant, ThrustFollowerForceOfTheModes) {
  BeamSpec spec;
  spec.modes_per_plane = 1;
  ModalData data = BeamModalData(spec, PlantStations());
  testing::RigidAftSkirt(data);
  VehicleCase c = FlexibleCase(data);
  c.nozzle.clamped = true;
  c.nozzle.mass = 0;
  c.nozzle.cg_offset = 0;
  c.nozzle.inertia_cg = Eigen::Matrix3d::Identity() * 1e-3;
  c.aero.enabled = false;
  c.earth.gravity = false;
  c.gnc.enabled = false;
  const LaunchVehiclePlant plant(c);
  Eigen::VectorXd x = plant.InitialState();
  const double eta = 0.2;
  x(plant.modal_coordinates().x) = eta;  // pitch1
  SignalValues v;
  Eigen::VectorXd xd;
  plant.Evaluate(0.0, x, nullptr, &v, &xd);
  const BendingMode p1 = plant.ModesAt(0.0).condition().modes[0];
  const double T = v.computed(plant.signal("thrust.force"));
  // Thrust along the nozzle axis turned by theta_y = -g eta: lateral
  // component along z_B = -T sin(theta_y)... = T g eta (small angle), modal
  // force d(P) times it; the rigid body accelerates, which the mean-axis modes
  // do not feel.
  const double theta = -p1.slope(0) * eta;
  const double follower = p1.displacement(0) * (-T * std::sin(theta));
  const double got = xd(plant.modal_rates().x) + p1.omega_rad_s * p1.omega_rad_s * eta;
  RecordProperty("thrust_follower_modal_force", std::to_string(follower));
  EXPECT_NEAR(got, follower, 1e-6 * std::abs(follower));
}

TEST(FlexiblePlant, BendingMomentByTheModeDisplacementMethod) {
  ModalData data = BeamModalData(BeamSpec{}, PlantStations());
  data.load_stations = {"sta15"};
  for (ModalCondition& c : data.conditions)
    for (std::size_t i = 0; i < c.modes.size(); ++i)
      c.modes[i].bending_moment = Eigen::VectorXd::Constant(1, 1000.0 * (i + 1));
  const LaunchVehiclePlant plant(FlexibleCase(data));
  Eigen::VectorXd x = plant.InitialState();
  const int q0 = plant.modal_coordinates().x;
  x.segment(q0, 6) << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;  // pitch1..3, yaw1..3
  SignalValues v;
  Eigen::VectorXd xd;
  plant.Evaluate(0.0, x, nullptr, &v, &xd);
  EXPECT_NEAR(v.computed(plant.signal("load.sta15.bending_moment.y")), 100 + 400 + 900, 1e-9);
  EXPECT_NEAR(v.computed(plant.signal("load.sta15.bending_moment.z")), 1600 + 2500 + 3600, 1e-9);
}

TEST(FlexiblePlant, SecondGyroSeesItsOwnSlopeRate) {
  std::vector<std::pair<std::string, double>> st = PlantStations();
  st.emplace_back("gyro2", 10.0);
  VehicleCase c = FlexibleCase(BeamModalData(BeamSpec{}, st));
  c.imu.gyro2_station = 10.0;
  const LaunchVehiclePlant plant(c);
  Eigen::VectorXd x = plant.InitialState();
  x(plant.modal_rates().x) = 0.5;       // pitch1 rate
  x(plant.modal_rates().x + 3) = -0.2;  // yaw1 rate
  SignalValues v;
  Eigen::VectorXd xd;
  plant.Evaluate(0.0, x, nullptr, &v, &xd);
  const ModalCondition m = plant.ModesAt(0.0).condition();
  EXPECT_NEAR(v.computed(plant.signal("gyro2.rate.q")), -m.modes[0].slope(4) * 0.5, 1e-15);
  EXPECT_NEAR(v.computed(plant.signal("gyro2.rate.r")), m.modes[3].slope(4) * -0.2, 1e-15);
  EXPECT_NEAR(v.computed(plant.signal("imu.rate.q")), -m.modes[0].slope(3) * 0.5, 1e-15);
}

TEST(FlexiblePlant, MissingStationIsAnInputError) {
  std::vector<std::pair<std::string, double>> st = {{"pivot", 2.0}, {"piston1.anchor", 3.2},
                                                    {"piston2.anchor", 3.2}};
  VehicleCase c = FlexibleCase(BeamModalData(BeamSpec{}, st));
  c.source_file = "cases/flex.toml";
  try {
    const LaunchVehiclePlant plant(c);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "cases/flex.toml: modes.stations: the plant needs the station 'imu' (given: pivot, "
                 "piston1.anchor, piston2.anchor)");
  }
}

}  // namespace
}  // namespace lvlin
