// A TangentSpaceModel evaluated from several threads at once
// (linearize/numerical_jacobian.h, "Threads"), on the shipped lift-off case
// (cases/liftoff.toml, bending modes, slices, wind) trimmed at its flight
// time: every evaluation is the serial one bit for bit, and the count has
// every one of them.

#include <gtest/gtest.h>

#include <cstring>
#include <thread>
#include <vector>

#include "app/case_file.h"
#include "app/run_case.h"
#include "linearize/linearize.h"
#include "linearize/numerical_jacobian.h"
#include "linearize/trim.h"
#include "models/case_loader.h"
#include "models/launch_vehicle_plant.h"

namespace lvlin {
namespace {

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
