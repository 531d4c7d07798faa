#pragma once
// Shared helpers of the model export/import tests (messages of a refused
// file: InputErrorOf, tests/utilities/input_error.h, included here).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "lib/errors.h"
#include "lib/linear_model.h"
#include "lib/linear_model_ops.h"
#include "tests/utilities/input_error.h"
#include "tests/utilities/scratch.h"

namespace lvlin::testing {

namespace fs = std::filesystem;

/// A fresh, empty scratch folder for one test.
inline fs::path Scratch(const std::string& name) { return ScratchDir(name); }

/// True when a and b have the same shape and every entry has the same bits
/// (so -0.0 differs from 0.0 and NaN payloads would count).
inline bool BitwiseEqual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0);
}

/// A 4-state, 2-input, 3-output model whose entries are the doubles that
/// break careless text formats: 0.1, 1/3, 1e-300, the smallest subnormal,
/// -0.0, the largest double, pi, and random bit patterns over many decades.
inline LinearModel TrickyModel() {
  LinearModel m;
  m.A.resize(4, 4);
  m.B.resize(4, 2);
  m.C.resize(3, 4);
  m.D.resize(3, 2);
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> decade(-300, 300);
  for (auto* mat : {&m.A, &m.B, &m.C, &m.D})
    for (Eigen::Index k = 0; k < mat->size(); ++k) mat->data()[k] = mantissa(rng) * std::pow(10.0, decade(rng));
  m.A(0, 0) = 0.1;
  m.A(0, 1) = 1.0 / 3.0;
  m.A(1, 0) = 1e-300;
  m.A(1, 1) = std::numeric_limits<double>::denorm_min();
  m.A(2, 2) = -0.0;
  m.A(3, 3) = std::numeric_limits<double>::max();
  m.B(0, 0) = 3.141592653589793;
  m.B(1, 1) = -std::numeric_limits<double>::min();
  m.C(0, 0) = 0.0;
  m.D(2, 1) = -0.0;
  m.state_names = {"body.pitch", "body.rate.q", "nozzle.pitch", "mode01.eta"};
  m.input_names = {"piston1.cmd", "wind, gust \"1\""};  // a comma and quotes, for CSV
  m.output_names = {"imu.att.pitch", "imu.rate.q", "piston1.force"};
  m.state_units = {"rad", "rad/s", "rad", "m*sqrt(kg)"};
  m.input_units = {"m", "m/s"};
  m.output_units = {"rad", "rad/s", "N"};
  m.provenance.source = "cases/liftoff.toml";
  m.provenance.flight_time_s = 12.5;
  m.provenance.trim_residual_norm = 3.0e-11;
  m.provenance.notes = "opening gnc.piston_cmd; \u03b4 = 1e-6";  // non-ASCII survives
  return m;
}

/// TrickyModel with its largest entry moved just inside CHOLMOD's range.
inline LinearModel TrickyModelBelow1e308() {
  LinearModel m = TrickyModel();
  m.A(3, 3) = std::nextafter(1e308, 0.0);
  for (auto* mat : {&m.A, &m.B, &m.C, &m.D})
    for (Eigen::Index k = 0; k < mat->size(); ++k)
      if (std::abs(mat->data()[k]) >= 1e308) mat->data()[k] = -9.999999999999999e307;
  return m;
}

/// `m` with an operating point of tricky doubles (as TrickyModel's entries,
/// below 1e308), t_s = 47.5 and a quaternion-like x0 one longer than the
/// model's state.
inline LinearModel WithOperatingPoint(LinearModel m) {
  ModelOperatingPoint op;
  op.t_s = 47.5;
  const Eigen::Index n0 = m.num_states() + 1;
  op.x0.resize(n0);
  for (Eigen::Index i = 0; i < n0; ++i) {
    op.x0(i) = std::pow(-3.0, static_cast<double>(i)) / 7.0;
    op.x0_names.push_back("x0." + std::to_string(i + 1));
    op.x0_units.push_back(i % 2 ? "m" : "1");
  }
  if (n0 > 1) op.x0(1) = std::numeric_limits<double>::denorm_min();
  op.u0 = Eigen::VectorXd::LinSpaced(m.num_inputs(), -0.0, 1.0 / 3.0);
  if (m.num_inputs() > 0) op.u0(0) = -0.0;
  op.y0 = Eigen::VectorXd::Constant(m.num_outputs(), 0.1);
  op.residual = Eigen::VectorXd::Constant(m.num_states(), 1.29691707e-33);
  if (m.num_states() > 0) op.residual(0) = 9.80665;
  m.operating_point = op;
  return m;
}

/// Expects every number, name, unit and provenance field of b to equal a's.
inline void ExpectSameModel(const LinearModel& a, const LinearModel& b, bool with_provenance = true) {
  EXPECT_TRUE(BitwiseEqual(a.A, b.A)) << "A\n" << b.A;
  EXPECT_TRUE(BitwiseEqual(a.B, b.B)) << "B\n" << b.B;
  EXPECT_TRUE(BitwiseEqual(a.C, b.C)) << "C\n" << b.C;
  EXPECT_TRUE(BitwiseEqual(a.D, b.D)) << "D\n" << b.D;
  EXPECT_EQ(a.state_names, b.state_names);
  EXPECT_EQ(a.input_names, b.input_names);
  EXPECT_EQ(a.output_names, b.output_names);
  EXPECT_EQ(a.state_units, b.state_units);
  EXPECT_EQ(a.input_units, b.input_units);
  EXPECT_EQ(a.output_units, b.output_units);
  ASSERT_EQ(a.operating_point.has_value(), b.operating_point.has_value());
  if (a.operating_point) {
    const ModelOperatingPoint &p = *a.operating_point, &q = *b.operating_point;
    EXPECT_TRUE(BitwiseEqual(Eigen::MatrixXd::Constant(1, 1, p.t_s), Eigen::MatrixXd::Constant(1, 1, q.t_s)));
    EXPECT_TRUE(BitwiseEqual(p.x0, q.x0)) << "x0\n" << q.x0;
    EXPECT_TRUE(BitwiseEqual(p.u0, q.u0)) << "u0\n" << q.u0;
    EXPECT_TRUE(BitwiseEqual(p.y0, q.y0)) << "y0\n" << q.y0;
    EXPECT_TRUE(BitwiseEqual(p.residual, q.residual)) << "residual\n" << q.residual;
    EXPECT_EQ(p.x0_names, q.x0_names);
    EXPECT_EQ(p.x0_units, q.x0_units);
  }
  if (!with_provenance) return;
  EXPECT_EQ(a.provenance.source, b.provenance.source);
  EXPECT_EQ(a.provenance.notes, b.provenance.notes);
  EXPECT_EQ(a.provenance.lvlin_version, b.provenance.lvlin_version);
  auto same = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
  EXPECT_TRUE(same(a.provenance.flight_time_s, b.provenance.flight_time_s));
  EXPECT_TRUE(same(a.provenance.trim_residual_norm, b.provenance.trim_residual_norm));
}

/// A static gain (no state) 2 inputs -> 1 output: n = 0 edge case.
inline LinearModel StaticGain() {
  LinearModel m;
  m.A.resize(0, 0);
  m.B.resize(0, 2);
  m.C.resize(1, 0);
  m.D = Eigen::MatrixXd{{0.5, -2.0}};
  FillDefaultNames(m);
  return m;
}

}  // namespace lvlin::testing
