// Central-difference and Ridders Jacobians against closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "linearize/numerical_jacobian.h"
#include "linearize/ridders.h"
#include "tests/linearize/toy_systems.h"
#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

using testing::AffineSystem;
using testing::RigidBodyPd;
using testing::Skew;

// Largest entry-wise error relative to max(1, |expected|).
double RelErr(const Eigen::MatrixXd& got, const Eigen::MatrixXd& want) {
  EXPECT_EQ(got.rows(), want.rows());
  EXPECT_EQ(got.cols(), want.cols());
  double e = 0.0;
  for (Eigen::Index i = 0; i < got.rows(); ++i)
    for (Eigen::Index j = 0; j < got.cols(); ++j) {
      if (!std::isfinite(got(i, j))) return INFINITY;
      e = std::max(e, std::abs(got(i, j) - want(i, j)) / std::max(1.0, std::abs(want(i, j))));
    }
  return e;
}

TEST(Ridders, SmoothFunctionToRoundOff) {
  auto g = [](double s) {
    Eigen::VectorXd v(3);
    v << std::sin(1.0 + s), std::exp(2.0 * s), 5.0 * s;
    return v;
  };
  const RiddersResult r = RiddersDerivative(g, 0.5);
  EXPECT_NEAR(r.derivative[0], std::cos(1.0), 1e-13);
  EXPECT_NEAR(r.derivative[1], 2.0, 1e-13);
  EXPECT_NEAR(r.derivative[2], 5.0, 1e-13);
  EXPECT_LT(r.error.maxCoeff(), 1e-11);
  EXPECT_LE(r.evaluations, 20);
}

TEST(Ridders, RejectsNonPositiveStep) {
  EXPECT_THROW(RiddersDerivative([](double) { return Eigen::VectorXd::Zero(1); }, 0.0),
               std::invalid_argument);
}

AffineSystem MakeAffine(bool small_offset = false) {
  Eigen::MatrixXd A(3, 3), B(3, 2), C(2, 3), D(2, 2);
  A << -1.0, 2.0, 0.5, 0.0, -3.0, 1.0, 4.0, 0.2, -0.1;
  B << 1.0, 0.0, 0.3, -2.0, 0.0, 7.0;
  C << 1.0, 0.0, -1.0, 0.5, 2.0, 0.0;
  D << 0.0, 0.1, 3.0, 0.0;
  Eigen::VectorXd c(3), u(2);
  c << 9.81, -1.0, 0.0;
  u << 0.3, -2.0;
  if (small_offset) {
    c << 0.5, -0.2, 0.1;
    u << 0.3, -0.2;
    return AffineSystem(A, B, C, D, c, u, 1.0);
  }
  return AffineSystem(A, B, C, D, c, u);
}

struct AffineMatrices {
  Eigen::MatrixXd A{3, 3}, B{3, 2}, C{2, 3}, D{2, 2};
  AffineMatrices() {
    A << -1.0, 2.0, 0.5, 0.0, -3.0, 1.0, 4.0, 0.2, -0.1;
    B << 1.0, 0.0, 0.3, -2.0, 0.0, 7.0;
    C << 1.0, 0.0, -1.0, 0.5, 2.0, 0.0;
    D << 0.0, 0.1, 3.0, 0.0;
  }
};

// Drake's round trip: an affine system's matrices come back to 1e-10. The
// central difference of an affine map has no truncation error, only round-
// off eps |f| / h ~ 2e-16 * |f| / 6e-6: with |f| of order 1 and unit scales
// that is ~4e-11.
TEST(CentralDifference, AffineSystemRecoveredTo1e10) {
  const AffineSystem sys = MakeAffine(true);
  OperatingPoint p;
  p.t = 3.0;
  p.x = Eigen::Vector3d(0.3, -0.2, 0.1);
  const TangentSpaceModel m(sys, p, {0, 1}, {2, 3}, {});
  const TangentJacobians J = CentralDifferenceJacobians(m);
  const AffineMatrices want;
  EXPECT_LT(RelErr(J.A, want.A), 1e-10);
  EXPECT_LT(RelErr(J.B, want.B), 1e-10);
  EXPECT_LT(RelErr(J.C, want.C), 1e-10);
  EXPECT_LT(RelErr(J.D, want.D), 1e-10);
  // 2 * (3 states + 2 inputs) perturbed evaluations, plus the point itself.
  EXPECT_EQ(J.evaluations, 10);
  EXPECT_EQ(m.evaluations(), 11);
  EXPECT_EQ(m.vector_state_of_tangent(), (std::vector<int>{0, 1, 2}));
}

