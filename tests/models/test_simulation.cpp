// Simulation: RK4 and Dormand-Prince against a closed form, the launcher's
// vertical lift-off, and the linear model against the nonlinear plant for a
// small piston-command step.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <cstdlib>
#include <sys/wait.h>
#include <filesystem>
#include <fstream>
#include <limits>
#include <unsupported/Eigen/MatrixFunctions>

#include "linearize/linearize.h"
#include "models/case_loader.h"
#include "models/launch_vehicle_plant.h"
#include "models/piston.h"
#include "tests/utilities/test_vehicle.h"
#include "models/simulation.h"
#include "tests/utilities/input_error.h"
#include "tests/utilities/scratch.h"

namespace lvlin {
namespace {

// x'' = -w^2 x as a System with one output signal "osc.x".
class Oscillator : public System {
 public:
  explicit Oscillator(double w) : w_(w) {
    id_ = registry_.Add("osc.x", "m", "position");
    specs_ = {{"x", "m", ""}, {"v", "m/s", ""}};
  }
  int num_states() const override { return 2; }
  int num_tangent() const override { return 2; }
  const std::vector<SignalSpec>& tangent_specs() const override { return specs_; }
  Eigen::VectorXd tangent_scale(const Eigen::VectorXd&) const override { return Eigen::Vector2d(1, 1); }
  const SignalRegistry& signals() const override { return registry_; }
  void Evaluate(double, const Eigen::VectorXd& x, const SignalInjection* inj, SignalValues* values,
                Eigen::VectorXd* xdot) const override {
    values->Reset(registry_, inj);
    values->Route(id_, x(0));
    *xdot = Eigen::Vector2d(x(1), -w_ * w_ * x(0));
  }

