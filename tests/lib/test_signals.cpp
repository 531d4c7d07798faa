#include <gtest/gtest.h>

#include "lib/errors.h"
#include "lib/signals.h"
#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

TEST(Signals, RouteAppliesOpeningAndPerturbation) {
  SignalRegistry reg;
  const int a = reg.Add("piston1.cmd", "m");
  const int b = reg.Add("piston2.cmd", "m");
  reg.AddGroup("gnc.piston_cmd", {a, b});
  SignalInjection inj = SignalInjection::None(reg);
  inj.opened[a] = 1;
  inj.opened_value[a] = 0.25;
  inj.delta[b] = 1e-3;
  SignalValues v;
  v.Reset(reg, &inj);
  EXPECT_EQ(v.Route(a, 7.0), 0.25);
  EXPECT_EQ(v.computed(a), 7.0);
  EXPECT_DOUBLE_EQ(v.Route(b, 2.0), 2.001);
  EXPECT_EQ(reg.Resolve("gnc.piston_cmd"), (std::vector<int>{a, b}));
}

TEST(Signals, UnknownNameSuggestsClosest) {
  SignalRegistry reg;
  reg.Add("piston1.cmd", "m");
  reg.Add("nozzle.yaw", "rad");
  EXPECT_EQ(testing::InputErrorOf([&] { reg.Resolve("piston1.cdm"); }),
            "unknown signal 'piston1.cdm'; closest known: piston1.cmd nozzle.yaw");
}

}  // namespace
}  // namespace lvlin
