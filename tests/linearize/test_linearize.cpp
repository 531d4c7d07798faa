// Linearize(): named inputs, outputs and loop openings on toy systems whose
// linear models are known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "lib/errors.h"
#include "linearize/linearize.h"
#include "tests/linearize/toy_systems.h"
#include "tests/utilities/input_error.h"
#include "tests/utilities/matrix_near.h"

namespace lvlin {
namespace {

using testing::RigidBodyPd;

Eigen::Matrix3d DiagonalInertia() { return Eigen::Vector3d(4.0, 9.0, 11.0).asDiagonal(); }

Eigen::VectorXd AtRest(const Eigen::Quaterniond& q) {
  Eigen::VectorXd x(7);
  x << q.w(), q.x(), q.y(), q.z(), 0.0, 0.0, 0.0;
  return x;
}

// G(s) = C (sI - A)^-1 B + D for one pair.
std::complex<double> TransferByLu(const LinearModel& m, int out, int in, std::complex<double> s) {
  const int n = m.num_states();
  const Eigen::MatrixXcd sI_A = s * Eigen::MatrixXcd::Identity(n, n) - m.A.cast<std::complex<double>>();
  const Eigen::VectorXcd x = sI_A.partialPivLu().solve(m.B.col(in).cast<std::complex<double>>());
  return (m.C.row(out).cast<std::complex<double>>() * x)(0) + m.D(out, in);
}

const double kp = 5.0, kd = 2.0;

LinearizationRequest TorqueRequest(bool open) {
  LinearizationRequest r;
  r.inputs = {"ctrl.torque"};
  r.outputs = {"body.att.x", "body.att.y", "body.att.z", "body.rate.y", "ctrl.torque.x"};
  if (open) r.openings = {"ctrl.torque"};
  return r;
}

TEST(Linearize, ClosedLoopWithoutOpening) {
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const RigidBodyPd sys(DiagonalInertia(), kp, kd, q0);
  const LinearModel m = Linearize(sys, 12.5, AtRest(q0), TorqueRequest(false));
  ASSERT_EQ(m.num_states(), 6);
  ASSERT_EQ(m.num_inputs(), 3);
  ASSERT_EQ(m.num_outputs(), 5);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 6);
  A.topRightCorner<3, 3>().setIdentity();
  const Eigen::Matrix3d Ji = DiagonalInertia().inverse();
  A.block<3, 3>(3, 0) = -kp * Ji;
  A.block<3, 3>(3, 3) = -kd * Ji;
  EXPECT_MATRIX_NEAR(m.A, A, 1e-9);
  // Closed loop: the attitude responds to a torque injected at the controller output
  // as 1 / (J s^2 + kd s + kp).
  const std::complex<double> s(0.0, 2.0);
  EXPECT_LT(std::abs(TransferByLu(m, 0, 0, s) - 1.0 / (4.0 * s * s + kd * s + kp)), 1e-9);
  EXPECT_EQ(m.state_names[0], "body.att_err.x");
  EXPECT_EQ(m.state_units[3], "rad/s");
  EXPECT_EQ(m.input_names, (std::vector<std::string>{"ctrl.torque.x", "ctrl.torque.y", "ctrl.torque.z"}));
  EXPECT_EQ(m.input_units[0], "N*m");
  EXPECT_EQ(m.output_names[4], "ctrl.torque.x");
  EXPECT_EQ(m.provenance.flight_time_s, 12.5);
  EXPECT_TRUE(std::isnan(m.provenance.trim_residual_norm));
  const std::string head =
      "inputs=[ctrl.torque]; outputs=[body.att.x, body.att.y, body.att.z, body.rate.y, "
      "ctrl.torque.x]; openings=[]; method: central differences";
  EXPECT_EQ(m.provenance.notes.substr(0, head.size()), head);
}

TEST(Linearize, OpeningGivesOpenLoopAndLoopTransfer) {
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(-0.8, Eigen::Vector3d(1, 1, 0).normalized()));
  const RigidBodyPd sys(DiagonalInertia(), kp, kd, q0);
  LinearizeOptions opt;
  opt.source = "toy rigid body";
  const TaylorApproximation r =
      FirstOrderTaylorApproximation(sys, OperatingPoint{0.0, AtRest(q0), {}, 1e-12}, TorqueRequest(true), opt);
  const LinearModel& m = r.model;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 6);
  A.topRightCorner<3, 3>().setIdentity();
  EXPECT_MATRIX_NEAR(m.A, A, 1e-9);  // double integrator per axis
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(6, 3);
  B.bottomRows<3>() = DiagonalInertia().inverse();
  EXPECT_MATRIX_NEAR(m.B, B, 1e-9);
  // The opened signal as output measures what the controller computes:
  // torque.x = -kp th_x - kd w_x; no direct feedthrough from the injection.
  EXPECT_NEAR(m.C(4, 0), -kp, 1e-8);
  EXPECT_NEAR(m.C(4, 3), -kd, 1e-8);
  EXPECT_NEAR(m.D(4, 0), 0.0, 1e-12);
  // Loop transfer at the opening, the plant's own closure being u = +y:
  // L(s) = -G(s) = (kp + kd s) / (J_x s^2), by hand.
  for (double w : {0.1, 1.0, 3.0, 30.0}) {
    const std::complex<double> s(0.0, w);
    const std::complex<double> L = -TransferByLu(m, 4, 0, s);
    const std::complex<double> hand = (kp + kd * s) / (4.0 * s * s);
    EXPECT_LT(std::abs(L - hand) / std::abs(hand), 1e-8) << "omega " << w;
  }
  EXPECT_EQ(m.provenance.source, "toy rigid body");
  EXPECT_EQ(m.provenance.trim_residual_norm, 1e-12);
  EXPECT_EQ(r.evaluations, 1 + 2 * (6 + 3));
  EXPECT_LT(r.f0.norm(), 1e-15);  // at rest at the reference: an equilibrium
}

TEST(Linearize, UnknownSignalNamesCloseOnes) {
  const RigidBodyPd sys(DiagonalInertia(), kp, kd, Eigen::Quaterniond::Identity());
  LinearizationRequest r;
  r.inputs = {"ctrl.torque.x"};
  r.outputs = {"body.rate.q"};
  r.where = {"cases/toy.toml", 7, "analysis"};
  EXPECT_EQ(testing::InputErrorOf([&] { Linearize(sys, 0.0, AtRest(Eigen::Quaterniond::Identity()), r); }),
            "cases/toy.toml:7: analysis.outputs: unknown signal 'body.rate.q'; closest known: "
            "body.rate.x body.rate.y body.rate.z");
  r.outputs = {"body.rate.x"};
  r.openings = {"ctrl.torq"};
  r.where = {};
  EXPECT_EQ(testing::InputErrorOf([&] { Linearize(sys, 0.0, AtRest(Eigen::Quaterniond::Identity()), r); }),
            "openings: unknown signal 'ctrl.torq'; closest known: ctrl.torque ctrl.torque.x "
            "ctrl.torque.y");
}

TEST(Linearize, InputListedTwiceIsAnError) {
  const RigidBodyPd sys(DiagonalInertia(), kp, kd, Eigen::Quaterniond::Identity());
  LinearizationRequest r;
  r.inputs = {"ctrl.torque", "ctrl.torque.y"};
  EXPECT_EQ(testing::InputErrorOf([&] { Linearize(sys, 0.0, AtRest(Eigen::Quaterniond::Identity()), r); }),
            "inputs: signal 'ctrl.torque.y' listed twice");
}

}  // namespace
}  // namespace lvlin
