// The shipped example cases/example/pitch_loop.mat is exactly the model built
// by tests/analysis/pitch_loop_example.h (so nobody edits it by hand), and
// that model has the physics its README claims.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "lib/mat_io.h"
#include "tests/analysis/pitch_loop_example.h"

namespace lvlin {
namespace {

const std::filesystem::path kShipped =
    std::filesystem::path(LVLIN_SOURCE_DIR) / "cases/example/pitch_loop.mat";

TEST(ExampleCase, ShippedMatEqualsTheModelBuiltInCode) {
  const LinearModel built = example::PitchLoopModel();
  if (const char* w = std::getenv("LVLIN_WRITE_EXAMPLE"); w && std::string(w) == "1")
    WriteMat(built, kShipped);
  const LinearModel shipped = ReadMat(kShipped);
  // Exact equality: the file is generated, never edited.
  EXPECT_TRUE(shipped.A == built.A) << "A differs; regenerate (see cases/example/README.md)";
  EXPECT_TRUE(shipped.B == built.B);
  EXPECT_TRUE(shipped.C == built.C);
  EXPECT_TRUE(shipped.D == built.D);
  EXPECT_EQ(shipped.state_names, built.state_names);
  EXPECT_EQ(shipped.input_names, built.input_names);
  EXPECT_EQ(shipped.output_names, built.output_names);
  EXPECT_EQ(shipped.state_units, built.state_units);
  EXPECT_EQ(shipped.input_units, built.input_units);
  EXPECT_EQ(shipped.output_units, built.output_units);
  EXPECT_EQ(shipped.provenance.source, built.provenance.source);
  EXPECT_EQ(shipped.provenance.notes, built.provenance.notes);
}

TEST(ExampleCase, OpenLoopPolesAreTheDivergenceServoAndLag) {
  // Poles of the open loop: +-sqrt(mu_alpha) (aerodynamic divergence and its
  // mirror), -K_c (servo), -omega_f (sensor lag).
  const example::PitchLoopParams p;
  const LinearModel m = example::PitchLoopModel(p);
  Eigen::VectorXcd ev = m.A.eigenvalues();
  std::vector<double> re;
  for (const auto& v : ev) {
    EXPECT_NEAR(v.imag(), 0.0, 1e-12);
    re.push_back(v.real());
  }
  std::sort(re.begin(), re.end());
  EXPECT_NEAR(re[0], -p.omega_f, 1e-12);
  EXPECT_NEAR(re[1], -p.K_c, 1e-12);
  EXPECT_NEAR(re[2], -std::sqrt(p.mu_alpha), 1e-12);
  EXPECT_NEAR(re[3], std::sqrt(p.mu_alpha), 1e-12);
}

TEST(ExampleCase, LoopTransferMatchesTheClosedForm) {
  // G(gnc.feedback <- actuator.cmd) = C (jw - A)^-1 B + D equals the closed-form L.
  const LinearModel m = example::PitchLoopModel();
  for (double w : {0.0, 0.3, 1.9, 3.3, 24.0, 300.0}) {
    const Eigen::MatrixXcd jwA =
        std::complex<double>(0.0, w) * Eigen::MatrixXcd::Identity(4, 4) - m.A.cast<std::complex<double>>();
    const Eigen::VectorXcd x = jwA.partialPivLu().solve(m.B.col(0).cast<std::complex<double>>());
    const std::complex<double> g = (m.C.row(4).cast<std::complex<double>>() * x)(0) + m.D(4, 0);
    const std::complex<double> l = example::PitchLoopL(w);
    EXPECT_LT(std::abs(g - l), 1e-12 * std::abs(l)) << "w = " << w;
  }
}

TEST(ExampleCase, ClosedLoopIsStableAsG7Predicts) {
  // G7 Eqs. 56-58 (without the lag): stable iff K_A mu_c > mu_alpha and
  // 1/K_R < K_c; the 50 rad/s lag keeps it stable. Close actuator.cmd = -gnc.feedback.
  const example::PitchLoopParams p;
  ASSERT_GT(p.K_A * p.mu_c, p.mu_alpha);
  ASSERT_LT(1.0 / p.K_R, p.K_c);
  const LinearModel m = example::PitchLoopModel(p);
  const Eigen::MatrixXd Acl = m.A - m.B.col(0) * m.C.row(4);
  for (const auto& v : Acl.eigenvalues()) EXPECT_LT(v.real(), -1.0);
}

}  // namespace
}  // namespace lvlin