// Steps follow max(scale, |x|), and round-off follows eps |f| / h: with a
// 120 m state |f| reaches ~500 while the 0.5 m-scale coordinates step by
// 3e-6, so the bound is ~4e-8 (the mixed-magnitude case a launcher has).
TEST(CentralDifference, MixedMagnitudesWithinRoundOffBound) {
  const AffineSystem sys = MakeAffine();
  OperatingPoint p;
  p.x = Eigen::Vector3d(120.0, -0.02, 4.0);
  const TangentSpaceModel m(sys, p, {0, 1}, {2, 3}, {});
  const TangentJacobians J = CentralDifferenceJacobians(m);
  const AffineMatrices want;
  const double bound = 2.2e-16 * 500.0 / (6.0554544523933395e-06 * 0.5);
  EXPECT_LT(RelErr(J.A, want.A), bound);
  EXPECT_LT(RelErr(J.B, want.B), bound);
  EXPECT_DOUBLE_EQ(m.tangent_steps()[0], 6.0554544523933395e-06 * 120.0);
  EXPECT_DOUBLE_EQ(m.tangent_steps()[1], 6.0554544523933395e-06 * 0.5);
  // Affine offset f0 = A x0 + B u0 + c, exactly the model's value.
  const Eigen::VectorXd f0 =
      want.A * p.x + want.B * Eigen::Vector2d(0.3, -2.0) + Eigen::Vector3d(9.81, -1, 0);
  EXPECT_LT(RelErr(m.f0(), f0), 1e-14);
}

TEST(CentralDifference, SubsetOfColumns) {
  const AffineSystem sys = MakeAffine();
  OperatingPoint p;
  p.x = Eigen::Vector3d(1.0, 2.0, 3.0);
  const TangentSpaceModel m(sys, p, {0, 1}, {2}, {});
  const TangentJacobians J = CentralDifferenceJacobians(m, {2}, {1});
  ASSERT_EQ(J.A.cols(), 1);
  ASSERT_EQ(J.B.cols(), 1);
  EXPECT_NEAR(J.A(2, 0), -0.1, 1e-10);
  EXPECT_NEAR(J.B(1, 0), -2.0, 1e-10);
  EXPECT_NEAR(J.D(0, 0), 0.1, 1e-10);
  EXPECT_EQ(J.evaluations, 4);
}

Eigen::Matrix3d Inertia() {
  Eigen::Matrix3d J;
  J << 4.0, 0.3, -0.2, 0.3, 9.0, 0.1, -0.2, 0.1, 11.0;
  return J;
}

// Closed-form A of the PD-controlled rigid body at q0 = q_ref, body rate w0,
// in the body-frame chart: d(th)/dt = Jr^-1(th) w -> rows [-[w0]x/2, I].
Eigen::MatrixXd RigidBodyA(const Eigen::Matrix3d& J, double kp, double kd, const Eigen::Vector3d& w0,
                           bool opened) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 6);
  A.block<3, 3>(0, 0) = -0.5 * Skew(w0);
  A.block<3, 3>(0, 3).setIdentity();
  const Eigen::Matrix3d Ji = J.inverse();
  const Eigen::Matrix3d gyro = Skew(w0) * J - Skew(J * w0);  // d(w x Jw)/dw
  if (!opened) {
    A.block<3, 3>(3, 0) = -kp * Ji;
    A.block<3, 3>(3, 3) = -Ji * (kd * Eigen::Matrix3d::Identity() + gyro);
  } else {
    A.block<3, 3>(3, 3) = -Ji * gyro;
  }
  return A;
}

