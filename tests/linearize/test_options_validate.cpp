// The linearisation options validate themselves (lib/option_check.h): the
// defaults pass, a bad field is named with its value (a nested one under its
// prefix), and the functions that take the options refuse them first with
// std::invalid_argument naming the function.

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "linearize/linearize.h"
#include "linearize/numerical_jacobian.h"
#include "linearize/ridders.h"
#include "linearize/sparse_jacobian.h"
#include "tests/linearize/toy_systems.h"
#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

using testing::AffineSystem;
using testing::InvalidArgumentOf;

// dx/dt = -x + u, y = x: one state, one input, one output.
AffineSystem OneStateSystem() {
  return AffineSystem(Eigen::MatrixXd::Constant(1, 1, -1.0), Eigen::MatrixXd::Ones(1, 1),
                      Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1), Eigen::VectorXd::Zero(1),
                      Eigen::VectorXd::Zero(1));
}

OperatingPoint AtZero() {
  OperatingPoint p;
  p.x = Eigen::VectorXd::Zero(1);
  return p;
}

TEST(OptionsValidate, RiddersOptionsNeedAShrinkingStepAndTwoRows) {
  EXPECT_EQ(RiddersOptions{}.Validate(), "");
  RiddersOptions o;
  o.con = 1.0;
  EXPECT_EQ(o.Validate(), "con must exceed 1, got 1");
  o = {};
  o.table_size = 1;
  EXPECT_EQ(o.Validate(), "table_size must be >= 2, got 1");
  o = {};
  o.safe = 0.5;
  EXPECT_EQ(o.Validate(), "safe must exceed 1, got 0.5");
  auto g = [](double h) { return Eigen::VectorXd::Constant(1, 3.0 * h); };
  EXPECT_EQ(InvalidArgumentOf([&] { RiddersDerivative(g, 0.1, o); }), "RiddersDerivative: safe must exceed 1, got 0.5");
  EXPECT_NEAR(RiddersDerivative(g, 0.1).derivative(0), 3.0, 1e-12);
}

TEST(OptionsValidate, NumericalJacobianOptionsNameTheBadScale) {
  EXPECT_EQ(NumericalJacobianOptions{}.Validate(), "");
  NumericalJacobianOptions o;
  o.relative_step = 1e-9;  // below sqrt(eps): round-off would dominate
  EXPECT_EQ(o.Validate(), "relative_step must be in [1.490116119e-08, 1], got 1e-09");
  o = {};
  o.scale_by_unit["m"] = 0.0;
  EXPECT_EQ(o.Validate(), "scale_by_unit[m] must be positive, got 0");
  o = {};
  o.scale_by_signal["piston1.cmd"] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(o.Validate(), "scale_by_signal[piston1.cmd] must be positive, got inf");
  o = {};
  o.ridders.con = 0.9;
  EXPECT_EQ(o.Validate(), "ridders.con must exceed 1, got 0.9");
  o = {};
  o.ridders_initial_step = -0.1;
  EXPECT_EQ(o.Validate(), "ridders_initial_step must be positive, got -0.1");
  const AffineSystem sys = OneStateSystem();
  EXPECT_EQ(InvalidArgumentOf([&] { TangentSpaceModel(sys, AtZero(), {0}, {1}, {}, o); }),
            "TangentSpaceModel: ridders_initial_step must be positive, got -0.1");
  const TangentSpaceModel model(sys, AtZero(), {0}, {1}, {});
  EXPECT_EQ(InvalidArgumentOf([&] { RiddersJacobians(model, o); }),
            "RiddersJacobians: ridders_initial_step must be positive, got -0.1");
}

