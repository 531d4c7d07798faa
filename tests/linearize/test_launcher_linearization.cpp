// The linear model of the launcher plant (models/launch_vehicle_plant.h)
// against closed forms and against the nonlinear model: trim residuals,
// Jacobian against Ridders, rigid limit, tail-wags-dog zero, symmetric
// decoupling, and a small piston-command step, linear against nonlinear.
// The plant's own tests check its equations; these check the linear model
// Linearize() builds from them.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "app/case_file.h"
#include "app/run_case.h"
#include "linearize/linearize.h"
#include "linearize/trim.h"
#include "models/case_loader.h"
#include "models/launch_vehicle_plant.h"
#include "tests/utilities/test_vehicle.h"
#include "tests/linearize/small_signal_step.h"

namespace lvlin {
namespace {

using cd = std::complex<double>;

// G(s) = C (sI - A)^-1 B + D for one pair (indices).
cd Transfer(const LinearModel& m, int out, int in, cd s) {
  const int n = m.num_states();
  const Eigen::MatrixXcd sI_A = s * Eigen::MatrixXcd::Identity(n, n) - m.A.cast<cd>();
  const Eigen::VectorXcd x = sI_A.partialPivLu().solve(m.B.col(in).cast<cd>().eval());
  return (m.C.row(out).cast<cd>() * x)(0) + m.D(out, in);
}

LinearizationRequest GncOpen(std::vector<std::string> inputs, std::vector<std::string> outputs) {
  LinearizationRequest r;
  r.inputs = std::move(inputs);
  r.outputs = std::move(outputs);
  r.openings = {"gnc.piston_cmd"};
  return r;
}

TEST(LauncherLinearization, LiftoffCaseTrimsBelow1e9AndReportsTheAcceleration) {
  const CaseFile c = LoadCaseFile(std::string(LVLIN_SOURCE_DIR) + "/cases/liftoff.toml");
  const LaunchVehiclePlant plant(c.vehicle);
  const TrimResult r = Trim(plant, c.analysis.flight_time, plant.InitialState(), LauncherTrimProblem(plant));
  // Every trimmed residual below the trim tolerance (so their norm below
  // 1e-9 sqrt(count): the flexible case has some 40 of them).
  int trimmed = 0;
  for (const TrimResidual& res : r.residuals)
    if (res.trimmed) {
      EXPECT_LT(std::abs(res.scaled), 1e-9) << res.name;
      ++trimmed;
    }
  EXPECT_LT(r.trimmed_residual_norm, 1e-9 * std::sqrt(trimmed));
  // Lift-off: thrust exceeds weight, the vertical acceleration is the
  // untrimmed residual (vel.x is up).
  const TrimResidual& up = r.residuals[plant.velocity().dx];
  EXPECT_EQ(up.name, "body.vel.x");
  EXPECT_FALSE(up.trimmed);
  EXPECT_GT(up.value, 1.0);
  EXPECT_LT(up.value, 15.0);
  RecordProperty("trim_iterations", r.iterations);
  RecordProperty("trim_evaluations", std::to_string(r.evaluations));
}

// In flight (250 m/s at 5 km, 20 s), where the model is smooth: at rest in
// calm air the aerodynamic force |V| (v, w) is only C1 at zero airspeed, and
// an extrapolation such as Ridders' (which assumes an even expansion in h)
// does not apply there.
TEST(LauncherLinearization, CentralDifferencesAgreeWithRiddersTo1e6) {
  VehicleCase c = testing::TestVehicle();
  c.initial.position = {5000, 0, 0};
  c.initial.velocity = {250, 0, 0};
  c.gnc.pitch_programme = Table1D::Constant(0);
  const LaunchVehiclePlant plant(c);
  const TrimResult tr = Trim(plant, 20.0, plant.InitialState(), LauncherTrimProblem(plant));
  const SignalRegistry& reg = plant.signals();
  std::vector<int> in = reg.Resolve("gnc.piston_cmd");
  in.push_back(*reg.Find("wind.disturbance.y"));
  std::vector<int> out = {*reg.Find("nozzle.yaw"), *reg.Find("piston2.force"),
                          *reg.Find("nozzle.hinge_torque.y"), *reg.Find("aero.alpha")};
  const TangentSpaceModel m(plant, tr.point, in, out, reg.Resolve("gnc.piston_cmd"));
  const TangentJacobians J = CentralDifferenceJacobians(m);
  const TangentJacobians R = RiddersJacobians(m);
  // Row by row, each row scaled by its largest entry (entries span N, m, rad).
  auto check = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const char* what) {
    double worst = 0;
    std::string where;
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      const double size = b.row(i).cwiseAbs().maxCoeff();
      if (size == 0) {
        EXPECT_LT(a.row(i).cwiseAbs().maxCoeff(), 1e-12) << what << " row " << i;
        continue;
      }
      Eigen::Index j;
      const double e = (a.row(i) - b.row(i)).cwiseAbs().maxCoeff(&j) / size;
      if (e > worst) {
        worst = e;
        where = "row " + std::to_string(i) + " col " + std::to_string(j) + ": " +
                std::to_string(a(i, j)) + " vs " + std::to_string(b(i, j));
      }
    }
    EXPECT_LT(worst, 1e-6) << what << " " << where;
    return worst;
  };
  // A in scaled coordinates (S^-1 A S), so rows mix comparable sizes.
  const Eigen::VectorXd s = m.tangent_scale();
  const Eigen::MatrixXd As = s.cwiseInverse().asDiagonal() * J.A * s.asDiagonal();
  const Eigen::MatrixXd Ar = s.cwiseInverse().asDiagonal() * R.A * s.asDiagonal();
  const double wa = check(As, Ar, "A");
  check(J.B, R.B, "B");
  check(J.C, R.C, "C");
  RecordProperty("worst_relative_A", std::to_string(wa));
  EXPECT_EQ(J.evaluations, 2 * (plant.num_tangent() + 3));
}

