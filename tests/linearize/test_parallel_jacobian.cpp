// The Jacobians on several threads (linearize/numerical_jacobian.h,
// "Threads"): the shipped lift-off case (cases/liftoff.toml, bending modes,
// slices, wind) trimmed at its flight time, linearised on 1, 2 and 3
// threads. Every Jacobian (dense, coloured with its pattern probe, Ridders)
// and the whole LinearModel are bit for bit those of the serial run, and so
// is the evaluation count; one model evaluated from several threads at once
// counts every evaluation.

#include <gtest/gtest.h>

#include <cstring>
#include <thread>
#include <vector>

#include "app/case_file.h"
#include "app/run_case.h"
#include "lib/json_io.h"
#include "linearize/linearize.h"
#include "linearize/numerical_jacobian.h"
#include "linearize/sparse_jacobian.h"
#include "linearize/trim.h"
#include "models/case_loader.h"
#include "models/launch_vehicle_plant.h"
#include "tests/utilities/test_vehicle.h"

namespace lvlin {
namespace {

constexpr int kThreadCounts[] = {2, 3};

// The lift-off case, its plant and trim point, and the case's main request:
// built once for the program.
struct Liftoff {
  CaseFile file = LoadCaseFile(std::string(LVLIN_SOURCE_DIR) + "/cases/liftoff.toml");
  LaunchVehiclePlant plant{file.vehicle};
  TrimResult trim =
      Trim(plant, file.analysis.flight_time, plant.InitialState(), LauncherTrimProblem(plant));
  LinearizationRequest request = MainRequest(file.vehicle, file.analysis);
  std::vector<int> inputs, outputs, openings;
  Liftoff() {
    const SignalRegistry& reg = plant.signals();
    inputs = ResolveSignals(reg, request.inputs, request.where, "inputs", false);
    outputs = ResolveSignals(reg, request.outputs, request.where, "outputs", true);
    openings = ResolveSignals(reg, request.openings, request.where, "openings", true);
  }
};

const Liftoff& LiftoffCase() {
  static const Liftoff c;
  return c;
}

// Same size and the same bits (so +0 and -0, or two NaNs, are told apart).
::testing::AssertionResult SameBits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << a.rows() << " x " << a.cols() << " against " << b.rows() << " x "
                                         << b.cols();
  if (a.size() > 0 && std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) != 0)
    return ::testing::AssertionFailure() << "largest difference " << (a - b).cwiseAbs().maxCoeff();
  return ::testing::AssertionSuccess();
}

void ExpectSameJacobians(const TangentJacobians& a, const TangentJacobians& b, int threads) {
  EXPECT_TRUE(SameBits(a.A, b.A)) << "A on " << threads << " threads";
  EXPECT_TRUE(SameBits(a.B, b.B)) << "B on " << threads << " threads";
  EXPECT_TRUE(SameBits(a.C, b.C)) << "C on " << threads << " threads";
  EXPECT_TRUE(SameBits(a.D, b.D)) << "D on " << threads << " threads";
  EXPECT_TRUE(SameBits(a.A_error, b.A_error)) << "A_error on " << threads << " threads";
  EXPECT_TRUE(SameBits(a.B_error, b.B_error)) << "B_error on " << threads << " threads";
  EXPECT_TRUE(SameBits(a.C_error, b.C_error)) << "C_error on " << threads << " threads";
  EXPECT_TRUE(SameBits(a.D_error, b.D_error)) << "D_error on " << threads << " threads";
  EXPECT_EQ(a.evaluations, b.evaluations) << threads << " threads";
}

// The whole Taylor approximation: the matrices and point vectors bit for
// bit, and everything else of the model (names, units, provenance with its
// notes, operating point) through its JSON form.
void ExpectSameTaylor(const TaylorApproximation& a, const TaylorApproximation& b, int threads) {
  EXPECT_TRUE(SameBits(a.model.A, b.model.A)) << "A on " << threads << " threads";
  EXPECT_TRUE(SameBits(a.model.B, b.model.B)) << "B on " << threads << " threads";
  EXPECT_TRUE(SameBits(a.model.C, b.model.C)) << "C on " << threads << " threads";
  EXPECT_TRUE(SameBits(a.model.D, b.model.D)) << "D on " << threads << " threads";
  EXPECT_TRUE(SameBits(a.f0, b.f0)) << "f0 on " << threads << " threads";
  EXPECT_TRUE(SameBits(a.u0, b.u0)) << "u0 on " << threads << " threads";
  EXPECT_TRUE(SameBits(a.y0, b.y0)) << "y0 on " << threads << " threads";
  EXPECT_EQ(LinearModelToJson(a.model), LinearModelToJson(b.model)) << threads << " threads";
  EXPECT_EQ(a.evaluations, b.evaluations) << threads << " threads";
  EXPECT_EQ(a.jacobian_colours, b.jacobian_colours) << threads << " threads";
  ASSERT_EQ(a.jacobian_pattern == nullptr, b.jacobian_pattern == nullptr);
  if (a.jacobian_pattern) {
    EXPECT_EQ(a.jacobian_pattern->column_rows, b.jacobian_pattern->column_rows) << threads << " threads";
  }
}

