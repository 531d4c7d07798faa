// `lvlin convert` end to end: the built command on files lvlin and other
// tools write, exit statuses, and no output folder after bad input.
#include <cstdio>

#include "lib/model_io.h"
#include "tests/lib/io_test_util.h"
#include "tests/utilities/run_lvlin.h"

namespace lvlin {
namespace {
using namespace lvlin::testing;

TEST(ConvertCommand, MatToEveryFormatWithSubsystem) {
  const fs::path dir = Scratch("cli_convert");
  WriteMat(TrickyModelBelow1e308(), dir / "in.mat");
  const fs::path out = dir / "out";
  const RunResult r = RunLvlin("convert " + (dir / "in.mat").string() + " --out " + out.string() +
                                   " --inputs piston1.cmd --outputs 3,imu.att.pitch",
                               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const LinearModel back = ImportLinearModel(out / "csv");
  EXPECT_EQ(back.input_names, (std::vector<std::string>{"piston1.cmd"}));
  EXPECT_EQ(back.output_names, (std::vector<std::string>{"piston1.force", "imu.att.pitch"}));
  const LinearModel m = TrickyModelBelow1e308();
  EXPECT_TRUE(BitwiseEqual(back.A, m.A));
  EXPECT_TRUE(BitwiseEqual(back.C.row(0), m.C.row(2)));
  EXPECT_TRUE(BitwiseEqual(ImportLinearModel(out / "model.mat").D, back.D));
}

TEST(ConvertCommand, BadInputExitsTwoAndLeavesNoFolder) {
  const fs::path dir = Scratch("cli_convert_bad");
  const fs::path out = dir / "out";
  RunResult r = RunLvlin("convert " + (dir / "none.mat").string() + " --out " + out.string(), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "lvlin: error: " + (dir / "none.mat").string() + ": no such file\n");
  WriteMat(StaticGain(), dir / "g.mat");
  r = RunLvlin("convert " + (dir / "g.mat").string() + " --out " + out.string() + " --inputs u3", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "lvlin: error: " + (dir / "g.mat").string() + ": unknown input 'u3'; closest known: u1 u2\n");
  r = RunLvlin("convert " + (dir / "g.mat").string() + " --out " + out.string() + " --outputs 2", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "lvlin: error: " + (dir / "g.mat").string() + ": output index 2 out of range 1..1\n");
  WriteMat(TrickyModel(), dir / "huge.mat");  // A(4,4) is the largest double
  r = RunLvlin("convert " + (dir / "huge.mat").string() + " --out " + out.string(), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "lvlin: error: " + (dir / "huge.mat").string() +
                       ": A(4,4) = 1.7976931348623157e+308: Matrix Market (CHOLMOD) stores only |x| < 1e308\n");
  EXPECT_FALSE(fs::exists(out));
  // Only the two input files are left: no staging folder (RunLvlin removes
  // its capture files).
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 2);
}

}  // namespace
}  // namespace lvlin