// Massless nozzle, no aerodynamics, no pivot stiffness, no gravity: body
// pitch over nozzle pitch (their responses to the same piston command) is
// -T l_c / (J s^2), l_c pivot to CG.
TEST(LauncherLinearization, RigidLimitPitchOverNozzleAngle) {
  VehicleCase c = testing::TestVehicle();
  c.aero.enabled = false;
  c.earth.gravity = false;
  c.nozzle.mass = 0;
  c.nozzle.cg_offset = 0;
  c.nozzle.inertia_cg = Eigen::Matrix3d::Identity() * 1e-3;
  c.nozzle.stiffness_pitch = c.nozzle.stiffness_yaw = 0;
  c.nozzle.damping_pitch = c.nozzle.damping_yaw = 0;
  const LaunchVehiclePlant plant(c);
  const TrimResult tr = Trim(plant, 0.0, plant.InitialState(), LauncherTrimProblem(plant));
  const TaylorApproximation ta = FirstOrderTaylorApproximation(
      plant, tr.point, GncOpen({"piston2.cmd"}, {"body.pitch", "nozzle.pitch", "thrust.force"}));
  const LinearModel& m = ta.model;
  const double thrust = ta.y0[2];
  const double l_c = c.mass.cg_station(0.0) - c.nozzle.pivot_station;
  const double J = c.mass.inertia(0.0)[1];
  for (double w : {0.3, 1.0, 3.0, 10.0}) {
    const cd s(0, w);
    const cd ratio = Transfer(m, 0, 0, s) / Transfer(m, 1, 0, s);
    const cd want = -thrust * l_c / (J * s * s);
    EXPECT_LT(std::abs(ratio - want) / std::abs(want), 1e-4) << "omega " << w << ": " << ratio << " vs " << want;
  }
}