TEST(OptionsValidate, PatternProbeOptionsNeedAProbePoint) {
  EXPECT_EQ(PatternProbeOptions{}.Validate(), "");
  PatternProbeOptions o;
  o.include_point = false;
  o.random_points = 0;
  EXPECT_EQ(o.Validate(), "no probe point: include_point is false and random_points is 0");
  o = {};
  o.probe_relative_step = 2;
  EXPECT_EQ(o.Validate(), "probe_relative_step must be in (0, 1], got 2");
  o = {};
  o.random_radius = 0;
  const AffineSystem sys = OneStateSystem();
  const TangentSpaceModel model(sys, AtZero(), {0}, {1}, {});
  EXPECT_EQ(InvalidArgumentOf([&] { ProbeJacobianPattern(model, o); }),
            "ProbeJacobianPattern: random_radius must be positive, got 0");
}

TEST(OptionsValidate, LinearizeOptionsNameTheirNestedFields) {
  EXPECT_EQ(LinearizeOptions{}.Validate(), "");
  LinearizeOptions o;
  o.jacobian.default_signal_scale = 0;
  EXPECT_EQ(o.Validate(), "jacobian.default_signal_scale must be positive, got 0");
  o = {};
  o.pattern_probe.random_points = -1;
  EXPECT_EQ(o.Validate(), "pattern_probe.random_points must be >= 0, got -1");
  const AffineSystem sys = OneStateSystem();
  // Refused before the request is looked at (an empty request would be refused too).
  EXPECT_EQ(InvalidArgumentOf([&] { Linearize(sys, 0.0, Eigen::VectorXd::Zero(1), LinearizationRequest{}, o); }),
            "Linearize: pattern_probe.random_points must be >= 0, got -1");
  EXPECT_EQ(InvalidArgumentOf([&] { FirstOrderTaylorApproximation(sys, AtZero(), LinearizationRequest{}, o); }),
            "FirstOrderTaylorApproximation: pattern_probe.random_points must be >= 0, got -1");
}

// The thread count (lib/parallel_for.h: 0 every core, 1 serial): negative
// is refused by the options and by every Jacobian function, before anything
// is evaluated.
TEST(OptionsValidate, ThreadCountsMustNotBeNegative) {
  LinearizeOptions o;
  EXPECT_EQ(o.threads, 0);
  o.threads = 1;
  EXPECT_EQ(o.Validate(), "");
  o.threads = -1;
  EXPECT_EQ(o.Validate(), "threads must be >= 0, got -1");
  const AffineSystem sys = OneStateSystem();
  LinearizationRequest request;
  request.inputs = {"u1"};
  request.outputs = {"y1"};
  EXPECT_EQ(InvalidArgumentOf([&] { Linearize(sys, 0.0, Eigen::VectorXd::Zero(1), request, o); }),
            "Linearize: threads must be >= 0, got -1");
  EXPECT_EQ(InvalidArgumentOf([&] { FirstOrderTaylorApproximation(sys, AtZero(), request, o); }),
            "FirstOrderTaylorApproximation: threads must be >= 0, got -1");
  const TangentSpaceModel model(sys, AtZero(), {0}, {1}, {});
  EXPECT_EQ(InvalidArgumentOf([&] { CentralDifferenceJacobians(model, -1); }),
            "CentralDifferenceJacobians: threads must be >= 0, got -1");
  EXPECT_EQ(InvalidArgumentOf([&] { CentralDifferenceJacobians(model, {0}, {0}, -2); }),
            "CentralDifferenceJacobians: threads must be >= 0, got -2");
  EXPECT_EQ(InvalidArgumentOf([&] { RiddersJacobians(model, {}, -1); }),
            "RiddersJacobians: threads must be >= 0, got -1");
  EXPECT_EQ(InvalidArgumentOf([&] { ProbeJacobianPattern(model, {}, nullptr, -1); }),
            "ProbeJacobianPattern: threads must be >= 0, got -1");
  const JacobianPattern pattern = ProbeJacobianPattern(model);
  EXPECT_EQ(InvalidArgumentOf([&] { ColouredCentralDifferenceJacobians(model, pattern, -1); }),
            "ColouredCentralDifferenceJacobians: threads must be >= 0, got -1");
  // Only the point's evaluation and the probe's ran.
  EXPECT_EQ(model.evaluations(), 1 + 2 * (1 + 1 + 1));
}

}  // namespace
}  // namespace lvlin
