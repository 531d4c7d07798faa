// The campaign options validate themselves (lib/option_check.h): the
// defaults pass, a bad field is named with its value, and the pipelines
// refuse them first with std::invalid_argument naming the pipeline.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "app/case_file.h"
#include "app/montecarlo.h"
#include "app/sweep.h"
#include "tests/utilities/input_error.h"
#include "tests/utilities/scratch.h"

namespace lvlin {
namespace {

using testing::InvalidArgumentOf;

TEST(OptionsValidate, MonteCarloOptionsCheckJobsAndShard) {
  EXPECT_EQ(MonteCarloOptions{}.Validate(), "");
  MonteCarloOptions o;
  o.jobs = -2;
  EXPECT_EQ(o.Validate(), "jobs must be >= 0, got -2");
  o = {};
  o.shard = {3, 2};
  EXPECT_EQ(o.Validate(), "shard.index must be in [1, 2], got 3");
  o = {};
  o.shard = {1, 0};
  EXPECT_EQ(o.Validate(), "shard.count must be >= 1, got 0");
  // Refused before the case is looked at (an empty case would be refused too).
  EXPECT_EQ(InvalidArgumentOf([&] { PlanCampaign(CaseFile{}, o, testing::ScratchDir("mc_options")); }),
            "PlanCampaign: shard.count must be >= 1, got 0");
  // --samples and --sample stay InputErrors of the command (EffectiveRequest).
  o = {};
  o.samples = 0;
  EXPECT_EQ(o.Validate(), "");
}

TEST(OptionsValidate, SweepOptionsCheckJobs) {
  EXPECT_EQ(SweepOptions{}.Validate(), "");
  SweepOptions o;
  o.jobs = -1;
  EXPECT_EQ(o.Validate(), "jobs must be >= 0, got -1");
  EXPECT_EQ(InvalidArgumentOf([&] { RunSweep(CaseFile{}, o); }), "RunSweep: jobs must be >= 0, got -1");
  EXPECT_EQ(InvalidArgumentOf([&] { WriteSweepOutput(SweepResult{}, CaseFile{}, testing::ScratchDir("sweep_options"), o); }),
            "WriteSweepOutput: jobs must be >= 0, got -1");
}

}  // namespace
}  // namespace lvlin
