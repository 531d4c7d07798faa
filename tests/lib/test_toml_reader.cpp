// TOML reader: every error names file, line and dotted key (exact text).
#include <gtest/gtest.h>

#include "lib/errors.h"
#include "tests/utilities/input_error.h"
#include "lib/toml_reader.h"

namespace lvlin {
namespace {

using testing::InputErrorOf;

constexpr const char* kText = R"(name = "demo"
[mass]
mass_kg = 137000
station_m = 12.5
inertia_kg_m2 = [[1, 0, 0], [0, 2, 0], [0, 0, 3]]
time_s = [0, 10,
          20]
flag = true
kind = "table"

[[loop]]
input = "a"
[[loop]]
input = "b"
)";

TEST(TomlReader, ReadsValuesWithDefaults) {
  const TomlDocument doc = TomlDocument::Parse(kText, "c.toml");
  const TomlTable root = doc.root();
  EXPECT_EQ(root.String("name"), "demo");
  const TomlTable mass = root.Table("mass");
  EXPECT_EQ(mass.Number("mass_kg", NumberRule::kPositive), 137000.0);  // integer accepted
  EXPECT_EQ(mass.Number("station_m"), 12.5);
  EXPECT_EQ(mass.Number("absent_m", 4.0), 4.0);
  EXPECT_TRUE(mass.Bool("flag"));
  EXPECT_EQ(mass.Choice("kind", {"table", "csv"}, "csv"), "table");
  std::vector<int> lines;
  EXPECT_EQ(mass.NumberArray("time_s", NumberRule::kNonNegative, &lines),
            (std::vector<double>{0, 10, 20}));
  EXPECT_EQ(lines, (std::vector<int>{6, 6, 7}));
  EXPECT_EQ(mass.NumberMatrix("inertia_kg_m2", 3, 3), Eigen::Matrix3d(Eigen::Vector3d(1, 2, 3).asDiagonal()));
  const auto loops = root.TableArray("loop");
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_EQ(loops[0].String("input"), "a");
  EXPECT_EQ(InputErrorOf([&] { doc.RejectUnknownKeys(); }), "c.toml:14: loop[1].input: unknown key");
  EXPECT_EQ(loops[1].String("input"), "b");
  EXPECT_EQ(loops[1].path(), "loop[1]");
  EXPECT_NO_THROW(doc.RejectUnknownKeys());
}

TEST(TomlReader, ErrorsNameFileLineAndKey) {
  const TomlDocument doc = TomlDocument::Parse(kText, "c.toml");
  const TomlTable mass = doc.root().Table("mass");
  EXPECT_EQ(InputErrorOf([&] { mass.Number("mass"); }),
            "c.toml:2: mass.mass: missing required key");
  EXPECT_EQ(InputErrorOf([&] { mass.Number("masskg"); }),
            "c.toml:2: mass.masskg: missing required key; is 'mass_kg' on line 3 meant to be 'masskg'?");
  EXPECT_EQ(InputErrorOf([&] { mass.Number("kind"); }),
            "c.toml:9: mass.kind: expected a number, got a string");
  EXPECT_EQ(InputErrorOf([&] { mass.Number("station_m", NumberRule::kNonNegative); }), "no InputError");
  EXPECT_EQ(InputErrorOf([&] { mass.String("mass_kg"); }),
            "c.toml:3: mass.mass_kg: expected a string, got an integer");
  EXPECT_EQ(InputErrorOf([&] { mass.NumberMatrix("inertia_kg_m2", 2, 3); }),
            "c.toml:5: mass.inertia_kg_m2: expected a 2 x 3 matrix (array of rows), got 3 rows");
  EXPECT_EQ(InputErrorOf([&] { mass.Choice("kind", {"csv", "inline"}, "csv"); }),
            "c.toml:9: mass.kind: must be one of csv, inline, got 'table'");
  EXPECT_EQ(InputErrorOf([&] { doc.root().Table("name"); }),
            "c.toml:1: name: expected a table, got a string");
}

TEST(TomlReader, NumberRules) {
  const TomlDocument doc = TomlDocument::Parse("a = -3\nb = nan\nc = 1.5\nd = [1, -2]\n", "r.toml");
  const TomlTable t = doc.root();
  EXPECT_EQ(InputErrorOf([&] { t.Number("a", NumberRule::kPositive); }),
            "r.toml:1: a: must be positive, got -3");
  EXPECT_EQ(InputErrorOf([&] { t.Number("a", NumberRule::kNonNegative); }),
            "r.toml:1: a: must be non-negative, got -3");
  EXPECT_EQ(InputErrorOf([&] { t.Number("b"); }), "r.toml:2: b: must be finite, got nan");
  EXPECT_EQ(InputErrorOf([&] { t.Number("c", NumberRule::kUnitInterval); }),
            "r.toml:3: c: must be in [0, 1], got 1.5");
  EXPECT_EQ(InputErrorOf([&] { t.NumberArray("d", NumberRule::kPositive); }),
            "r.toml:4: d: must be positive, got -2");
  EXPECT_EQ(InputErrorOf([&] { t.Integer("c"); }), "r.toml:3: c: expected an integer, got a number");
}

TEST(TomlReader, SyntaxErrorGivesLine) {
  EXPECT_EQ(InputErrorOf([] { TomlDocument::Parse("a = 1\nb = = 2\n", "s.toml"); }).substr(0, 40),
            "s.toml:2: TOML syntax error (column 5): ");
  EXPECT_EQ(InputErrorOf([] { TomlDocument::Load("/nonexistent/x.toml", "x.toml"); }),
            "x.toml: cannot open case file");
  EXPECT_EQ(InputErrorOf([] { TomlDocument::Load(std::string(LVLIN_SOURCE_DIR) + "/cases", "cases"); }),
            "cases: is a folder, not a case file");
}

TEST(TomlReader, UnknownKeysSuggestClosestKnownKey) {
  const TomlDocument doc = TomlDocument::Parse(
      "[nozzle]\nmass_kg = 1\nstifness_Nm_rad = 2\n[extra]\nx = 1\n", "u.toml");
  const TomlTable n = doc.root().Table("nozzle");
  n.Number("mass_kg");
  n.Number("stiffness_Nm_rad", 0.0);  // looked up (absent): becomes known
  EXPECT_EQ(InputErrorOf([&] { doc.RejectUnknownKeys(); }),
            "u.toml:3: nozzle.stifness_Nm_rad: unknown key; did you mean 'stiffness_Nm_rad'?");
  n.MarkKnown("stifness_Nm_rad");
  EXPECT_EQ(InputErrorOf([&] { doc.RejectUnknownKeys(); }),
            "u.toml:4: extra: unknown key; known keys here: nozzle");
}

// Text nested `depth` levels: `x = `, `open` repeated, a value, `close` repeated.
std::string Nested(const std::string& open, const std::string& value, const std::string& close, int depth) {
  std::string s = "x = ";
  for (int i = 0; i < depth; ++i) s += open;
  s += value;
  for (int i = 0; i < depth; ++i) s += close;
  return s + "\n";
}

TEST(TomlReader, NestingDeeperThan100LevelsIsRefusedBeforeParsing) {
  EXPECT_EQ(InputErrorOf([] { TomlDocument::Parse(Nested("[", "1", "]", 100), "n.toml"); }), "no InputError");
  EXPECT_EQ(InputErrorOf([] { TomlDocument::Parse("a = 1\n" + Nested("[", "1", "]", 101), "n.toml"); }),
            "n.toml:2: nesting deeper than 100 levels");
  // 100000 '[' (toml++ recurses into each), inline tables, dotted keys and
  // table headers (each component a table).
  EXPECT_EQ(InputErrorOf([] { TomlDocument::Parse("x = " + std::string(100000, '['), "n.toml"); }),
            "n.toml:1: nesting deeper than 100 levels");
  EXPECT_EQ(InputErrorOf([] { TomlDocument::Parse("# c\n" + std::string(100000, '['), "n.toml"); }),
            "n.toml:2: nesting deeper than 100 levels");
  EXPECT_EQ(InputErrorOf([] { TomlDocument::Parse(Nested("{a=", "1", "}", 100), "n.toml"); }), "no InputError");
  EXPECT_EQ(InputErrorOf([] { TomlDocument::Parse(Nested("{a=", "1", "}", 101), "n.toml"); }),
            "n.toml:1: nesting deeper than 100 levels");
  EXPECT_EQ(InputErrorOf([] { TomlDocument::Parse(Nested("{ a = [", "1", "]}", 51), "n.toml"); }),
            "n.toml:1: nesting deeper than 100 levels");
  std::string dotted;
  for (int i = 0; i < 100000; ++i) dotted += "a.";
  EXPECT_EQ(InputErrorOf([&] { TomlDocument::Parse(dotted + "b = 1\n", "n.toml"); }),
            "n.toml:1: nesting deeper than 100 levels");
  EXPECT_EQ(InputErrorOf([&] { TomlDocument::Parse("[" + dotted + "b]\n", "n.toml"); }),
            "n.toml:1: nesting deeper than 100 levels");
  EXPECT_EQ(InputErrorOf([&] { TomlDocument::Parse("x = {" + dotted + "b = 1}\n", "n.toml"); }),
            "n.toml:1: nesting deeper than 100 levels");
  // A header's components and a dotted key under it add up: a header of 50
  // dots is 51 levels, a key of 48 dots under it 99, one of 50 dots 101.
  std::string fifty;
  for (int i = 0; i < 50; ++i) fifty += "a.";
  EXPECT_EQ(InputErrorOf([&] { TomlDocument::Parse("[" + fifty + "b]\n" + fifty.substr(4) + "c = 1\n", "n.toml"); }),
            "no InputError");
  EXPECT_EQ(InputErrorOf([&] { TomlDocument::Parse("[" + fifty + "b]\n" + fifty + "c = 1\n", "n.toml"); }),
            "n.toml:2: nesting deeper than 100 levels");
  // Brackets, braces and dots in strings and comments do not count, nor do
  // the dots of numbers; the lines of multi-line strings do.
  const std::string many(1000, '[');
  std::string floats;
  for (int i = 0; i < 200; ++i) floats += "1.5, ";
  const std::string text = "a = \"" + many + "\\\"" + many + "\"\n" +   // 1
                           "b = '" + many + "'  # " + many + "\n" +     // 2
                           "c = \"\"\"\n" + many + "\\\n\"\"\"\n" +     // 3-5
                           "d = '''\n" + many + "'''\n" +              // 6-7
                           "e = [" + floats + "{f.g = 3.5}]\n" +       // 8
                           "\"h.i.j\" = {k = 1979-05-27T07:32:00.999}\n";  // 9
  EXPECT_EQ(InputErrorOf([&] { TomlDocument::Parse(text, "n.toml"); }), "no InputError");
  EXPECT_EQ(InputErrorOf([&] { TomlDocument::Parse(text + Nested("[", "1", "]", 101), "n.toml"); }),
            "n.toml:10: nesting deeper than 100 levels");
}

TEST(TomlReader, OnlyTheFirstUnknownKeyIsDiagnosed) {
  // 20000 unknown keys: the first by line is reported, its suggestion alone
  // computed (not one message per key).
  std::string text = "[t]\nzz_last = 1\n";
  for (int i = 0; i < 20000; ++i) text += "k" + std::to_string(i) + "_unknown = 1\n";
  text = "[t]\nmass_kq = 2\n" + text.substr(4);
  const TomlDocument doc = TomlDocument::Parse(text, "u.toml");
  const TomlTable t = doc.root().Table("t");
  t.Number("mass_kg", 0.0);
  t.Number("zz_last");
  EXPECT_EQ(InputErrorOf([&] { doc.RejectUnknownKeys(); }),
            "u.toml:2: t.mass_kq: unknown key; did you mean 'mass_kg'?");
}

TEST(TomlReader, MissingRequiredKeyNamesTheUnknownKeyMostLikeIt) {
  const std::string text =
      "[mass]\ntime_s = [0]\nJxx_kg_m2 = [1]\nJyy = [2]\nJzz_kg_m2 = [3]\nthrust_n = [4]\nstation = [5]\n";
  const TomlDocument doc = TomlDocument::Parse(text, "m.toml");
  const TomlTable mass = doc.root().Table("mass");
  mass.NumberArray("time_s");
  mass.NumberArray("Jxx_kg_m2");
  // Not 'Jxx_kg_m2' (read already: a valid key) nor 'Jzz_kg_m2' (2 edits):
  // 'Jyy' is 'Jyy_kg_m2' without its unit.
  EXPECT_EQ(InputErrorOf([&] { mass.NumberArray("Jyy_kg_m2"); }),
            "m.toml:1: mass.Jyy_kg_m2: missing required key; is 'Jyy' on line 4 meant to be 'Jyy_kg_m2'?");
  EXPECT_EQ(InputErrorOf([&] { mass.NumberArray("thrust_N"); }),
            "m.toml:1: mass.thrust_N: missing required key; is 'thrust_n' on line 6 meant to be 'thrust_N'?");
  EXPECT_EQ(InputErrorOf([&] { mass.NumberArray("station_m"); }),
            "m.toml:1: mass.station_m: missing required key; is 'station' on line 7 meant to be 'station_m'?");
  // Only keys of the same table, and none read already.
  EXPECT_EQ(InputErrorOf([&] { mass.NumberArray("time_t"); }), "m.toml:1: mass.time_t: missing required key");
  EXPECT_EQ(InputErrorOf([&] { doc.root().Table("mas"); }), "m.toml: mas: missing required key");
}

TEST(TomlReader, MissingKeysOfATableLeftByAMisspeltHeaderNameTheHeader) {
  // "[gnc.yaww]" took the loop's keys; "[[gnc.yaw.filter]]" still made a
  // gnc.yaw table, which then lacks every key.
  const std::string text = "[gnc.pitch]\nkp = 1\n[gnc.yaww]\nkp = 2\n[[gnc.yaw.filter]]\nhz = 3\n";
  const TomlDocument doc = TomlDocument::Parse(text, "g.toml");
  const TomlTable gnc = doc.root().Table("gnc");
  gnc.Table("pitch").Number("kp");
  const TomlTable yaw = gnc.Table("yaw");
  EXPECT_EQ(InputErrorOf([&] { yaw.Number("kp"); }),
            "g.toml:5: gnc.yaw.kp: missing required key; is '[gnc.yaww]' on line 3 meant to be '[gnc.yaw]'?");
  // A known sibling (read already) is no misspelling.
  const TomlDocument ok = TomlDocument::Parse("[gnc.pitch]\nkp = 1\n[gnc.yaw]\n", "h.toml");
  ok.root().Table("gnc").Table("pitch").Number("kp");
  EXPECT_EQ(InputErrorOf([&] { ok.root().Table("gnc").Table("yaw").Number("kp"); }),
            "h.toml:3: gnc.yaw.kp: missing required key");
}

TEST(TomlReader, UnknownKeyInsideArrayOfTables) {
  const TomlDocument doc =
      TomlDocument::Parse("[[bode]]\ninput = 'a'\noutput = 'b'\n[[bode]]\ninput = 'a'\noutptu = 'b'\n",
                          "b.toml");
  for (const auto& b : doc.root().TableArray("bode")) {
    b.String("input");
    b.String("output", "");
  }
  EXPECT_EQ(InputErrorOf([&] { doc.RejectUnknownKeys(); }),
            "b.toml:6: bode[1].outptu: unknown key; did you mean 'output'?");
}

TEST(TomlReader, ResolvesPathsBesideTheFile) {
  const TomlDocument doc = TomlDocument::Parse("", "cases/x.toml", "cases");
  EXPECT_EQ(doc.Resolve("data/mass.csv"), std::filesystem::path("cases/data/mass.csv"));
  EXPECT_EQ(doc.Resolve("/abs/m.csv"), std::filesystem::path("/abs/m.csv"));
}

// A model's consistency check names a parameter by its C++ path; Locate
// finds where the file writes it: an exact key, a key with a unit suffix,
// else the innermost table reached.
TEST(TomlReader, LocatesParametersByTheirDottedPath) {
  const TomlDocument doc = TomlDocument::Parse(R"(name = "demo"
[mass]
csv = "m.csv"

[piston1]
rod_stiffness_N_m = 5e8
rod_damping_Ns_m = 0

[piston1.loop]
position_gain_1_s = 40
)",
                                               "c.toml");
  auto text = [&](std::string_view key) {
    const auto at = doc.Locate(key);
    return at ? FormatInputLocation(*at, "x") : std::string("none");
  };
  EXPECT_EQ(text("piston1.rod_stiffness"), "c.toml:6: piston1.rod_stiffness_N_m: x");
  EXPECT_EQ(text("piston1.rod_damping_Ns_m"), "c.toml:7: piston1.rod_damping_Ns_m: x");
  EXPECT_EQ(text("piston1.loop.position_gain"), "c.toml:10: piston1.loop.position_gain_1_s: x");
  EXPECT_EQ(text("piston1.motor"), "c.toml:5: piston1: x");
  EXPECT_EQ(text("mass.inertia"), "c.toml:2: mass: x");
  EXPECT_EQ(text("name"), "c.toml:1: name: x");
  EXPECT_EQ(text("aero.reference_area"), "none");
}

}  // namespace
}  // namespace lvlin
