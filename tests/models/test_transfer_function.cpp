// Transfer functions: realisation against the transfer function itself and
// against closed-form frequency responses of the controller elements.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "lib/errors.h"
#include "models/transfer_function.h"

namespace lvlin {
namespace {

using cd = std::complex<double>;
const cd j(0.0, 1.0);

void ExpectRealisationMatches(const TransferFunction& tf) {
  const SisoStateSpace ss = Realize(tf);
  for (double w : {0.01, 0.3, 1.0, 7.0, 60.0, 900.0}) {
    const cd g = Evaluate(tf, j * w), h = Evaluate(ss, j * w);
    EXPECT_LT(std::abs(g - h), 1e-10 * std::max(1.0, std::abs(g))) << "omega " << w;
  }
}

TEST(TransferFunction, ControllableCanonicalForm) {
  // (2 s^2 + 3 s + 4) / (2 s^3 + 4 s^2 + 6 s + 8) -> a = [1 2 3 4], b = [0 1 1.5 2].
  const SisoStateSpace ss = Realize({{2, 3, 4}, {2, 4, 6, 8}});
  Eigen::Matrix3d A;
  A << 0, 1, 0, 0, 0, 1, -4, -3, -2;
  EXPECT_EQ(ss.A, A);
  EXPECT_EQ(ss.B, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(ss.C, Eigen::RowVector3d(2, 1.5, 1));
  EXPECT_EQ(ss.D, 0.0);
  // Biproper: D = b0/a0, C from the remainder.
  const SisoStateSpace bp = Realize({{3, 5}, {1, 2}});  // 3 + (-1)/(s + 2)
  EXPECT_EQ(bp.D, 3.0);
  EXPECT_EQ(bp.C(0), -1.0);
  EXPECT_EQ(bp.A(0, 0), -2.0);
  const SisoStateSpace k = Realize(Gain(2.5));
  EXPECT_EQ(k.order(), 0);
  EXPECT_EQ(k.D, 2.5);
  ExpectRealisationMatches({{0, 0, 1, 2}, {1, 3, 5}});  // leading zeros dropped
}

// The realisation in the coordinates of BalancingScale: S^-1 A S, S^-1 B, C S, D.
SisoStateSpace Balanced(const SisoStateSpace& ss) {
  if (ss.order() == 0) return ss;
  const Eigen::VectorXd s = BalancingScale(ss);
  SisoStateSpace out;
  out.A = s.cwiseInverse().asDiagonal() * ss.A * s.asDiagonal();
  out.B = s.cwiseInverse().asDiagonal() * ss.B;
  out.C = ss.C * s.asDiagonal();
  out.D = ss.D;
  return out;
}

// The lift-off case's pitch channel with a notch: the PD with its
// derivative filter, a 8 Hz second-order low-pass and a 15 Hz notch. Its
// companion form spans ten decades; balanced, its entries are of the size of
// its poles, and the transfer function is the same (powers of two: the
// entries are the companion form's scaled exactly).
TEST(TransferFunction, BalancedRealisationHasEntriesOfThePolesSize) {
  const double w8 = 2 * std::numbers::pi * 8.0, w15 = 2 * std::numbers::pi * 15.0;
  const TransferFunction tf = Cascade(Cascade(Pd(2.0, 0.8, 0.02), LowPass2(w8, 0.7)), Notch(w15, 0.05, 0.35));
  const SisoStateSpace raw = Realize(tf), bal = Balanced(raw);
  ASSERT_EQ(bal.order(), 5);
  EXPECT_GT(raw.A.cwiseAbs().maxCoeff(), 1e9);
  EXPECT_GT(raw.C.cwiseAbs().maxCoeff(), 1e8);
  // A within 4 times the largest pole's modulus (the notch's 94 rad/s; 256
  // here), B and C below 64 (14 and 32 here; the companion's C is 1e8): the
  // plant's Jacobian step of a controller state, 6e-9, now moves the command
  // by 1e-7 rad, where it moved it by radians.
  EXPECT_LT(bal.A.cwiseAbs().maxCoeff(), 4 * w15);
  EXPECT_LT(bal.B.cwiseAbs().maxCoeff(), 64.0);
  EXPECT_LT(bal.C.cwiseAbs().maxCoeff(), 64.0);
  EXPECT_EQ(bal.D, raw.D);
  for (double w : {0.01, 0.3, 1.0, 7.0, 28.0, 60.0, 94.0, 900.0}) {
    const cd g = Evaluate(tf, j * w), h = Evaluate(bal, j * w);
    EXPECT_LT(std::abs(g - h), 1e-12 * std::max(1.0, std::abs(g))) << "omega " << w;
  }
  // A static gain has nothing to balance.
  EXPECT_EQ(Balanced(Realize(Gain(2.5))).D, 2.5);
}

TEST(TransferFunction, RealisationOfEveryElement) {
  ExpectRealisationMatches(Pd(2.0, 0.4, 0.02));
  ExpectRealisationMatches(Pid(2.0, 0.5, 0.4, 0.02));
  ExpectRealisationMatches(Notch(2 * std::numbers::pi * 8.0, 0.01, 0.5));
  ExpectRealisationMatches(LowPass2(2 * std::numbers::pi * 20.0, 0.7));
  ExpectRealisationMatches(Cascade(Cascade(Pd(2.0, 0.4, 0.02), Notch(50.0, 0.02, 0.4)),
                                   LowPass2(120.0, 0.6)));
}

TEST(TransferFunction, ClosedFormFrequencyResponses) {
  const double kp = 2.0, ki = 0.5, kd = 0.4, tau = 0.02;
  for (double w : {0.1, 1.0, 10.0, 100.0}) {
    const cd s = j * w;
    EXPECT_LT(std::abs(Evaluate(Pd(kp, kd, tau), s) - (kp + kd * s / (tau * s + 1.0))), 1e-12);
    EXPECT_LT(std::abs(Evaluate(Pid(kp, ki, kd, tau), s) - (kp + ki / s + kd * s / (tau * s + 1.0))),
              1e-12);
  }
  // Notch: depth zeta_num / zeta_den at its frequency, unit gain far from it.
  const double wn = 2 * std::numbers::pi * 8.0;
  const TransferFunction n = Notch(wn, 0.01, 0.5);
  EXPECT_NEAR(std::abs(Evaluate(n, j * wn)), 0.02, 1e-12);
  EXPECT_NEAR(std::arg(Evaluate(n, j * wn)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(Evaluate(n, j * 1e-3)), 1.0, 1e-6);
  EXPECT_NEAR(std::abs(Evaluate(n, j * 1e6)), 1.0, 1e-6);
  // Second-order low-pass: |H(j wn)| = 1/(2 zeta), phase -90 deg.
  const TransferFunction lp = LowPass2(100.0, 0.7);
  EXPECT_NEAR(std::abs(Evaluate(lp, j * 100.0)), 1.0 / 1.4, 1e-12);
  EXPECT_NEAR(std::arg(Evaluate(lp, j * 100.0)), -std::numbers::pi / 2, 1e-12);
  // The S25 reduced TVC loop 67.8^2/(s^2 + 90.9 s + 67.8^2) as a LowPass2.
  const double zeta = 90.9 / (2 * 67.8);
  const TransferFunction tvc = LowPass2(67.8, zeta);
  EXPECT_NEAR(tvc.den[1], 90.9, 1e-12);
  EXPECT_NEAR(tvc.den[2], 67.8 * 67.8, 1e-9);
}

TEST(TransferFunction, BadInput) {
  auto msg = [](const TransferFunction& tf) {
    try {
      Realize(tf, {"c.toml", 12, "gnc.pitch.controller"});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  EXPECT_EQ(msg({{1, 2, 3}, {1, 2}}),
            "c.toml:12: gnc.pitch.controller: transfer function is improper: numerator degree 2 "
            "exceeds denominator degree 1");
  EXPECT_EQ(msg({{1}, {0, 1, 2}}),
            "c.toml:12: gnc.pitch.controller: transfer function denominator's leading coefficient is 0");
  EXPECT_EQ(msg({{1}, {}}), "c.toml:12: gnc.pitch.controller: transfer function denominator is empty");
  EXPECT_EQ(msg({{NAN}, {1, 1}}),
            "c.toml:12: gnc.pitch.controller: numerator coefficient 0 is not finite");
  EXPECT_THROW(Pd(1.0, 0.5, 0.0), InputError);
  EXPECT_THROW(LowPass2(-1.0, 0.7), InputError);
}

}  // namespace
}  // namespace lvlin