TEST(ParallelJacobian, DenseColumnsOfTheLiftoffCaseAreTheSerialOnesBitForBit) {
  const Liftoff& c = LiftoffCase();
  ASSERT_TRUE(c.trim.converged()) << c.trim.diagnosis;
  const TangentSpaceModel model(c.plant, c.trim.point, c.inputs, c.outputs, c.openings);
  const TangentJacobians serial = CentralDifferenceJacobians(model, 1);
  EXPECT_EQ(serial.evaluations, 2L * (model.num_tangent() + model.num_inputs()));
  EXPECT_TRUE(serial.A.allFinite());
  long count = model.evaluations();
  for (int threads : kThreadCounts) {
    const TangentJacobians parallel = CentralDifferenceJacobians(model, threads);
    ExpectSameJacobians(parallel, serial, threads);
    // The model's own count saw every evaluation of every thread.
    EXPECT_EQ(model.evaluations(), count + serial.evaluations) << threads << " threads";
    count = model.evaluations();
  }
  // A subset of columns, in an order of its own.
  const std::vector<int> states = {7, 0, model.num_tangent() - 1, 12};
  const std::vector<int> inputs = {model.num_inputs() - 1, 0};
  const TangentJacobians subset = CentralDifferenceJacobians(model, states, inputs, 1);
  for (int threads : kThreadCounts)
    ExpectSameJacobians(CentralDifferenceJacobians(model, states, inputs, threads), subset, threads);
}

TEST(ParallelJacobian, PatternProbeAndColouredDifferencesOfTheLiftoffCaseAreTheSerialOnes) {
  const Liftoff& c = LiftoffCase();
  const TangentSpaceModel model(c.plant, c.trim.point, c.inputs, c.outputs, c.openings);
  long probe_serial = 0;
  const JacobianPattern pattern = ProbeJacobianPattern(model, {}, &probe_serial, 1);
  const SparseJacobianResult serial = ColouredCentralDifferenceJacobians(model, pattern, 1);
  EXPECT_EQ(probe_serial, 2L * (model.num_tangent() + model.num_inputs() + 1));
  for (int threads : kThreadCounts) {
    long probe = 0;
    const JacobianPattern p = ProbeJacobianPattern(model, {}, &probe, threads);
    EXPECT_EQ(p.column_rows, pattern.column_rows) << threads << " threads";
    EXPECT_EQ(probe, probe_serial) << threads << " threads";
    const SparseJacobianResult r = ColouredCentralDifferenceJacobians(model, pattern, threads);
    ExpectSameJacobians(r.jacobians, serial.jacobians, threads);
    EXPECT_EQ(r.num_colours, serial.num_colours);
    EXPECT_EQ(r.evaluations, serial.evaluations);
    EXPECT_EQ(r.safety_check_passed, serial.safety_check_passed);
    EXPECT_EQ(r.safety_check_ratio, serial.safety_check_ratio);
    EXPECT_EQ(r.fell_back_to_dense, serial.fell_back_to_dense);
    EXPECT_EQ(r.note, serial.note);
  }
  RecordProperty("colours", serial.num_colours);
  RecordProperty("safety_check_passed", serial.safety_check_passed ? "true" : "false");
}