 private:
  double w_;
  int id_;
  SignalRegistry registry_;
  std::vector<SignalSpec> specs_;
};

TEST(Simulation, Rk4AndDormandPrinceOnAnOscillator) {
  const double w = 2.0;
  const Oscillator osc(w);
  SimulationOptions o;
  o.t1 = 5.0;
  o.step = 1e-3;
  o.log_interval = 0.05;
  const SimulationResult rk = Simulate(osc, Eigen::Vector2d(1, 0), o);
  ASSERT_EQ(rk.time.size(), 101u);
  for (size_t k = 0; k < rk.time.size(); ++k) EXPECT_NEAR(rk.signals(k, 0), std::cos(w * rk.time[k]), 1e-11);
  o.method = SimulationOptions::Method::kDormandPrince;
  o.rel_tol = 1e-10;
  o.abs_tol = 1e-10;
  o.max_step = 1.0;
  const SimulationResult dp = Simulate(osc, Eigen::Vector2d(1, 0), o);
  for (size_t k = 0; k < dp.time.size(); ++k) EXPECT_NEAR(dp.signals(k, 0), std::cos(w * dp.time[k]), 1e-8);
  EXPECT_LT(dp.evaluations, rk.evaluations / 4);  // adaptive steps are longer
  EXPECT_NEAR(dp.time.back(), 5.0, 1e-12);
}

// The adaptive integrator on the flexible lift-off case, with its default
// tolerances, against the 1 ms RK4 reference over the first 8 s (the TVC
// loop, the rod modes and six bending modes all active): attitude within
// 1e-6 rad and stroke within 1e-7 m (a campaign asks for 1e-4 rad
// and 1e-5 m), with fewer than half of RK4's evaluations.
TEST(Simulation, DormandPrinceFliesTheFlexibleLiftOffAsTheRk4Reference) {
  const LaunchVehiclePlant plant(LoadCase(std::string(LVLIN_SOURCE_DIR) + "/cases/liftoff.toml"));
  SimulationOptions o;
  o.t1 = 8.0;
  o.log_interval = 0.1;
  o.log_signals = {"body.pitch", "body.yaw", "imu.att.pitch", "piston1.pos", "piston2.pos"};
  const SimulationResult rk = Simulate(plant, plant.InitialState(), o);
  o.method = SimulationOptions::Method::kDormandPrince;
  const SimulationResult dp = Simulate(plant, plant.InitialState(), o);
  ASSERT_EQ(dp.time.size(), rk.time.size());
  double attitude = 0.0, stroke = 0.0;
  for (Eigen::Index k = 0; k < rk.signals.rows(); ++k) {
    for (int c : {0, 1, 2}) attitude = std::max(attitude, std::abs(dp.signals(k, c) - rk.signals(k, c)));
    for (int c : {3, 4}) stroke = std::max(stroke, std::abs(dp.signals(k, c) - rk.signals(k, c)));
  }
  EXPECT_LT(attitude, 1e-6);
  EXPECT_LT(stroke, 1e-7);
  EXPECT_GT(rk.signals.col(3).cwiseAbs().maxCoeff(), 1e-4);  // the pistons do move
  EXPECT_LT(dp.evaluations, rk.evaluations / 2);
}

// Logging costs no evaluation of its own: RK4 starts each step from the
// log's derivative (4 evaluations a step, plus the first log), and a
// Dormand-Prince step that lands on a log time lends its last stage's
// signals to the log row (1 + 6 evaluations per attempted step). The
// logged signals are those of the logged state: exactly for a system
// without a projection, to round-off for the launcher (quaternion).
TEST(Simulation, LoggedSignalsAreTheLoggedStatesAndCostNoEvaluation) {
  const Oscillator osc(2.0);
  SimulationOptions o;
  o.t1 = 1.0;
  o.step = 1e-3;
  o.log_interval = 0.05;
  const SimulationResult rk = Simulate(osc, Eigen::Vector2d(1, 0), o);
  EXPECT_EQ(rk.evaluations, 4 * rk.steps + 1);
  for (Eigen::Index k = 0; k < rk.signals.rows(); ++k) EXPECT_EQ(rk.signals(k, 0), rk.states(k, 0)) << k;
  o.method = SimulationOptions::Method::kDormandPrince;
  o.max_step = 0.01;  // every log time ends a step
  const SimulationResult dp = Simulate(osc, Eigen::Vector2d(1, 0), o);
  EXPECT_EQ(dp.evaluations, 1 + 6 * (dp.steps + dp.rejected_steps));
  for (Eigen::Index k = 0; k < dp.signals.rows(); ++k) EXPECT_EQ(dp.signals(k, 0), dp.states(k, 0)) << k;

  const LaunchVehiclePlant plant(LoadCase(std::string(LVLIN_SOURCE_DIR) + "/cases/liftoff.toml"));
  o.t1 = 0.5;
  o.log_interval = 0.05;
  o.log_signals = {"body.pitch", "gnc.pitch_error", "piston1.pos", "nozzle.hinge_torque.x",
                   plant.slice_aerodynamics().slices()[3].name + ".alpha_local"};
  for (const auto method : {SimulationOptions::Method::kRk4, SimulationOptions::Method::kDormandPrince}) {
    o.method = method;
    const SimulationResult run = Simulate(plant, plant.InitialState(), o);
    ASSERT_EQ(run.signals.rows(), 11);
    for (Eigen::Index k = 0; k < run.signals.rows(); ++k) {
      SignalValues values;
      Eigen::VectorXd xdot;
      plant.Evaluate(run.time[static_cast<std::size_t>(k)], run.states.row(k).transpose(), nullptr, &values, &xdot);
      for (Eigen::Index j = 0; j < run.signals.cols(); ++j) {
        const double want = values.computed(run.signal_ids[static_cast<std::size_t>(j)]);
        EXPECT_NEAR(run.signals(k, j), want, 1e-12 * std::max(1.0, std::abs(want)))
            << run.signal_names[static_cast<std::size_t>(j)] << " at " << run.time[static_cast<std::size_t>(k)];
      }
    }
  }
}

TEST(Simulation, VerticalLiftOffWithTheGncClosed) {
  // Symmetric vehicle, calm air, vertical programme for 5 s: the vehicle
  // climbs straight up, the quaternion stays normalised and the altitude
  // follows the integral of (T(t) - m(t) g)/m(t).
  const LaunchVehiclePlant plant(testing::TestVehicle());
  SimulationOptions o;
  o.t1 = 3.0;
  o.step = 1e-3;
  o.log_interval = 0.1;
  o.log_signals = {"body.altitude", "body.pitch", "body.yaw", "nozzle.yaw", "piston1.force"};
  const SimulationResult r = Simulate(plant, plant.InitialState(), o);
  const Eigen::Vector4d q = r.final_state.segment<4>(plant.attitude().x);
  EXPECT_NEAR(q.norm(), 1.0, 1e-14);
  EXPECT_LT(r.series("body.pitch").cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(r.series("body.yaw").cwiseAbs().maxCoeff(), 1e-12);
  // Reference: trapezoidal double integration of the thrust-only acceleration.
  const VehicleCase& c = plant.vehicle();
  double h = 12.0, v = 0.0;
  const double dt = 1e-4;
  for (double t = 0; t < 3.0 - 1e-12; t += dt) {
    auto acc = [&](double tt, double hh) {
      const double g = c.earth.mu / std::pow(c.earth.radius + hh, 2);
      return c.thrust.thrust(tt) / c.mass.mass(tt) - g;  // drag: < 1e-3 of this at 20 m/s
    };
    const double a0 = acc(t, h), a1 = acc(t + dt, h + v * dt);
    h += v * dt + (2 * a0 + a1) / 6 * dt * dt;
    v += 0.5 * (a0 + a1) * dt;
  }
  // CG station moves by (17 - 12) / 107 m/s; the altitude is the CG's.
  const double cg_shift = 5.0 / 107.0 * 3.0;
  EXPECT_NEAR(r.series("body.altitude")(r.time.size() - 1), h + cg_shift, 0.02);
}

TEST(Simulation, LinearModelMatchesTheNonlinearPlantForASmallPistonStep) {
  // GNC opened at gnc.piston_cmd; a 1 mm step on piston1.cmd at t = 0. The
  // nonlinear response minus the unperturbed run, against the linear model
  // (x' = A x + B u, exact discretisation) over 2 s: within 1 % of each
  // output's peak. Mass properties and thrust are held at their lift-off
  // values, so the frozen-time model is exact in time and the comparison
  // measures the linearisation (with the tables' 3 % thrust rise over 2 s
  // the body rate differs by about 2.5 %, the frozen-time error).
  VehicleCase c = testing::TestVehicle();
  c.thrust.thrust = Table1D::Constant(2.2e6);
  c.mass.mass = Table1D::Constant(137000);
  c.mass.cg_station = Table1D::Constant(12.0);
  Eigen::MatrixXd inertia(1, 6);
  inertia << 1.6e5, 8.0e6, 8.0e6, 0, 0, 0;
  c.mass.inertia = TableVec({0.0}, inertia);
  const LaunchVehiclePlant plant(c);
  const Eigen::VectorXd x0 = plant.InitialState();
  const std::vector<std::string> outputs = {"nozzle.yaw", "piston1.pos", "piston1.force", "body.rate.r",
                                            "nozzle.hinge_torque.z"};
  LinearizationRequest req;
  req.inputs = {"piston1.cmd"};
  req.outputs = outputs;
  req.openings = {"gnc.piston_cmd"};
  const LinearModel lin = Linearize(plant, 0.0, x0, req);

  const double step = 1e-3;
  SignalInjection base = SignalInjection::None(plant.signals());
  for (int id : plant.signals().Resolve("gnc.piston_cmd")) base.opened[id] = 1;
  SignalInjection pert = base;
  pert.delta(plant.signal("piston1.cmd")) = step;
  SimulationOptions o;
  o.t1 = 2.0;
  o.step = 2e-4;
  o.log_interval = 0.01;
  o.log_signals = outputs;
  o.injection = &base;
  const SimulationResult r0 = Simulate(plant, x0, o);
  o.injection = &pert;
  const SimulationResult r1 = Simulate(plant, x0, o);

  // Linear response by the exact discretisation of the logged interval.
  const int n = lin.num_states();
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + 1, n + 1);
  aug.topLeftCorner(n, n) = lin.A * o.log_interval;
  aug.topRightCorner(n, 1) = lin.B.col(0) * o.log_interval;
  const Eigen::MatrixXd phi = aug.exp();
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd y_lin(r0.time.size(), outputs.size());
  for (size_t k = 0; k < r0.time.size(); ++k) {
    y_lin.row(k) = (lin.C * dx + lin.D.col(0) * step).transpose();
    dx = phi.topLeftCorner(n, n) * dx + phi.topRightCorner(n, 1) * step;
  }
  for (size_t j = 0; j < outputs.size(); ++j) {
    const Eigen::VectorXd y_nl = r1.series(outputs[j]) - r0.series(outputs[j]);
    const double peak = y_nl.cwiseAbs().maxCoeff();
    const double err = (y_nl - y_lin.col(j)).cwiseAbs().maxCoeff();
    RecordProperty(outputs[j] + "_relative_error", std::to_string(err / peak));
    EXPECT_LT(err, 0.01 * peak) << outputs[j] << ": peak " << peak << ", max error " << err;
  }
}

// The TVC small loop holds the commanded stroke against the flexseal spring
// (integral action, TvcLoopParams): the nonlinear plant at lift-off, GNC
// opened at gnc.piston_cmd, piston 1 commanded 10 mm (about 0.42 deg of
// nozzle yaw) from t = 0. The stroke follows the step response of the
// 6.4 Hz, damping 0.7 second order (85 % at 60 ms, 95 % at 72 ms: the
// reference loop's 72 ms step) to 2 % of the command over the first 0.3 s,
// and after 2 s (11 time constants of the integral's 5.45 1/s pole) it is
// within 1 % of the command. The same poles without the integral
// (DesignTvcLoop(..., false)) follow the same response scaled by its static
// gain and settle 19 % short, k_L / (M w^2).
TEST(Simulation, TvcLoopHoldsTheCommandedStroke) {
  for (const bool integral : {true, false}) {
    VehicleCase c = testing::TestVehicle();
    const double arm = 1.35, m_l = 1400.0 / (arm * arm);
    const double k_l = c.nozzle.stiffness_yaw / (arm * arm), c_l = c.nozzle.damping_yaw / (arm * arm);
    const double mass = MotorEquivalentMass(c.pistons[0].motor) + m_l;
    const double w = 2 * std::numbers::pi * 6.4;
    for (PistonParams& p : c.pistons) {
      const TvcLoopParams design = DesignTvcLoop(w, 0.7, mass, k_l, c_l, integral);
      p.loop.position_gain = design.position_gain;
      p.loop.rate_gain = design.rate_gain;
      p.loop.integral_gain = design.integral_gain;
    }
    ASSERT_EQ(c.pistons[0].loop.integral_gain > 0, integral);
    const LaunchVehiclePlant plant(c);
    SignalInjection inj = SignalInjection::None(plant.signals());
    for (int id : plant.signals().Resolve("gnc.piston_cmd")) inj.opened[id] = 1;
    const double cmd = 0.010;
    inj.opened_value(plant.signal("piston1.cmd")) = cmd;
    SimulationOptions o;
    o.t1 = 2.0;
    o.step = 2e-4;
    o.log_interval = 0.01;
    o.log_signals = {"piston1.pos"};
    o.injection = &inj;
    const Eigen::VectorXd pos = Simulate(plant, plant.InitialState(), o).series("piston1.pos");
    const double error = (cmd - pos(pos.size() - 1)) / cmd;
    RecordProperty(integral ? "static_error_pi" : "static_error_p", std::to_string(error));
    const double gain = integral ? 1.0 : 1.0 - k_l / (mass * w * w);
    const double zeta = 0.7, wd = w * std::sqrt(1 - zeta * zeta);
    for (int k = 0; k <= 30; ++k) {
      const double t = 0.01 * k;
      const double y = 1 - std::exp(-zeta * w * t) * (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
      EXPECT_NEAR(pos(k), gain * y * cmd, 0.02 * cmd) << (integral ? "PI" : "P") << " at t = " << t << " s";
    }
    if (integral) {
      EXPECT_LT(std::abs(error), 0.01);
    } else {
      EXPECT_NEAR(error, k_l / (mass * w * w), 0.01);
    }
  }
}

TEST(Simulation, CsvHasAHeaderAndOneRowPerSample) {
  const Oscillator osc(1.0);
  SimulationOptions o;
  o.t1 = 0.1;
  o.log_interval = 0.05;
  const SimulationResult r = Simulate(osc, Eigen::Vector2d(1, 0), o);
  const std::filesystem::path dir = testing::TestScratchRoot();
  const std::filesystem::path file = dir / "simulation_csv_test.csv";
  WriteSimulationCsv(r, file);
  std::ifstream in(file);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "time_s,osc.x[m]");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 3);
}

using testing::InputErrorOf;

TEST(Simulation, OptionsAreCheckedByNameAndTheWorkIsBoundedUpFront) {
  const Oscillator osc(1.0);
  auto check = [](double t0, double t1, double step, SimulationOptions::Method method =
                                                          SimulationOptions::Method::kRk4) {
    SimulationOptions o;
    o.t0 = t0;
    o.t1 = t1;
    o.step = step;
    o.method = method;
    return InputErrorOf([&] { CheckSimulationOptions(o, "--t0", "--t1", "--step"); });
  };
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  EXPECT_EQ(check(0, 20, 1e-3), "no InputError");
  EXPECT_EQ(check(nan, 20, 1e-3), "--t0: must be a finite number, got nan");
  EXPECT_EQ(check(0, inf, 1e-3), "--t1: must be a finite number, got inf");
  EXPECT_EQ(check(0, -inf, 1e-3), "--t1: must be a finite number, got -inf");
  EXPECT_EQ(check(5, 3, 1e-3), "--t1: must exceed --t0 (5 s), got 3 s");
  EXPECT_EQ(check(0, 1, 0), "--step: must be a finite positive number, got 0");
  EXPECT_EQ(check(0, 1, nan), "--step: must be a finite positive number, got nan");
  EXPECT_EQ(check(0, 1, inf), "--step: must be a finite positive number, got inf");
  // 1e7 rows (1e5 s at the default 0.01 s) and 1e8 steps are the limits.
  EXPECT_EQ(check(0, 1e12, 1e-3),
            "--t1: a run from 0 s to 1e+12 s logs 1e+14 rows (one every 0.01 s), more than the limit of 10000000");
  EXPECT_EQ(check(0, 20, 1e-12),
            "--step: a run from 0 s to 20 s in steps of 1e-12 s takes 2e+13 integration steps, more than the "
            "limit of 100000000");
  EXPECT_EQ(check(0, 99999.99, 1e-3), "no InputError");
  EXPECT_EQ(check(0, 100000.55, 1e-3),
            "--t1: a run from 0 s to 100000.55 s logs 10000056 rows (one every 0.01 s), more than the limit of "
            "10000000");
  EXPECT_EQ(check(0, 1000, 1e-5), "no InputError");  // exactly 1e8 steps
  EXPECT_EQ(check(0, 1000, 0.99e-5),
            "--step: a run from 0 s to 1000 s in steps of 9.9e-06 s takes 101100000 integration steps, more than "
            "the limit of 100000000");
  // Dormand-Prince: its step is only the first one; it never exceeds max_step.
  EXPECT_EQ(check(0, 20, 1e-12, SimulationOptions::Method::kDormandPrince), "no InputError");
  // A step the flight time cannot resolve (it would never advance).
  EXPECT_EQ(check(1e7, 1e7 + 0.02, 9e-10),
            "--step: 9e-10 s is below the resolution of the flight time at 10000000.02 s");
  // Simulate checks the same, under the option fields' names, before allocating.
  SimulationOptions o;
  o.t1 = std::numeric_limits<double>::infinity();
  EXPECT_EQ(InputErrorOf([&] { Simulate(osc, Eigen::Vector2d(1, 0), o); }), "t1: must be a finite number, got inf");
  o.t1 = 1e12;
  EXPECT_EQ(InputErrorOf([&] { Simulate(osc, Eigen::Vector2d(1, 0), o); }),
            "t1: a run from 0 s to 1e+12 s logs 1e+14 rows (one every 0.01 s), more than the limit of 10000000");
}

TEST(SimulateCommand, WritesSignalsAndFailsCleanlyOnBadInput) {
  const std::filesystem::path dir = testing::ScratchDir("simulate_cmd");
  const std::string exe = LVLIN_EXE;
  const std::string c = std::string(LVLIN_SOURCE_DIR) + "/cases/liftoff.toml";
  const std::string ok = exe + " simulate " + c + " --out " + (dir / "ok").string() + " --t1 0.3 >/dev/null 2>&1";
  ASSERT_EQ(std::system(ok.c_str()), 0);
  std::ifstream csv(dir / "ok" / "signals.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("time_s,body.pitch[rad],", 0), 0u) << header;
  const std::string bad =
      exe + " simulate " + c + " --out " + (dir / "bad").string() + " --method euler >/dev/null 2>&1";
  const int status = std::system(bad.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
}

}  // namespace
}  // namespace lvlin
