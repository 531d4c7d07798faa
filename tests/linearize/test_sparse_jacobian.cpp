// Coloured (Curtis-Powell-Reid) central differences against the dense ones:
// a block-diagonal system with a known colour count, the launcher plant, a
// pattern with a missing entry (the safety check), and Linearize's option.

#include <gtest/gtest.h>

#include <cmath>

#include "linearize/linearize.h"
#include "linearize/sparse_jacobian.h"
#include "linearize/trim.h"
#include "models/launch_vehicle_plant.h"
#include "tests/utilities/test_vehicle.h"
#include "tests/utilities/matrix_near.h"

namespace lvlin {
namespace {

// K nonlinear blocks of 3 states, each block's dynamics dense in its own
// states; input u1 drives the first state of every block; y1 = x1^2 + u1,
// y2 = sin(x_last). Column intersection graph: each block a triangle, u1
// adjacent to everything, so exactly 3 + 1 = 4 colours.
class BlockDiagonalSystem : public System {
 public:
  explicit BlockDiagonalSystem(int blocks) : k_(blocks) {
    for (int i = 0; i < 3 * k_; ++i) specs_.push_back({"x" + std::to_string(i + 1), "m", "state"});
    u_ = reg_.Add("u1", "m");
    y1_ = reg_.Add("y1", "m");
    y2_ = reg_.Add("y2", "m");
  }
  int num_states() const override { return 3 * k_; }
  int num_tangent() const override { return 3 * k_; }
  const std::vector<SignalSpec>& tangent_specs() const override { return specs_; }
  Eigen::VectorXd tangent_scale(const Eigen::VectorXd& x) const override {
    return Eigen::VectorXd::Constant(x.size(), 0.5);
  }
  const SignalRegistry& signals() const override { return reg_; }
  void Evaluate(double, const Eigen::VectorXd& x, const SignalInjection* inj, SignalValues* v,
                Eigen::VectorXd* xdot) const override {
    v->Reset(reg_, inj);
    const double u = v->Route(u_, 0.3);
    xdot->resize(3 * k_);
    for (int b = 0; b < k_; ++b) {
      const double a = x[3 * b], c = x[3 * b + 1], d = x[3 * b + 2];
      const double w = 1.0 + 0.1 * b;
      (*xdot)[3 * b] = -w * a + std::sin(c) * d + u * (1.0 + 0.01 * b);
      (*xdot)[3 * b + 1] = a * a - c + 0.5 * std::cos(d);
      (*xdot)[3 * b + 2] = -a * c * d - 2.0 * d + std::exp(0.1 * c);
    }
    v->Route(y1_, x[0] * x[0] + u);
    v->Route(y2_, std::sin(x[3 * k_ - 1]));
  }