// In flight (250 m/s at 5 km, where the safety check accepts the coloured
// differences, tests/linearize/test_sparse_jacobian.cpp): the colour groups
// themselves, not the dense fallback, on several threads.
TEST(ParallelJacobian, ColourGroupsInFlightAreTheSerialOnes) {
  VehicleCase v = testing::TestVehicle();
  v.initial.position = {5000, 0, 0};
  v.initial.velocity = {250, 0, 0};
  v.gnc.pitch_programme = Table1D::Constant(0);
  const LaunchVehiclePlant plant(v);
  OperatingPoint pt;
  pt.t = 20.0;
  pt.x = plant.InitialState();
  const SignalRegistry& reg = plant.signals();
  const std::vector<int> out = {*reg.Find("nozzle.pitch"), *reg.Find("nozzle.yaw"), *reg.Find("piston1.force"),
                                *reg.Find("body.rate.q")};
  const TangentSpaceModel model(plant, pt, reg.Resolve("gnc.piston_cmd"), out, reg.Resolve("gnc.piston_cmd"));
  const JacobianPattern pattern = ProbeJacobianPattern(model);
  const SparseJacobianResult serial = ColouredCentralDifferenceJacobians(model, pattern, 1);
  ASSERT_TRUE(serial.safety_check_passed) << serial.note;
  EXPECT_EQ(serial.evaluations, 2L * serial.num_colours + 2);
  for (int threads : kThreadCounts) {
    const SparseJacobianResult r = ColouredCentralDifferenceJacobians(model, pattern, threads);
    ExpectSameJacobians(r.jacobians, serial.jacobians, threads);
    EXPECT_EQ(r.safety_check_ratio, serial.safety_check_ratio);
    EXPECT_EQ(r.note, serial.note);
  }
  // Ridders, column by column, likewise (its error estimates too).
  const TangentJacobians ridders = RiddersJacobians(model, {}, 1);
  for (int threads : kThreadCounts) ExpectSameJacobians(RiddersJacobians(model, {}, threads), ridders, threads);
}

TEST(ParallelJacobian, LiftoffLinearModelIsTheSerialOneBitForBitDenseAndColoured) {
  const Liftoff& c = LiftoffCase();
  for (JacobianMethod method : {JacobianMethod::kDense, JacobianMethod::kColoured}) {
    SCOPED_TRACE(method == JacobianMethod::kDense ? "dense" : "coloured");
    LinearizeOptions o;
    o.jacobian_method = method;
    o.threads = 1;
    const TaylorApproximation serial = FirstOrderTaylorApproximation(c.plant, c.trim.point, c.request, o);
    EXPECT_EQ(serial.model.num_states(), c.plant.num_tangent());
    for (int threads : kThreadCounts) {
      o.threads = threads;
      ExpectSameTaylor(FirstOrderTaylorApproximation(c.plant, c.trim.point, c.request, o), serial, threads);
    }
    // 0: every core.
    o.threads = 0;
    ExpectSameTaylor(FirstOrderTaylorApproximation(c.plant, c.trim.point, c.request, o), serial, 0);
  }
}

// One model evaluated from several threads at once: each evaluation is its
// own (the values at a perturbation do not depend on what runs beside it)
// and the count has every one of them.
TEST(ParallelJacobian, OneModelEvaluatedFromSeveralThreadsCountsEveryEvaluation) {
  const Liftoff& c = LiftoffCase();
  const TangentSpaceModel model(c.plant, c.trim.point, c.inputs, c.outputs, c.openings);
  const int nt = model.num_tangent(), m = model.num_inputs();
  const int per_thread = 20, workers = 3;
  auto perturbation = [&](int k) {
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(nt);
    dx[k % nt] = 1e-3 * model.tangent_scale()[k % nt];
    return dx;
  };
  std::vector<Eigen::VectorXd> serial(per_thread);
  for (int k = 0; k < per_thread; ++k) {
    Eigen::VectorXd y;
    model.EvaluateAmbient(perturbation(k), Eigen::VectorXd::Zero(m), &serial[static_cast<std::size_t>(k)], &y);
  }
  const long before = model.evaluations();
  std::vector<std::vector<Eigen::VectorXd>> got(workers, std::vector<Eigen::VectorXd>(per_thread));
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w)
    pool.emplace_back([&, w] {
      for (int k = 0; k < per_thread; ++k) {
        Eigen::VectorXd y;
        model.EvaluateAmbient(perturbation(k), Eigen::VectorXd::Zero(m),
                              &got[static_cast<std::size_t>(w)][static_cast<std::size_t>(k)], &y);
      }
    });
  for (std::thread& t : pool) t.join();
  EXPECT_EQ(model.evaluations(), before + static_cast<long>(workers) * per_thread);
  for (int w = 0; w < workers; ++w)
    for (int k = 0; k < per_thread; ++k)
      EXPECT_TRUE(SameBits(got[static_cast<std::size_t>(w)][static_cast<std::size_t>(k)],
                           serial[static_cast<std::size_t>(k)]))
          << "thread " << w << ", evaluation " << k;
}

}  // namespace
}  // namespace lvlin