TEST(CentralDifference, RigidBodyQuaternionWithBodyRate) {
  const Eigen::Quaterniond qref = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const RigidBodyPd sys(Inertia(), 5.0, 2.0, qref);
  const Eigen::Vector3d w0(0.3, -0.2, 0.15);
  OperatingPoint p;
  p.x.resize(7);
  p.x << qref.w(), qref.x(), qref.y(), qref.z(), w0;
  const auto& reg = sys.signals();
  const std::vector<int> torque = reg.Resolve("ctrl.torque");
  const std::vector<int> outs = {*reg.Find("body.att.x"), *reg.Find("body.att.y"),
                                 *reg.Find("body.att.z"), *reg.Find("body.rate.x"),
                                 *reg.Find("body.rate.y"), *reg.Find("body.rate.z")};
  for (bool opened : {false, true}) {
    SCOPED_TRACE(opened ? "opened" : "closed");
    const TangentSpaceModel m(sys, p, torque, outs, opened ? torque : std::vector<int>{});
    const TangentJacobians J = CentralDifferenceJacobians(m);
    EXPECT_LT(RelErr(J.A, RigidBodyA(Inertia(), 5.0, 2.0, w0, opened)), 1e-8);
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(6, 3);
    B.bottomRows<3>() = Inertia().inverse();
    EXPECT_LT(RelErr(J.B, B), 1e-8);
    EXPECT_LT(RelErr(J.C, Eigen::MatrixXd::Identity(6, 6)), 1e-8);
    EXPECT_LT(RelErr(J.D, Eigen::MatrixXd::Zero(6, 3)), 1e-8);
    // Tangent rate at the point: the attitude error grows with the body rate.
    EXPECT_LT(RelErr(m.f0().head<3>(), w0), 1e-12);
    EXPECT_EQ(m.vector_state_of_tangent(), (std::vector<int>{-1, -1, -1, 4, 5, 6}));
  }
}

TEST(Ridders, AgreesWithCentralDifferenceTo1e6) {
  const Eigen::Quaterniond qref = Eigen::Quaterniond(Eigen::AngleAxisd(-1.1, Eigen::Vector3d(0.2, 1, -0.5).normalized()));
  const RigidBodyPd sys(Inertia(), 5.0, 2.0, qref);
  // Away from q_ref (non-trivial dth/dq) and with a body rate (chart term).
  const Eigen::Quaterniond q0 = qref * Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, -1, 0.3).normalized()));
  OperatingPoint p;
  p.x.resize(7);
  p.x << q0.w(), q0.x(), q0.y(), q0.z(), 0.2, 0.5, -0.3;
  const auto& reg = sys.signals();
  const std::vector<int> torque = reg.Resolve("ctrl.torque");
  const std::vector<int> outs = {*reg.Find("body.att.x"), *reg.Find("body.att.y"),
                                 *reg.Find("ctrl.torque.z")};
  const TangentSpaceModel m(sys, p, torque, outs, {});
  const TangentJacobians cd = CentralDifferenceJacobians(m);
  const TangentJacobians rd = RiddersJacobians(m);
  EXPECT_LT(RelErr(cd.A, rd.A), 1e-6);
  EXPECT_LT(RelErr(cd.B, rd.B), 1e-6);
  EXPECT_LT(RelErr(cd.C, rd.C), 1e-6);
  EXPECT_LT(RelErr(cd.D, rd.D), 1e-6);
  EXPECT_LT(rd.A_error.maxCoeff(), 1e-8);
  // Central differences on this smooth model do much better than required.
  EXPECT_LT(RelErr(cd.A, rd.A), 1e-8);
}

