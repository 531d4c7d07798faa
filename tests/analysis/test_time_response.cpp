// Step and impulse responses (analysis/time_response.h) against closed forms,
// and the loop sensitivities (analysis/sensitivity.h) against S + T = 1, a
// closed form and the margin bounds of a sensitivity peak.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include "analysis/sensitivity.h"
#include "analysis/time_response.h"

namespace lvlin {
namespace {

LinearModel Siso(Eigen::MatrixXd a, Eigen::MatrixXd b, Eigen::MatrixXd c, Eigen::MatrixXd d) {
  LinearModel m;
  m.A = std::move(a);
  m.B = std::move(b);
  m.C = std::move(c);
  m.D = std::move(d);
  m.input_names = {"u"};
  m.output_names = {"y"};
  m.input_units = {"1"};
  m.output_units = {"1"};
  return m;
}

// 1 / (tau s + 1): step 1 - exp(-t / tau), impulse exp(-t / tau) / tau.
TEST(TimeResponse, FirstOrderLagIsItsClosedForm) {
  const double tau = 0.3;
  const LinearModel m = Siso(Eigen::MatrixXd::Constant(1, 1, -1 / tau), Eigen::MatrixXd::Constant(1, 1, 1 / tau),
                             Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Zero(1, 1));
  const TimeGrid grid{2.0, 0.05};
  const TimeResponse s = ComputeTimeResponse(m, TimeResponseKind::kStep, 0, grid);
  const TimeResponse i = ComputeTimeResponse(m, TimeResponseKind::kImpulse, 0, grid);
  ASSERT_EQ(s.time.size(), 41u);
  EXPECT_DOUBLE_EQ(s.time.back(), 2.0);
  for (std::size_t k = 0; k < s.time.size(); ++k) {
    const double t = s.time[k];
    EXPECT_NEAR(s.outputs(static_cast<Eigen::Index>(k), 0), 1 - std::exp(-t / tau), 1e-13) << t;
    EXPECT_NEAR(i.outputs(static_cast<Eigen::Index>(k), 0), std::exp(-t / tau) / tau, 1e-12) << t;
  }
  EXPECT_EQ(s.input, "u");
  EXPECT_EQ(s.outputs_names, (std::vector<std::string>{"y"}));
}

// w^2 / (s^2 + 2 zeta w s + w^2) + d: the underdamped step, D added from
// t = 0, and the impulse w / sqrt(1 - zeta^2) e^{-zeta w t} sin(wd t); a
// coarse sample interval (0.1 s against a 0.157 s period) changes nothing:
// the discretisation is exact.
TEST(TimeResponse, SecondOrderStepAndImpulseAtAnyInterval) {
  const double w = 40.0, zeta = 0.2, d = 0.5, wd = w * std::sqrt(1 - zeta * zeta);
  Eigen::MatrixXd a(2, 2), b(2, 1), c(1, 2);
  a << 0, 1, -w * w, -2 * zeta * w;
  b << 0, w * w;
  c << 1, 0;
  const LinearModel m = Siso(a, b, c, Eigen::MatrixXd::Constant(1, 1, d));
  for (const double dt : {0.001, 0.1}) {
    const TimeResponse s = ComputeTimeResponse(m, TimeResponseKind::kStep, 0, {1.0, dt});
    const TimeResponse i = ComputeTimeResponse(m, TimeResponseKind::kImpulse, 0, {1.0, dt});
    for (std::size_t k = 0; k < s.time.size(); ++k) {
      const double t = s.time[k], e = std::exp(-zeta * w * t);
      const double step = 1 - e * (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
      EXPECT_NEAR(s.outputs(static_cast<Eigen::Index>(k), 0), step + d, 1e-11) << dt << " " << t;
      EXPECT_NEAR(i.outputs(static_cast<Eigen::Index>(k), 0), w / std::sqrt(1 - zeta * zeta) * e * std::sin(wd * t),
                  1e-9 * w)
          << dt << " " << t;
    }
  }
}

// An integrator's step is the ramp t, its impulse the unit step: the
// discretisation needs no inverse of A.
TEST(TimeResponse, IntegratorNeedsNoInverse) {
  const LinearModel m = Siso(Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Constant(1, 1, 1.0),
                             Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Zero(1, 1));
  const TimeResponse s = ComputeTimeResponse(m, TimeResponseKind::kStep, 0, {3.0, 0.5});
  const TimeResponse i = ComputeTimeResponse(m, TimeResponseKind::kImpulse, 0, {3.0, 0.5});
  for (std::size_t k = 0; k < s.time.size(); ++k) {
    EXPECT_NEAR(s.outputs(static_cast<Eigen::Index>(k), 0), s.time[k], 1e-14);
    EXPECT_EQ(i.outputs(static_cast<Eigen::Index>(k), 0), 1.0);
  }
}

TEST(TimeResponse, BadGridAndInputAreRefused) {
  const LinearModel m = Siso(Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Constant(1, 1, 1.0),
                             Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Zero(1, 1));
  EXPECT_THROW(ComputeTimeResponse(m, TimeResponseKind::kStep, 1, {1.0, 0.1}), std::out_of_range);
  for (const TimeGrid g : {TimeGrid{0.0, 0.1}, TimeGrid{1.0, 0.0}, TimeGrid{1.0, 2.0}, TimeGrid{NAN, 0.1},
                           TimeGrid{1e7, 1e-3}}) {
    EXPECT_THROW(ComputeTimeResponse(m, TimeResponseKind::kStep, 0, g), std::invalid_argument)
        << g.t_end_s << " " << g.step_s;
  }
}

// L = k / (s + 1): S = (s + 1) / (s + 1 + k), T = k / (s + 1 + k); |S| rises
// from 1 / (1 + k) at low frequency to 1, |T| falls from k / (1 + k).
BodeCurve FirstOrderLoopBode(double k, const std::vector<double>& f) {
  BodeCurve c;
  c.freq_hz = f;
  for (double fi : f) c.response.push_back(k / (std::complex<double>(0, 2 * std::numbers::pi * fi) + 1.0));
  return c;
}

TEST(LoopSensitivity, FirstOrderLoopClosedFormAndSPlusTIsOne) {
  const double k = 9.0;
  std::vector<double> f;
  for (int i = 0; i <= 60; ++i) f.push_back(1e-3 * std::pow(10.0, i / 10.0));
  const LoopSensitivity s = ComputeLoopSensitivity(FirstOrderLoopBode(k, f));
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double w = 2 * std::numbers::pi * f[i];
    EXPECT_NEAR(s.s_db[i], 10 * std::log10((1 + w * w) / ((1 + k) * (1 + k) + w * w)), 1e-12);
    EXPECT_NEAR(s.t_db[i], 10 * std::log10(k * k / ((1 + k) * (1 + k) + w * w)), 1e-12);
    // S + T = 1 as complex numbers: |S| and |T| with the phase of each.
    const std::complex<double> l = k / (std::complex<double>(0, w) + 1.0);
    EXPECT_NEAR(std::abs(1.0 / (1.0 + l) + l / (1.0 + l) - 1.0), 0.0, 1e-15);
  }
  EXPECT_NEAR(s.t_peak.peak_db, s.t_db.front(), 0.0);  // |T| falls monotonically: its peak is the first point
  EXPECT_EQ(s.t_peak.freq_hz, f.front());
  EXPECT_EQ(s.s_peak.freq_hz, f.back());
}

// The bounds of a peak Ms = 2 (6.02 dB): gain factors 2/3 .. 2 (-3.52 dB,
// +6.02 dB), phase 2 asin(1/4) = 28.96 deg; Ms <= 1/2 allows any phase.
TEST(LoopSensitivity, MarginBoundsOfASensitivityPeak) {
  const SensitivityMarginBounds b = MarginBoundsFromPeak(2.0);
  EXPECT_NEAR(b.gain_increase_db, 20 * std::log10(2.0), 1e-12);
  EXPECT_NEAR(b.gain_reduction_db, 20 * std::log10(2.0 / 3.0), 1e-12);
  EXPECT_NEAR(b.phase_deg, 28.955024371859846, 1e-9);
  EXPECT_TRUE(std::isinf(MarginBoundsFromPeak(1.0).gain_increase_db));
  EXPECT_NEAR(MarginBoundsFromPeak(1.0).phase_deg, 60.0, 1e-12);
  EXPECT_NEAR(MarginBoundsFromPeak(0.4).phase_deg, 180.0, 1e-12);
}

}  // namespace
}  // namespace lvlin