// With nozzle mass and inertia and no aerodynamics, body pitch over nozzle
// pitch has its zero at omega_twd = sqrt(T l_c / (J_n + m_n l_n l_c))
// (docs/references.md, moment form; J_n about the pivot).
TEST(LauncherLinearization, TailWagsDogZeroOfPitchOverNozzleAngle) {
  VehicleCase c = testing::TestVehicle();
  c.aero.enabled = false;
  const LaunchVehiclePlant plant(c);
  const TrimResult tr = Trim(plant, 0.0, plant.InitialState(), LauncherTrimProblem(plant));
  const TaylorApproximation ta = FirstOrderTaylorApproximation(
      plant, tr.point, GncOpen({"piston2.cmd"}, {"body.pitch", "nozzle.pitch", "thrust.force"}));
  const LinearModel& m = ta.model;
  const double T = ta.y0[2];
  const double l_c = c.mass.cg_station(0.0) - c.nozzle.pivot_station;
  const double m_n = c.nozzle.mass, l_n = c.nozzle.cg_offset;
  const double J_n = c.nozzle.inertia_cg(1, 1) + m_n * l_n * l_n;
  const double w_twd = std::sqrt(T * l_c / (J_n + m_n * l_n * l_c));
  // The ratio is (nearly) real on the imaginary axis and changes sign at the zero.
  auto ratio = [&](double w) { return (Transfer(m, 0, 0, cd(0, w)) / Transfer(m, 1, 0, cd(0, w))).real(); };
  double lo = 0.2 * w_twd, hi = 5.0 * w_twd;
  ASSERT_LT(ratio(lo) * ratio(hi), 0.0);
  for (int k = 0; k < 80; ++k) {
    const double mid = std::sqrt(lo * hi);
    (ratio(lo) * ratio(mid) <= 0 ? hi : lo) = mid;
  }
  const double w_zero = std::sqrt(lo * hi);
  RecordProperty("omega_twd_linear", std::to_string(w_zero));
  RecordProperty("omega_twd_closed_form", std::to_string(w_twd));
  EXPECT_NEAR(w_zero, w_twd, 0.01 * w_twd);
}

// Symmetric vehicle at speed, GNC open: pitch inputs reach no yaw output and
// the pitch-yaw blocks of A vanish to round-off.
TEST(LauncherLinearization, SymmetricVehicleDecouplesPitchAndYaw) {
  VehicleCase c = testing::TestVehicle();
  c.initial.velocity = {60, 0, 0};
  c.initial.position = {1500, 0, 0};
  const LaunchVehiclePlant plant(c);
  const TrimResult tr = Trim(plant, 3.0, plant.InitialState(), LauncherTrimProblem(plant));
  const LinearModel m = Linearize(
      plant, tr.point,
      GncOpen({"piston1.cmd", "piston2.cmd"}, {"nozzle.pitch", "nozzle.yaw", "body.pitch", "body.yaw"}));
  // piston2 steers pitch, piston1 yaw (tests/utilities/test_vehicle.h).
  for (double w : {0.5, 5.0, 50.0}) {
    const cd s(0, w);
    const double direct_p = std::abs(Transfer(m, 0, 1, s)), cross_p = std::abs(Transfer(m, 1, 1, s));
    const double direct_y = std::abs(Transfer(m, 1, 0, s)), cross_y = std::abs(Transfer(m, 0, 0, s));
    EXPECT_LT(cross_p, 1e-9 * direct_p) << w;
    EXPECT_LT(cross_y, 1e-9 * direct_y) << w;
    EXPECT_LT(std::abs(Transfer(m, 3, 1, s)), 1e-9 * std::abs(Transfer(m, 2, 1, s))) << w;
    EXPECT_NEAR(direct_p, direct_y, 1e-6 * direct_p) << w;  // mirror images
  }
}

