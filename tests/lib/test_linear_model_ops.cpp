#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "lib/errors.h"
#include "lib/linear_model_ops.h"
#include "tests/utilities/input_error.h"
#include "tests/utilities/matrix_near.h"

namespace lvlin {
namespace {

using testing::InputErrorOf;

// First-order lag k/(tau s + 1): x' = -x/tau + (k/tau) u, y = x.
LinearModel FirstOrder(double k, double tau, const std::string& prefix) {
  LinearModel m;
  m.A = Eigen::MatrixXd::Constant(1, 1, -1.0 / tau);
  m.B = Eigen::MatrixXd::Constant(1, 1, k / tau);
  m.C = Eigen::MatrixXd::Constant(1, 1, 1.0);
  m.D = Eigen::MatrixXd::Zero(1, 1);
  m.state_names = {prefix + ".x"};
  m.input_names = {prefix + ".u"};
  m.output_names = {prefix + ".y"};
  m.state_units = {"m"};
  m.input_units = {"m"};
  m.output_units = {"m"};
  return m;
}

// Pure gain y = k u (no state).
LinearModel Gain(double k, const std::string& prefix) {
  LinearModel m;
  m.A.resize(0, 0);
  m.B.resize(0, 1);
  m.C.resize(1, 0);
  m.D = Eigen::MatrixXd::Constant(1, 1, k);
  m.input_names = {prefix + ".u"};
  m.output_names = {prefix + ".y"};
  m.input_units = {"1"};
  m.output_units = {"1"};
  return m;
}

// Transfer function value C (sI - A)^-1 B + D of one channel at s.
std::complex<double> Tf(const LinearModel& m, int out, int in, std::complex<double> s) {
  const int n = m.num_states();
  Eigen::MatrixXcd sIA = s * Eigen::MatrixXcd::Identity(n, n) - m.A.cast<std::complex<double>>();
  Eigen::VectorXcd x = sIA.lu().solve(m.B.col(in).cast<std::complex<double>>().eval());
  return (m.C.row(out).cast<std::complex<double>>() * x)(0) + m.D(out, in);
}

LinearModel TwoByTwo() {
  LinearModel m;
  m.A = Eigen::MatrixXd{{-1, 2}, {0, -3}};
  m.B = Eigen::MatrixXd{{1, 0}, {0, 1}};
  m.C = Eigen::MatrixXd{{1, 0}, {0, 1}};
  m.D = Eigen::MatrixXd::Zero(2, 2);
  FillDefaultNames(m);
  return m;
}

TEST(ValidateLinearModel, AcceptsWellFormedAndStaticGain) {
  EXPECT_NO_THROW(ValidateLinearModel(TwoByTwo(), "m.mat"));
  EXPECT_NO_THROW(ValidateLinearModel(Gain(2.0, "k"), "m.mat"));
}

TEST(ValidateLinearModel, DimensionMessages) {
  LinearModel m = TwoByTwo();
  m.A.resize(3, 4);
  EXPECT_EQ(InputErrorOf([&] { ValidateLinearModel(m, "model.mat"); }), "model.mat: A is 3x4, must be square");
  m = TwoByTwo();
  m.A = Eigen::MatrixXd::Zero(4, 4);
  m.B = Eigen::MatrixXd::Zero(3, 2);
  EXPECT_EQ(InputErrorOf([&] { ValidateLinearModel(m, "model.mat"); }), "model.mat: B has 3 rows but A is 4x4");
  m.B = Eigen::MatrixXd::Zero(4, 2);
  m.C = Eigen::MatrixXd::Zero(2, 3);
  EXPECT_EQ(InputErrorOf([&] { ValidateLinearModel(m, "model.mat"); }), "model.mat: C has 3 columns but A is 4x4");
  m.C = Eigen::MatrixXd::Zero(2, 4);
  m.D = Eigen::MatrixXd::Zero(2, 3);
  EXPECT_EQ(InputErrorOf([&] { ValidateLinearModel(m, "model.mat"); }),
            "model.mat: D is 2x3 but C has 2 rows and B has 2 columns (expected 2x2)");
}

TEST(ValidateLinearModel, NameAndUnitCounts) {
  LinearModel m = TwoByTwo();
  m.state_names.pop_back();
  EXPECT_EQ(InputErrorOf([&] { ValidateLinearModel(m, "model.mat"); }), "model.mat: 1 state name for 2 states");
  m = TwoByTwo();
  m.input_units.push_back("N");
  EXPECT_EQ(InputErrorOf([&] { ValidateLinearModel(m, "model.mat"); }), "model.mat: 3 input units for 2 inputs");
  m = TwoByTwo();
  m.output_units.clear();
  EXPECT_EQ(InputErrorOf([&] { ValidateLinearModel(m, "model.mat"); }), "model.mat: 0 output units for 2 outputs");
  m = TwoByTwo();
  m.output_names[1] = "";
  EXPECT_EQ(InputErrorOf([&] { ValidateLinearModel(m, "model.mat"); }), "model.mat: output 2 has an empty name");
  m = TwoByTwo();
  m.input_names[1] = "u1";
  EXPECT_EQ(InputErrorOf([&] { ValidateLinearModel(m, "model.mat"); }),
            "model.mat: input name 'u1' is used twice (inputs 1 and 2)");
}

TEST(ValidateLinearModel, NonFiniteEntriesNamed1Based) {
  LinearModel m = TwoByTwo();
  m.A(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(InputErrorOf([&] { ValidateLinearModel(m, "model.mat"); }), "model.mat: A(2,1) is NaN");
  m = TwoByTwo();
  m.B(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(InputErrorOf([&] { ValidateLinearModel(m, "model.mat"); }), "model.mat: B(1,2) is Inf");
  m = TwoByTwo();
  m.D(1, 1) = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(InputErrorOf([&] { ValidateLinearModel(m, ""); }), "D(2,2) is -Inf");
}

TEST(FillDefaultNames, OnlyEmptyListsFilled) {
  LinearModel m;
  m.A = Eigen::MatrixXd::Zero(2, 2);
  m.B = Eigen::MatrixXd::Zero(2, 1);
  m.C = Eigen::MatrixXd::Zero(3, 2);
  m.D = Eigen::MatrixXd::Zero(3, 1);
  m.input_names = {"piston1.cmd"};
  FillDefaultNames(m);
  EXPECT_EQ(m.state_names, (std::vector<std::string>{"x1", "x2"}));
  EXPECT_EQ(m.input_names, (std::vector<std::string>{"piston1.cmd"}));
  EXPECT_EQ(m.output_names, (std::vector<std::string>{"y1", "y2", "y3"}));
  EXPECT_EQ(m.output_units, (std::vector<std::string>{"", "", ""}));
  EXPECT_NO_THROW(ValidateLinearModel(m, "m"));
}

TEST(ResolveSignalIndex, NamesAndOneBasedIndices) {
  const std::vector<std::string> names = {"nozzle.pitch", "nozzle.yaw", "7"};
  EXPECT_EQ(ResolveSignalIndex(names, "nozzle.yaw", "output", "m.mat"), 1);
  EXPECT_EQ(ResolveSignalIndex(names, "1", "output", "m.mat"), 0);
  EXPECT_EQ(ResolveSignalIndex(names, "7", "output", "m.mat"), 2);  // exact name wins
  EXPECT_EQ(ResolveSignalIndex(names, "3", "output", "m.mat"), 2);
}

TEST(ResolveSignalIndex, ErrorMessages) {
  const std::vector<std::string> names = {"nozzle.pitch", "nozzle.yaw", "piston1.cmd", "piston2.cmd"};
  EXPECT_EQ(InputErrorOf([&] { ResolveSignalIndex(names, "nozle.yaw", "output", "model.mat"); }),
            "model.mat: unknown output 'nozle.yaw'; closest known: nozzle.yaw nozzle.pitch piston1.cmd");
  EXPECT_EQ(InputErrorOf([&] { ResolveSignalIndex(names, "5", "input", "model.mat"); }),
            "model.mat: input index 5 out of range 1..4");
  EXPECT_EQ(InputErrorOf([&] { ResolveSignalIndex(names, "0", "input", "model.mat"); }),
            "model.mat: input index 0 out of range 1..4");
  EXPECT_EQ(InputErrorOf([&] { ResolveSignalIndex(names, "-1", "input", ""); }), "input index -1 out of range 1..4");
  EXPECT_EQ(InputErrorOf([&] { ResolveSignalIndex(names, "99999999999999999999", "state", "m"); }),
            "m: state index 99999999999999999999 out of range 1..4");
  EXPECT_EQ(InputErrorOf([&] { ResolveSignalIndex({}, "1", "input", "m"); }),
            "m: input index 1 out of range (the model has no inputs)");
  EXPECT_EQ(InputErrorOf([&] { ResolveSignalIndex({}, "u", "input", "m"); }),
            "m: unknown input 'u' (the model has no inputs)");
}

TEST(SelectSubsystem, PicksColumnsAndRowsInGivenOrder) {
  LinearModel m = TwoByTwo();
  m.D = Eigen::MatrixXd{{5, 6}, {7, 8}};
  m.provenance.source = "m.mat";
  const LinearModel s = SelectSubsystem(m, {"u2"}, {"2", "y1"});
  EXPECT_EQ(s.A, m.A);
  EXPECT_EQ(s.B, (Eigen::MatrixXd{{0}, {1}}));
  EXPECT_EQ(s.C, (Eigen::MatrixXd{{0, 1}, {1, 0}}));
  EXPECT_EQ(s.D, (Eigen::MatrixXd{{8}, {6}}));
  EXPECT_EQ(s.input_names, (std::vector<std::string>{"u2"}));
  EXPECT_EQ(s.output_names, (std::vector<std::string>{"y2", "y1"}));
  EXPECT_NO_THROW(ValidateLinearModel(s, "sub"));
  const LinearModel all = SelectSubsystem(m, {}, {});
  EXPECT_EQ(all.D, m.D);
  EXPECT_EQ(InputErrorOf([&] { SelectSubsystem(m, {"u3"}, {}); }), "m.mat: unknown input 'u3'; closest known: u1 u2");
}

TEST(Series, TwoFirstOrderLagsMultiply) {
  // k1/(t1 s + 1) then k2/(t2 s + 1): G(s) = k1 k2 / ((t1 s + 1)(t2 s + 1)).
  const double k1 = 2.0, t1 = 0.5, k2 = 3.0, t2 = 0.1;
  const LinearModel s = Series(FirstOrder(k1, t1, "a"), FirstOrder(k2, t2, "b"), {{"a.y", "b.u"}});
  ASSERT_NO_THROW(ValidateLinearModel(s, "series"));
  EXPECT_EQ(s.state_names, (std::vector<std::string>{"a.x", "b.x"}));
  EXPECT_EQ(s.input_names, (std::vector<std::string>{"a.u", "b.u"}));
  EXPECT_EQ(s.output_names, (std::vector<std::string>{"a.y", "b.y"}));
  for (double w : {0.0, 0.3, 2.0, 10.0, 100.0}) {
    const std::complex<double> jw(0.0, w);
    const std::complex<double> expected = k1 * k2 / ((t1 * jw + 1.0) * (t2 * jw + 1.0));
    EXPECT_LT(std::abs(Tf(s, 1, 0, jw) - expected), 1e-14 * std::abs(expected)) << w;
    // The driven input b.u stays a summing point: b.u -> b.y is the second lag alone.
    EXPECT_LT(std::abs(Tf(s, 1, 1, jw) - k2 / (t2 * jw + 1.0)), 1e-14) << w;
  }
  const Eigen::MatrixXd A_expected{{-1 / t1, 0}, {k2 / t2, -1 / t2}};
  // Largest entry within 4e-16 of max |A_expected|: the Frobenius norm of the
  // 2x2 difference within 8e-16 of it, inside isApprox(A_expected, 1e-15).
  EXPECT_MATRIX_RELATIVE_NEAR(s.A, A_expected, 4e-16);
}

TEST(Series, FeedThroughOfFirstReachesSecond) {
  // Gain 4 then a lag: D of the first enters B and D of the result.
  const LinearModel s = Series(Gain(4.0, "k"), FirstOrder(1.0, 1.0, "lag"), {{"k.y", "lag.u"}});
  EXPECT_EQ(s.B(0, 0), 4.0);
  EXPECT_EQ(s.D(0, 0), 4.0);  // k.u -> k.y
  EXPECT_EQ(s.D(1, 0), 0.0);  // k.u -> lag.y
}

TEST(Series, ErrorsNameTheSignals) {
  const LinearModel a = FirstOrder(1, 1, "a"), b = FirstOrder(1, 1, "b");
  EXPECT_EQ(InputErrorOf([&] {
              Series(a, b, {{"a.yy", "b.u"}});
            }),
            "series: unknown output 'a.yy' of the first model; closest known: a.y");
  EXPECT_EQ(InputErrorOf([&] {
              Series(a, b, {{"a.y", "a.u"}});
            }),
            "series: unknown input 'a.u' of the second model; closest known: b.u");
  EXPECT_EQ(InputErrorOf([&] {
              Series(a, a, {{"a.y", "a.u"}});
            }),
            "append: state name 'a.x' is used twice (states 1 and 2)");
  LinearModel b2 = Append(b, FirstOrder(1, 1, "c"));
  EXPECT_EQ(InputErrorOf([&] {
              Series(Append(a, FirstOrder(1, 1, "d")), b, {{"a.y", "b.u"}, {"d.y", "b.u"}});
            }),
            "series: input 'b.u' is driven twice (by 'a.y' and 'd.y')");
  EXPECT_NO_THROW(Series(a, b2, {{"a.y", "b.u"}, {"a.y", "c.u"}}));  // fan-out is fine
}

TEST(Feedback, IntegratorWithGainGivesFirstOrderLoop) {
  // Plant 1/s, controller gain k, negative feedback: y/r = k/(s + k) when r
  // enters the controller input; the closed loop has its pole at -k.
  const double k = 2.5;
  LinearModel integrator;
  integrator.A = Eigen::MatrixXd::Zero(1, 1);
  integrator.B = Eigen::MatrixXd::Ones(1, 1);
  integrator.C = Eigen::MatrixXd::Ones(1, 1);
  integrator.D = Eigen::MatrixXd::Zero(1, 1);
  integrator.state_names = {"body.pitch"};
  integrator.input_names = {"body.rate_cmd"};
  integrator.output_names = {"imu.att.pitch"};
  integrator.state_units = integrator.input_units = integrator.output_units = {"rad"};
  const LinearModel ctrl = Gain(k, "gnc");
  const LinearModel cl = Feedback(integrator, ctrl, {{"imu.att.pitch", "gnc.u"}}, {{"gnc.y", "body.rate_cmd"}});
  ASSERT_NO_THROW(ValidateLinearModel(cl, "cl"));
  ASSERT_EQ(cl.num_states(), 1);
  EXPECT_EQ(cl.A(0, 0), -k);
  EXPECT_EQ(cl.input_names, (std::vector<std::string>{"body.rate_cmd", "gnc.u"}));
  EXPECT_EQ(cl.output_names, (std::vector<std::string>{"imu.att.pitch", "gnc.y"}));
  for (double w : {0.0, 1.0, 10.0}) {
    const std::complex<double> s(0.0, w);
    // Disturbance at the plant input: 1/(s + k); reference at the controller
    // input (a sensor-noise injection point) to the plant output: -k/(s + k).
    EXPECT_LT(std::abs(Tf(cl, 0, 0, s) - 1.0 / (s + k)), 1e-15);
    EXPECT_LT(std::abs(Tf(cl, 0, 1, s) + k / (s + k)), 1e-15);
  }
  const LinearModel pos = Feedback(integrator, ctrl, {{"imu.att.pitch", "gnc.u"}}, {{"gnc.y", "body.rate_cmd"}}, +1);
  EXPECT_EQ(pos.A(0, 0), +k);  // positive feedback: unstable
}

TEST(Feedback, LagWithLagClosedLoopPoles) {
  // 1/(s+1) with controller 2/(0.5 s + 1) = 4/(s+2), negative feedback:
  // characteristic polynomial (s+1)(s+2) + 4 = s^2 + 3 s + 6.
  const LinearModel cl =
      Feedback(FirstOrder(1, 1, "p"), FirstOrder(2, 0.5, "c"), {{"p.y", "c.u"}}, {{"c.y", "p.u"}}, -1);
  EXPECT_NEAR(cl.A.trace(), -3.0, 1e-15);
  EXPECT_NEAR(cl.A.determinant(), 6.0, 1e-14);
}

TEST(Feedback, AlgebraicLoopAndBadNames) {
  const LinearModel p = Gain(1.0, "p"), c = Gain(1.0, "c");
  EXPECT_EQ(InputErrorOf([&] {
              Feedback(p, c, {{"p.y", "c.u"}}, {{"c.y", "p.u"}}, +1);
            }),
            "feedback: algebraic loop: I - D*K is singular through p.y->c.u c.y->p.u");
  // Gains in negative feedback: y = u/(1+1) at the plant output.
  const LinearModel ok = Feedback(p, c, {{"p.y", "c.u"}}, {{"c.y", "p.u"}}, -1);
  EXPECT_EQ(ok.D(0, 0), 0.5);
  EXPECT_EQ(InputErrorOf([&] {
              Feedback(p, c, {{"c.y", "c.u"}}, {}, -1);
            }),
            "feedback: unknown output 'c.y' of the plant; closest known: p.y");
  EXPECT_EQ(InputErrorOf([&] {
              Feedback(p, c, {}, {{"c.y", "c.u"}}, -1);
            }),
            "feedback: unknown input 'c.u' of the plant; closest known: p.u");
  EXPECT_THROW(Feedback(p, c, {}, {}, 2.0), std::invalid_argument);
}

TEST(Feedback, MalformedPartsNamed) {
  LinearModel p = FirstOrder(1, 1, "p"), c = Gain(1.0, "c");
  p.B = Eigen::MatrixXd::Zero(2, 1);
  EXPECT_EQ(InputErrorOf([&] { Feedback(p, c, {}, {}, -1); }), "feedback plant: B has 2 rows but A is 1x1");
  c.output_names.clear();
  EXPECT_EQ(InputErrorOf([&] { Feedback(FirstOrder(1, 1, "p"), c, {}, {}, -1); }),
            "feedback controller: 0 output names for 1 output");
  EXPECT_EQ(InputErrorOf([&] { Series(FirstOrder(1, 1, "p"), c, {}); }),
            "series, second model: 0 output names for 1 output");
  EXPECT_EQ(InputErrorOf([&] { Append(c, FirstOrder(1, 1, "p")); }),
            "append, first model: 0 output names for 1 output");
}

TEST(SelectSubsystem, ExplicitSourceInMessages) {
  LinearModel m = TwoByTwo();
  m.provenance.source = "cases/liftoff.toml";
  EXPECT_EQ(InputErrorOf([&] { SelectSubsystem(m, {"u9"}, {}, "export/model.mat"); }),
            "export/model.mat: unknown input 'u9'; closest known: u1 u2");
}

TEST(CloseConnections, SelfLoopOfALag) {
  // 1/(s+1) with its output fed back to its input with gain -3: pole at -4,
  // and the external input still enters: y/r = 1/(s+4).
  const LinearModel lag = FirstOrder(1, 1, "p");
  const LinearModel cl = CloseConnections(lag, {{"p.y", "p.u"}}, -3.0, "loop");
  EXPECT_EQ(cl.A(0, 0), -4.0);
  EXPECT_LT(std::abs(Tf(cl, 0, 0, {0.0, 2.0}) - 1.0 / std::complex<double>(4.0, 2.0)), 1e-15);
  EXPECT_EQ(InputErrorOf([&] {
              CloseConnections(lag, {{"p.q", "p.u"}}, 1.0, "loop");
            }),
            "loop: unknown output 'p.q'; closest known: p.y");
  // Feed-through gain 1 closed with +1: I - D K = 0.
  EXPECT_EQ(InputErrorOf([&] {
              CloseConnections(Gain(1.0, "k"), {{"k.y", "k.u"}}, 1.0, "loop");
            }),
            "loop: algebraic loop: I - D*K is singular through k.y->k.u");
}

TEST(PrefixSignalNames, MakesAppendPossible) {
  const LinearModel a = TwoByTwo();
  EXPECT_EQ(InputErrorOf([&] { Append(a, a); }), "append: state name 'x1' is used twice (states 1 and 3)");
  const LinearModel b = Append(a, PrefixSignalNames(a, "ctrl."));
  EXPECT_EQ(b.input_names, (std::vector<std::string>{"u1", "u2", "ctrl.u1", "ctrl.u2"}));
  EXPECT_EQ(b.A.rows(), 4);
  EXPECT_EQ(b.A(2, 3), 2.0);
  EXPECT_EQ(b.A(0, 3), 0.0);
}

}  // namespace
}  // namespace lvlin
