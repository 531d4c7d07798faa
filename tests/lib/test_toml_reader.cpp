// TOML reader: every error names file, line and dotted key (exact text).
#include <gtest/gtest.h>

#include "lib/errors.h"
#include "lib/toml_reader.h"

namespace lvlin {
namespace {

template <class F>
std::string MessageOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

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
  EXPECT_EQ(MessageOf([&] { doc.RejectUnknownKeys(); }), "c.toml:14: loop[1].input: unknown key");
  EXPECT_EQ(loops[1].String("input"), "b");
  EXPECT_EQ(loops[1].path(), "loop[1]");
  EXPECT_NO_THROW(doc.RejectUnknownKeys());
}

TEST(TomlReader, ErrorsNameFileLineAndKey) {
  const TomlDocument doc = TomlDocument::Parse(kText, "c.toml");
  const TomlTable mass = doc.root().Table("mass");
  EXPECT_EQ(MessageOf([&] { mass.Number("mass"); }),
            "c.toml:2: mass.mass: missing required key");
  EXPECT_EQ(MessageOf([&] { mass.Number("masskg"); }),
            "c.toml:2: mass.masskg: missing required key (found 'mass_kg' on line 3)");
  EXPECT_EQ(MessageOf([&] { mass.Number("kind"); }),
            "c.toml:9: mass.kind: expected a number, got a string");
  EXPECT_EQ(MessageOf([&] { mass.Number("station_m", NumberRule::kNonNegative); }), "no InputError");
  EXPECT_EQ(MessageOf([&] { mass.String("mass_kg"); }),
            "c.toml:3: mass.mass_kg: expected a string, got an integer");
  EXPECT_EQ(MessageOf([&] { mass.NumberMatrix("inertia_kg_m2", 2, 3); }),
            "c.toml:5: mass.inertia_kg_m2: expected a 2 x 3 matrix (array of rows), got 3 rows");
  EXPECT_EQ(MessageOf([&] { mass.Choice("kind", {"csv", "inline"}, "csv"); }),
            "c.toml:9: mass.kind: must be one of csv, inline, got 'table'");
  EXPECT_EQ(MessageOf([&] { doc.root().Table("name"); }),
            "c.toml:1: name: expected a table, got a string");
}

TEST(TomlReader, NumberRules) {
  const TomlDocument doc = TomlDocument::Parse("a = -3\nb = nan\nc = 1.5\nd = [1, -2]\n", "r.toml");
  const TomlTable t = doc.root();
  EXPECT_EQ(MessageOf([&] { t.Number("a", NumberRule::kPositive); }),
            "r.toml:1: a: must be positive, got -3");
  EXPECT_EQ(MessageOf([&] { t.Number("a", NumberRule::kNonNegative); }),
            "r.toml:1: a: must be non-negative, got -3");
  EXPECT_EQ(MessageOf([&] { t.Number("b"); }), "r.toml:2: b: must be finite, got nan");
  EXPECT_EQ(MessageOf([&] { t.Number("c", NumberRule::kUnitInterval); }),
            "r.toml:3: c: must be in [0, 1], got 1.5");
  EXPECT_EQ(MessageOf([&] { t.NumberArray("d", NumberRule::kPositive); }),
            "r.toml:4: d: must be positive, got -2");
  EXPECT_EQ(MessageOf([&] { t.Integer("c"); }), "r.toml:3: c: expected an integer, got a number");
}

TEST(TomlReader, SyntaxErrorGivesLine) {
  EXPECT_EQ(MessageOf([] { TomlDocument::Parse("a = 1\nb = = 2\n", "s.toml"); }).substr(0, 40),
            "s.toml:2: TOML syntax error (column 5): ");
  EXPECT_EQ(MessageOf([] { TomlDocument::Load("/nonexistent/x.toml", "x.toml"); }),
            "x.toml: cannot open case file");
}

TEST(TomlReader, UnknownKeysSuggestClosestKnownKey) {
  const TomlDocument doc = TomlDocument::Parse(
      "[nozzle]\nmass_kg = 1\nstifness_Nm_rad = 2\n[extra]\nx = 1\n", "u.toml");
  const TomlTable n = doc.root().Table("nozzle");
  n.Number("mass_kg");
  n.Number("stiffness_Nm_rad", 0.0);  // looked up (absent): becomes known
  EXPECT_EQ(MessageOf([&] { doc.RejectUnknownKeys(); }),
            "u.toml:3: nozzle.stifness_Nm_rad: unknown key; did you mean 'stiffness_Nm_rad'?");
  n.MarkKnown("stifness_Nm_rad");
  EXPECT_EQ(MessageOf([&] { doc.RejectUnknownKeys(); }),
            "u.toml:4: extra: unknown key; known keys here: nozzle");
}

TEST(TomlReader, UnknownKeyInsideArrayOfTables) {
  const TomlDocument doc =
      TomlDocument::Parse("[[bode]]\ninput = 'a'\noutput = 'b'\n[[bode]]\ninput = 'a'\noutptu = 'b'\n",
                          "b.toml");
  for (const auto& b : doc.root().TableArray("bode")) {
    b.String("input");
    b.String("output", "");
  }
  EXPECT_EQ(MessageOf([&] { doc.RejectUnknownKeys(); }),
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
