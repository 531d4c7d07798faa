// The plant-side options validate themselves (lib/option_check.h): the
// defaults pass, a bad field is named with its value, and the functions that
// take the options refuse them first with std::invalid_argument naming the
// function.

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "lib/modal_data.h"
#include "models/modal_interpolation.h"
#include "models/simulation.h"
#include "tests/linearize/toy_systems.h"
#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

using testing::AffineSystem;
using testing::InvalidArgumentOf;

TEST(OptionsValidate, SimulationOptionsCheckTheDormandPrinceControls) {
  EXPECT_EQ(SimulationOptions{}.Validate(), "");
  SimulationOptions o;
  o.rel_tol = 0;
  EXPECT_EQ(o.Validate(), "rel_tol must be in (0, 1], got 0");
  o = {};
  o.abs_tol = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(o.Validate(), "abs_tol must be positive, got nan");
  o = {};
  o.min_step = 0.1;
  EXPECT_EQ(o.Validate(), "min_step (0.1 s) must not exceed max_step (0.01 s)");
  const AffineSystem sys(Eigen::MatrixXd::Constant(1, 1, -1.0), Eigen::MatrixXd::Ones(1, 1),
                         Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1), Eigen::VectorXd::Zero(1),
                         Eigen::VectorXd::Zero(1));
  EXPECT_EQ(InvalidArgumentOf([&] { Simulate(sys, Eigen::VectorXd::Zero(1), o); }),
            "Simulate: min_step (0.1 s) must not exceed max_step (0.01 s)");
  // The span and the step stay a command's input, worded by CheckSimulationOptions.
  o = {};
  o.t1 = -1;
  EXPECT_EQ(o.Validate(), "");
  EXPECT_EQ(testing::InputErrorOf([&] { Simulate(sys, Eigen::VectorXd::Zero(1), o); }),
            "t1: must exceed t0 (0 s), got -1 s");
}

TEST(OptionsValidate, MacOptionsKeepTheThresholdAFraction) {
  EXPECT_EQ(MacOptions{}.Validate(), "");
  MacOptions o;
  o.slope_length_m = 0;  // displacements alone: allowed
  EXPECT_EQ(o.Validate(), "");
  o.slope_length_m = -1;
  EXPECT_EQ(o.Validate(), "slope_length_m must be >= 0, got -1");
  o = {};
  o.min_mac = 1.5;
  EXPECT_EQ(o.Validate(), "min_mac must be in [0, 1], got 1.5");
  BendingMode mode;
  mode.displacement = Eigen::VectorXd::Ones(2);
  mode.slope = Eigen::VectorXd::Zero(2);
  EXPECT_EQ(InvalidArgumentOf([&] { MacShapeVector(mode, o); }), "MacShapeVector: min_mac must be in [0, 1], got 1.5");
  EXPECT_EQ(InvalidArgumentOf([&] { MacMatrix(ModalCondition{}, ModalCondition{}, BendingPlane::kPitch, o); }),
            "MacMatrix: min_mac must be in [0, 1], got 1.5");
  EXPECT_EQ(InvalidArgumentOf([&] { ModalInterpolator(ModalData{}, o); }),
            "ModalInterpolator: min_mac must be in [0, 1], got 1.5");
}

}  // namespace
}  // namespace lvlin