 private:
  int k_;
  std::vector<SignalSpec> specs_;
  SignalRegistry reg_;
  int u_, y1_, y2_;
};

JacobianPattern PatternOf(const std::vector<std::vector<int>>& cols, int rows) {
  JacobianPattern p;
  p.rows = rows;
  p.cols = static_cast<int>(cols.size());
  p.column_rows = cols;
  return p;
}

TEST(CurtisPowellReid, KnownColourCounts) {
  // Diagonal: 1 colour; tridiagonal: 3; full: n; singletons kept apart.
  std::vector<std::vector<int>> diag, tri, full;
  for (int c = 0; c < 10; ++c) {
    diag.push_back({c});
    std::vector<int> t;
    for (int r = std::max(0, c - 1); r <= std::min(9, c + 1); ++r) t.push_back(r);
    tri.push_back(t);
    full.push_back({0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
  }
  EXPECT_EQ(CurtisPowellReidColouring(PatternOf(diag, 10)).num_colours(), 1);
  EXPECT_EQ(CurtisPowellReidColouring(PatternOf(tri, 10)).num_colours(), 3);
  EXPECT_EQ(CurtisPowellReidColouring(PatternOf(full, 10)).num_colours(), 10);
  const ColumnColouring s = CurtisPowellReidColouring(PatternOf(diag, 10), {2, 7});
  EXPECT_EQ(s.num_colours(), 3);
  EXPECT_EQ(s.columns_of_colour[s.colour_of_column[2]], std::vector<int>{2});
  EXPECT_EQ(s.columns_of_colour[s.colour_of_column[7]], std::vector<int>{7});
  // Valid: no two columns of a colour share a row.
  const ColumnColouring t = CurtisPowellReidColouring(PatternOf(tri, 10));
  for (int a = 0; a < 10; ++a)
    for (int b = a + 1; b < 10; ++b)
      if (t.colour_of_column[a] == t.colour_of_column[b]) {
        EXPECT_GT(b - a, 2);
      }
  EXPECT_THROW(CurtisPowellReidColouring(PatternOf(diag, 10), {10}), std::invalid_argument);
}

TEST(SparseJacobian, BlockDiagonalSystemFourColoursSameJacobianTenEvaluations) {
  const int blocks = 40;  // 120 states
  const BlockDiagonalSystem sys(blocks);
  OperatingPoint pt;
  pt.x = Eigen::VectorXd::LinSpaced(3 * blocks, 0.1, 0.9);
  const SignalRegistry& reg = sys.signals();
  const TangentSpaceModel model(sys, pt, {*reg.Find("u1")}, {*reg.Find("y1"), *reg.Find("y2")}, {});
  long probe_evals = 0;
  const JacobianPattern pattern = ProbeJacobianPattern(model, {}, &probe_evals);
  EXPECT_EQ(probe_evals, 2 * (3 * blocks + 1 + 1));  // x0 and one random point
  EXPECT_EQ(pattern.rows, 3 * blocks + 2);
  EXPECT_EQ(pattern.nonzeros(), 9L * blocks + blocks + 3);  // blocks, u1 column, y1, y2
  const SparseJacobianResult sparse = ColouredCentralDifferenceJacobians(model, pattern);
  EXPECT_EQ(sparse.num_colours, 4);
  EXPECT_TRUE(sparse.safety_check_passed);
  EXPECT_FALSE(sparse.fell_back_to_dense);
  EXPECT_EQ(sparse.evaluations, 2 * sparse.num_colours + 2);
  EXPECT_LE(sparse.evaluations, 2 * (sparse.num_colours + 1));
  EXPECT_EQ(sparse.dense_evaluations, 2 * (3 * blocks + 1));
  const TangentJacobians dense = CentralDifferenceJacobians(model);
  EXPECT_MATRIX_RELATIVE_NEAR(sparse.jacobians.A, dense.A, 1e-9);
  EXPECT_MATRIX_RELATIVE_NEAR(sparse.jacobians.B, dense.B, 1e-9);
  EXPECT_MATRIX_RELATIVE_NEAR(sparse.jacobians.C, dense.C, 1e-9);
  EXPECT_MATRIX_RELATIVE_NEAR(sparse.jacobians.D, dense.D, 1e-9);
  // And the closed form of one block entry: d(xdot_3)/d(x_1) = -x_2 x_3.
  EXPECT_NEAR(sparse.jacobians.A(2, 0), -pt.x[1] * pt.x[2], 1e-9);
}

TEST(SparseJacobian, AMissingPatternEntryFailsTheSafetyCheckAndFallsBackToDense) {
  const BlockDiagonalSystem sys(10);
  OperatingPoint pt;
  pt.x = Eigen::VectorXd::LinSpaced(30, 0.1, 0.9);
  const SignalRegistry& reg = sys.signals();
  const TangentSpaceModel model(sys, pt, {*reg.Find("u1")}, {*reg.Find("y1")}, {});
  JacobianPattern pattern = ProbeJacobianPattern(model);
  // Drop d(xdot_2)/d(x_1) = 2 x_1 (row 1, column 0).
  auto& col0 = pattern.column_rows[0];
  col0.erase(std::find(col0.begin(), col0.end(), 1));
  const SparseJacobianResult r = ColouredCentralDifferenceJacobians(model, pattern);
  EXPECT_FALSE(r.safety_check_passed);
  EXPECT_TRUE(r.fell_back_to_dense);
  EXPECT_GT(r.safety_check_ratio, 1.0);
  const TangentJacobians dense = CentralDifferenceJacobians(model);
  EXPECT_EQ(r.jacobians.A, dense.A);
  EXPECT_NE(r.note.find("safety check"), std::string::npos);
}

TEST(SparseJacobian, WrongPatternSizeIsRejected) {
  const BlockDiagonalSystem sys(2);
  OperatingPoint pt;
  pt.x = Eigen::VectorXd::Constant(6, 0.2);
  const TangentSpaceModel model(sys, pt, {}, {}, {});
  EXPECT_THROW(ColouredCentralDifferenceJacobians(model, PatternOf({{0}}, 1)), std::invalid_argument);
}

// The launcher plant (quaternion attitude: manifold columns coloured alone)
// in flight (250 m/s at 5 km, where the model is smooth; at rest in calm air
// the aerodynamic force |V| (v, w) is only C1 and the safety check rightly
// refuses the coloured differences), GNC open: the coloured Jacobian equals
// the dense one.
TEST(SparseJacobian, LauncherPlantSameJacobianAsDenseWithFewerEvaluations) {
  VehicleCase c = testing::TestVehicle();
  c.initial.position = {5000, 0, 0};
  c.initial.velocity = {250, 0, 0};
  c.gnc.pitch_programme = Table1D::Constant(0);
  const LaunchVehiclePlant plant(c);
  OperatingPoint pt;
  pt.t = 20.0;
  pt.x = plant.InitialState();
  const SignalRegistry& reg = plant.signals();
  const std::vector<int> in = reg.Resolve("gnc.piston_cmd");
  const std::vector<int> out = {*reg.Find("nozzle.pitch"), *reg.Find("nozzle.yaw"),
                                *reg.Find("piston1.force"), *reg.Find("body.rate.q")};
  const TangentSpaceModel model(plant, pt, in, out, reg.Resolve("gnc.piston_cmd"));
  const JacobianPattern pattern = ProbeJacobianPattern(model);
  const SparseJacobianResult sparse = ColouredCentralDifferenceJacobians(model, pattern);
  const TangentJacobians dense = CentralDifferenceJacobians(model);
  EXPECT_TRUE(sparse.safety_check_passed) << sparse.note;
  EXPECT_LT(sparse.num_colours, plant.num_tangent() + static_cast<int>(in.size()));
  EXPECT_LE(sparse.evaluations, 2 * (sparse.num_colours + 1));
  const Eigen::VectorXd s = model.tangent_scale();
  const Eigen::MatrixXd as = s.cwiseInverse().asDiagonal() * sparse.jacobians.A * s.asDiagonal();
  const Eigen::MatrixXd ad = s.cwiseInverse().asDiagonal() * dense.A * s.asDiagonal();
  EXPECT_MATRIX_RELATIVE_NEAR(as, ad, 1e-9);
  EXPECT_MATRIX_RELATIVE_NEAR(sparse.jacobians.B, dense.B, 1e-9);
  EXPECT_MATRIX_RELATIVE_NEAR(sparse.jacobians.C, dense.C, 1e-9);
  EXPECT_MATRIX_RELATIVE_NEAR(sparse.jacobians.D, dense.D, 1e-9);
  RecordProperty("colours", sparse.num_colours);
  RecordProperty("evaluations", std::to_string(sparse.evaluations));
  RecordProperty("dense_evaluations", std::to_string(sparse.dense_evaluations));
}

TEST(SparseJacobian, LinearizeOptionUsesColouringAndReturnsThePatternForReuse) {
  const BlockDiagonalSystem sys(30);
  OperatingPoint pt;
  pt.x = Eigen::VectorXd::LinSpaced(90, 0.1, 0.9);
  LinearizationRequest req;
  req.inputs = {"u1"};
  req.outputs = {"y1", "y2"};
  const TaylorApproximation dense = FirstOrderTaylorApproximation(sys, pt, req);
  LinearizeOptions opt;
  opt.jacobian_method = JacobianMethod::kColoured;
  const TaylorApproximation first = FirstOrderTaylorApproximation(sys, pt, req, opt);
  ASSERT_NE(first.jacobian_pattern, nullptr);
  EXPECT_EQ(first.jacobian_colours, 4);
  EXPECT_MATRIX_RELATIVE_NEAR(first.model.A, dense.model.A, 1e-9);
  EXPECT_MATRIX_RELATIVE_NEAR(first.model.D, dense.model.D, 1e-9);
  EXPECT_NE(first.model.provenance.notes.find("Curtis-Powell-Reid"), std::string::npos);
  // Reusing the pattern: 1 evaluation at the point + 2 per colour + 2 for the check.
  opt.jacobian_pattern = first.jacobian_pattern;
  const TaylorApproximation again = FirstOrderTaylorApproximation(sys, pt, req, opt);
  EXPECT_EQ(again.evaluations, 1 + 2 * 4 + 2);
  EXPECT_LT(again.evaluations, dense.evaluations / 10);
  EXPECT_EQ(again.model.A, first.model.A);
}

}  // namespace
}  // namespace lvlin