// Rigid vehicle in vertical flight with aerodynamics, the nozzle (nearly
// massless) held by its TVC loop, GNC open: the unstable real pole of the
// linear model is the positive root of the classical pitch + drift
// characteristic polynomial (docs/references.md, G7 Eqs. 2-4):
//     (s^2 - mu_a)(s + N_a/(m V)) + (mu_a/V)(T - D + N_a)/m = 0,
//     mu_a = N_a l_a / J,  N_a = q S CN_alpha,  l_a = x_cp - x_cg,
// and tends to sqrt(mu_a) when the drift coupling vanishes (mass x 1000).
struct AeroPole {
  double linear, cubic, sqrt_mu;
};
AeroPole AeroDivergence(double mass_factor) {
  VehicleCase c = testing::TestVehicle();
  const double t = 20.0;
  c.nozzle.mass = 0;
  c.nozzle.cg_offset = 0;
  c.nozzle.inertia_cg = Eigen::Matrix3d::Identity() * 1e-3;
  c.gnc.pitch_programme = Table1D::Constant(0);
  c.initial.position = {5000, 0, 0};
  c.initial.velocity = {250, 0, 0};
  const double m = c.mass.mass(t) * mass_factor;
  c.mass.mass = Table1D::Constant(m);
  const LaunchVehiclePlant plant(c);
  const TrimResult tr = Trim(plant, t, plant.InitialState(), LauncherTrimProblem(plant));
  const TaylorApproximation ta = FirstOrderTaylorApproximation(
      plant, tr.point, GncOpen({"piston2.cmd"}, {"aero.mach", "aero.dynamic_pressure", "thrust.force"}));
  const double mach = ta.y0[0], q = ta.y0[1], T = ta.y0[2];
  const double V = 250.0;
  const double Na = q * c.aero.reference_area * c.aero.cn_alpha(mach);
  const double D = q * c.aero.reference_area * c.aero.ca(mach);
  const double la = c.aero.cp_station(mach) - c.mass.cg_station(t);
  const double J = c.mass.inertia(t)[1];
  const double mu = Na * la / J;
  // Positive real root of s^3 + a s^2 - mu s + (-mu a + k) with a = N_a/(m V),
  // k = (mu/V)(T - D + N_a)/m, by bisection on [0, 2 sqrt(mu)].
  const double a = Na / (m * V), k = (mu / V) * (T - D + Na) / m;
  auto p = [&](double s) { return (s * s - mu) * (s + a) + k; };
  double lo = 0.0, hi = 2.0 * std::sqrt(mu);
  if (p(lo) * p(hi) > 0) lo = 0.5 * std::sqrt(mu);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (p(lo) * p(mid) <= 0 ? hi : lo) = mid;
  }
  const Eigen::VectorXcd ev = ta.model.A.eigenvalues();
  double best = 0;
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    if (std::abs(ev[i].imag()) < 1e-9 && ev[i].real() > best) best = ev[i].real();
  return {best, 0.5 * (lo + hi), std::sqrt(mu)};
}

TEST(LauncherLinearization, AerodynamicDivergencePoleMatchesPitchDriftPolynomial) {
  const AeroPole p = AeroDivergence(1.0);
  RecordProperty("pole_linear", std::to_string(p.linear));
  RecordProperty("pole_cubic", std::to_string(p.cubic));
  RecordProperty("sqrt_mu_alpha", std::to_string(p.sqrt_mu));
  ASSERT_GT(p.cubic, 0.0);
  EXPECT_NEAR(p.linear, p.cubic, 0.01 * p.cubic);
  const AeroPole heavy = AeroDivergence(1000.0);
  EXPECT_NEAR(heavy.linear, heavy.sqrt_mu, 0.01 * heavy.sqrt_mu);
  EXPECT_NEAR(heavy.linear, heavy.cubic, 0.01 * heavy.cubic);
}

// A 1e-4 m step on piston1.cmd, GNC open, frozen time: the linear model's
// output deviations match the nonlinear simulation's (step minus nominal)
// within 1% of their peak over 2 s. RK4 on both, same step.
TEST(LauncherLinearization, LinearMatchesNonlinearForASmallPistonStep) {
  const VehicleCase c = testing::TestVehicle();
  const LaunchVehiclePlant plant(c);
  const TrimResult tr = Trim(plant, 0.0, plant.InitialState(), LauncherTrimProblem(plant));
  const std::vector<std::string> outs = {"nozzle.yaw", "body.yaw", "piston1.force", "piston1.pos"};
  const LinearModel m = Linearize(plant, tr.point, GncOpen({"piston1.cmd"}, outs));
  testing::ExpectLinearMatchesNonlinear(
      testing::CompareSmallStep(plant, tr.point, m, "piston1.cmd", outs, "gnc.piston_cmd", 1e-4, 2.5e-4, 8000),
      0.01);
}

}  // namespace
}  // namespace lvlin
