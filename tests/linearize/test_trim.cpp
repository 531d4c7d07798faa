// Trim by Levenberg-Marquardt on a planar TVC toy with a closed-form trim.
#include <gtest/gtest.h>

#include <cmath>

#include "lib/errors.h"
#include "linearize/linearize.h"
#include "linearize/trim.h"
#include "tests/linearize/toy_systems.h"
#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

using testing::PitchTvcToy;

TEST(Trim, BalancesMomentWithNozzleAndReportsAcceleration) {
  const PitchTvcToy sys;
  TrimProblem p;
  p.free_states = {"body.pitch", "body.rate.q", "nozzle.pitch"};
  p.residuals = {"body.pitch", "body.rate.q", "nozzle.pitch"};
  const Eigen::Vector4d x0(0.0, 0.0, 0.0, 30.0);
  const TrimResult r = Trim(sys, 5.0, x0, p);
  // Closed form: sin(delta) = M_d / (T l), q = 0, theta = -delta / k_theta.
  const double delta = std::asin(sys.Md / (sys.T * sys.l));
  EXPECT_NEAR(r.point.x[2], delta, 1e-12);
  EXPECT_NEAR(r.point.x[1], 0.0, 1e-11);  // residual theta' = q below 1e-9 * 1e-2
  EXPECT_NEAR(r.point.x[0], -delta / sys.ktheta, 1e-12);
  EXPECT_EQ(r.point.x[3], 30.0);  // not free: untouched
  EXPECT_LT(r.trimmed_residual_norm, 1e-9);
  EXPECT_EQ(r.point.trim_residual_norm, r.trimmed_residual_norm);
  EXPECT_LE(r.iterations, 8);
  EXPECT_GT(r.evaluations, 0);
  ASSERT_EQ(r.residuals.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(r.residuals[i].trimmed);
    EXPECT_LT(std::abs(r.residuals[i].scaled), 1e-9) << r.residuals[i].name;
  }
  // The translational acceleration is not an equilibrium: reported honestly.
  EXPECT_FALSE(r.residuals[3].trimmed);
  EXPECT_EQ(r.residuals[3].name, "body.speed");
  EXPECT_EQ(r.residuals[3].unit, "m/s/s");
  EXPECT_NEAR(r.residuals[3].value, sys.T * std::cos(delta) / sys.m - sys.g, 1e-9);
  EXPECT_NEAR(r.untrimmed_residual_norm, std::abs(r.residuals[3].value), 1e-9);
  ASSERT_EQ(r.variables.size(), 3u);
  EXPECT_EQ(r.variables[2].name, "nozzle.pitch");
  EXPECT_NEAR(r.variables[2].final, delta, 1e-12);

  // The affine offset of the Taylor model is that acceleration.
  LinearizationRequest req;
  req.inputs = {"gnc.cmd"};
  req.outputs = {"nozzle.angle"};
  req.openings = {"gnc.cmd"};
  const TaylorApproximation ta = FirstOrderTaylorApproximation(sys, r.point, req);
  EXPECT_NEAR(ta.f0[3], r.residuals[3].value, 1e-12);
  EXPECT_LT(ta.f0.head<3>().cwiseQuotient(Eigen::Vector3d(1e-2, 1e-2, 1e-2)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(ta.model.provenance.trim_residual_norm, r.trimmed_residual_norm);
  // Opened GNC: the servo pole -w_a, and the nozzle follows 20/(s+20).
  EXPECT_NEAR(ta.model.A(2, 2), -sys.wa, 1e-8);
  EXPECT_NEAR(ta.model.A(2, 0), 0.0, 1e-8);
  EXPECT_NEAR(ta.model.B(2, 0), sys.wa, 1e-8);
}

TEST(Trim, FreeSignalOffset) {
  const PitchTvcToy sys;
  TrimProblem p;
  p.free_states = {"body.rate.q", "nozzle.pitch"};
  p.free_signals = {"gnc.cmd"};
  p.residuals = {"body.pitch", "body.rate.q", "nozzle.pitch"};
  const Eigen::Vector4d x0(0.01, 0.0, 0.0, 30.0);
  const TrimResult r = Trim(sys, 0.0, x0, p);
  const double delta = std::asin(sys.Md / (sys.T * sys.l));
  EXPECT_EQ(r.point.x[0], 0.01);
  EXPECT_NEAR(r.point.x[2], delta, 1e-12);
  // The used command equals delta; the offset added to -k_theta * theta.
  ASSERT_EQ(r.variables.size(), 3u);
  EXPECT_TRUE(r.variables[2].is_signal);
  EXPECT_NEAR(r.variables[2].final, delta, 1e-12);
  EXPECT_NEAR(r.point.injection.delta[*sys.signals().Find("gnc.cmd")], delta + sys.ktheta * 0.01, 1e-12);
  EXPECT_LT(r.trimmed_residual_norm, 1e-9);
}

TEST(Trim, ImpossibleTrimReturnsItsLastIterateAndSaysWhichResidualsRemain) {
  PitchTvcToy sys;
  sys.Md = 9.0e6;  // more than T l = 8e6 N*m: no nozzle angle balances it
  TrimProblem p;
  p.free_states = {"body.rate.q", "nozzle.pitch", "body.pitch"};
  p.residuals = {"body.rate.q", "nozzle.pitch", "body.pitch"};
  p.where = {"cases/toy.toml", 3, "trim"};
  const Eigen::Vector4d x0(0, 0, 0, 30);
  const TrimResult r = Trim(sys, 0.0, x0, p);
  EXPECT_FALSE(r.converged());
  EXPECT_EQ(r.status, TrimStatus::kIterationLimit);
  EXPECT_EQ(r.iterations, 50);
  EXPECT_EQ(r.diagnosis.substr(0, 33), "trim did not converge (50 iterati") << r.diagnosis;
  EXPECT_NE(r.diagnosis.find("iterations); residuals above 1e-09 1/s (scaled) and above their round-off floor: "
                             "body.pitch = "),
            std::string::npos)
      << r.diagnosis;
  EXPECT_NE(r.diagnosis.find(" body.rate.q = "), std::string::npos) << r.diagnosis;
  EXPECT_NE(r.diagnosis.find(" rad/s/s (scaled "), std::string::npos) << r.diagnosis;
  // The point is the last iterate, and the residuals reported are its own.
  const TangentSpaceModel at(sys, r.point, {}, {}, {});
  ASSERT_EQ(r.residuals.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(at.f0()[i], r.residuals[static_cast<std::size_t>(i)].value) << i;
  EXPECT_EQ(r.point.trim_residual_norm, r.trimmed_residual_norm);
  // The iterate moved from the start: the nozzle turned toward the largest
  // moment it can give (the trim stands nowhere near an equilibrium).
  EXPECT_GT(r.trimmed_residual_norm, 1.0);
  EXPECT_GT(r.point.x[2], 0.5) << r.point.x.transpose();
}

TEST(Trim, NothingFreeIsNoDescent) {
  PitchTvcToy sys;
  TrimProblem p;
  p.residuals = {"body.rate.q"};
  const TrimResult r = Trim(sys, 0.0, Eigen::Vector4d(0, 0, 0, 30), p);
  EXPECT_EQ(r.status, TrimStatus::kNoDescent);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.point.x, Eigen::VectorXd(Eigen::Vector4d(0, 0, 0, 30)));
  EXPECT_EQ(r.diagnosis.substr(0, 36), "trim did not converge (0 iterations)") << r.diagnosis;
}

TEST(Trim, OptionsOutOfRangeAreTheProgramsError) {
  const PitchTvcToy sys;
  TrimProblem p;
  p.free_states = {"nozzle.pitch"};
  p.residuals = {"body.rate.q"};
  TrimOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.tolerance = 0.0;
  EXPECT_EQ(testing::InvalidArgumentOf([&] { Trim(sys, 0.0, Eigen::Vector4d(0, 0, 0, 30), p, o); }),
            "Trim: tolerance must be positive, got 0");
  o = {};
  o.max_lambda = 1e-7;
  EXPECT_EQ(o.Validate(), "max_lambda must exceed 1e-06, got 1e-07");
  o = {};
  o.roundoff_factor = -1.0;  // 0 is allowed: the tolerance alone decides
  EXPECT_EQ(o.Validate(), "roundoff_factor must be >= 0, got -1");
}

TEST(Trim, UnknownStateNameListsCloseOnes) {
  const PitchTvcToy sys;
  TrimProblem p;
  p.free_states = {"nozzle.ptich"};
  p.residuals = {"body.pitch"};
  p.where = {"cases/toy.toml", 9, "trim"};
  EXPECT_EQ(testing::InputErrorOf([&] { Trim(sys, 0.0, Eigen::Vector4d(0, 0, 0, 30), p); }),
            "cases/toy.toml:9: trim.free_states: unknown state 'nozzle.ptich'; closest known: "
            "nozzle.pitch body.pitch body.rate.q");
  p.free_states = {"nozzle.pitch", "nozzle.pitch"};
  EXPECT_EQ(testing::InputErrorOf([&] { Trim(sys, 0.0, Eigen::Vector4d(0, 0, 0, 30), p); }),
            "cases/toy.toml:9: trim.free_states: state 'nozzle.pitch' listed twice");
}

}  // namespace
}  // namespace lvlin