// The constructor's step sizes (header, "Steps"): an input's scale is its
// own entry in scale_by_signal, else its unit's, else the default, and its
// step relative_step * max(scale, |u0|); a vector coordinate's step is
// relative_step * max(step_scale, |x0|). Here u1 (0.3 m) takes the unit's
// 1e-2 m and steps by 0.3, u2 (-2 m) its own 5 m; x0 = (1.7, -0.2, 0.1)
// with scale 0.5 steps by 1.7, 0.5, 0.5.
TEST(TangentSpaceModel, InputScalesByNameThenUnitThenDefaultAndStepsByTheLarger) {
  const AffineSystem sys = MakeAffine();
  OperatingPoint p;
  p.x = Eigen::Vector3d(1.7, -0.2, 0.1);
  NumericalJacobianOptions o;
  o.relative_step = 1e-6;
  o.scale_by_signal = {{"u2", 5.0}};
  const TangentSpaceModel m(sys, p, {0, 1}, {2}, {}, o);
  EXPECT_EQ(m.input_scale()[0], 1e-2);
  EXPECT_EQ(m.input_scale()[1], 5.0);
  EXPECT_DOUBLE_EQ(m.input_steps()[0], 1e-6 * 0.3);
  EXPECT_DOUBLE_EQ(m.input_steps()[1], 1e-6 * 5.0);
  EXPECT_DOUBLE_EQ(m.tangent_steps()[0], 1e-6 * 1.7);
  EXPECT_DOUBLE_EQ(m.tangent_steps()[1], 1e-6 * 0.5);
  EXPECT_DOUBLE_EQ(m.tangent_steps()[2], 1e-6 * 0.5);
  // No entry for the unit "m": the default scale.
  o.scale_by_unit.clear();
  o.default_signal_scale = 0.7;
  const TangentSpaceModel d(sys, p, {0, 1}, {2}, {}, o);
  EXPECT_EQ(d.input_scale()[0], 0.7);
  EXPECT_EQ(d.input_scale()[1], 5.0);
  EXPECT_DOUBLE_EQ(d.input_steps()[0], 1e-6 * 0.7);
}

// The evaluation at the point: u0 is the used value (computed 0.3 m plus the
// point's delta 0.1 m), an opening freezes the used value minus the delta
// (so that the delta still adds on top), y0 the computed outputs
// y = C x + D u = (1.7 - 0.1 + 0.1 (-2), 0.85 - 0.4 + 3 (0.4)).
TEST(TangentSpaceModel, PointEvaluationFreezesOpeningsAtTheirUsedValue) {
  const AffineSystem sys = MakeAffine();
  OperatingPoint p;
  p.x = Eigen::Vector3d(1.7, -0.2, 0.1);
  p.injection = SignalInjection::None(sys.signals());
  const int u1 = *sys.signals().Find("u1");
  p.injection.delta[u1] = 0.1;
  const TangentSpaceModel m(sys, p, {u1}, {*sys.signals().Find("y1"), *sys.signals().Find("y2")}, {u1});
  EXPECT_EQ(m.evaluations(), 1);
  EXPECT_DOUBLE_EQ(m.u0()[0], 0.4);
  EXPECT_EQ(m.injection().opened[u1], 1);
  EXPECT_DOUBLE_EQ(m.injection().opened_value[u1], 0.3);
  EXPECT_DOUBLE_EQ(m.injection().delta[u1], 0.1);
  EXPECT_NEAR(m.y0()[0], 1.7 - 0.1 + 0.1 * -2.0, 1e-15);
  EXPECT_NEAR(m.y0()[1], 0.5 * 1.7 + 2.0 * -0.2 + 3.0 * 0.4, 1e-15);
  // The affine offset of an all-vector state is xdot0 itself.
  EXPECT_EQ(m.f0(), m.xdot0());
  EXPECT_EQ(m.chart_rate_term(), Eigen::MatrixXd::Zero(3, 3));
}

TEST(TangentSpaceModel, RejectsWrongStateSize) {
  const AffineSystem sys = MakeAffine();
  OperatingPoint p;
  p.x = Eigen::Vector2d(1, 2);
  EXPECT_EQ(testing::InvalidArgumentOf([&] { TangentSpaceModel m(sys, p, {}, {}, {}); }),
            "TangentSpaceModel: state has size 2, the system has 3 states");
}

}  // namespace
}  // namespace lvlin
