// Nastran SOL 103 punch import (lib/nastran_punch.h) and the [modes] section
// (lib/modal_toml.h). Fixtures are punch files written card by card in the
// fixed-field format (80 columns, sequence numbers in 73-80).
//
// The modes are G7 Appendix A at t = 72 s (docs/references.md section 2): three
// pitch modes, eigenvalue lambda = omega^2 with omega = 18.9, 60.7, 87.1
// rad/s, shapes normalised to 1 at the swivel (so NORM=MAX-like, with the
// generalised masses 23204, 139372, 26853 kg given in the mapping), plus a
// yaw twin of the first mode (the axisymmetric vehicle's other plane) to
// exercise the axis mapping. Grids: 400 = SN400, 966 = SN966, 1212 = swivel.
// The Nastran model's X runs along the vehicle axis to the nose, so the
// default axes apply: pitch w_z = T3, dw_z/dx = -R2; yaw w_y = T2, dw_y/dx = R3.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "lib/errors.h"
#include "lib/modal_data.h"
#include "lib/modal_toml.h"
#include "lib/nastran_punch.h"
#include "lib/parse_number.h"
#include "tests/lib/modal_fixtures.h"

namespace lvlin {
namespace {

using testing::FreshTestDir;
using testing::PunchNumber;
using testing::PunchWriter;
using testing::WriteText;

const std::vector<std::string> kStations = {"sn400", "sn966", "pivot"};
const std::vector<int> kGrids = {400, 966, 1212};

struct FixtureMode {
  std::string name;
  bool yaw;
  double omega, mass;
  std::array<double, 3> disp, slope;  // at sn400, sn966, pivot
};

const std::vector<FixtureMode> kModes = {
    {"pitch1", false, 18.9, 23204, {0, 0, 1}, {0.01444, -0.17815, -0.2126}},
    {"pitch2", false, 60.7, 139372, {0, 0, 1}, {-0.09055, 1.86089, -0.56102}},
    {"pitch3", false, 87.1, 26853, {0, 0, 1}, {-0.26673, -0.31201, 1.85367}},
    {"yaw1", true, 18.9, 23204, {0, 0, 1}, {0.01444, -0.17815, -0.2126}},
};

// Punch text of the fixture; Nastran modes 1-6 are rigid-body (lambda ~ 0)
// when `rigid` is set, so the elastic ones start at 7.
std::string FixturePunch(bool rigid, int* lines = nullptr) {
  PunchWriter w;
  int mode = 1;
  if (rigid) {
    for (; mode <= 6; ++mode) {
      w.EigenvectorHeader(PunchNumber(mode == 3 ? -2.3e-6 : 1.1e-7), mode);
      for (int g : kGrids) w.Grid(g, {"1.000000E+00", "0.0", "0.0", "0.0", "0.0", "0.0"});
    }
  }
  for (const auto& m : kModes) {
    w.EigenvectorHeader(PunchNumber(m.omega * m.omega), mode++);
    for (int s = 0; s < 3; ++s) {
      const std::string d = PunchNumber(m.disp[static_cast<std::size_t>(s)]);
      const std::string sl = PunchNumber(m.slope[static_cast<std::size_t>(s)]);
      const std::string msl = PunchNumber(-m.slope[static_cast<std::size_t>(s)]);
      const std::string z = PunchNumber(0.0);
      // pitch: T3 = w_z, R2 = -dw_z/dx; yaw: T2 = w_y, R3 = dw_y/dx.
      if (m.yaw)
        w.Grid(kGrids[static_cast<std::size_t>(s)], {z, d, z, z, z, sl});
      else
        w.Grid(kGrids[static_cast<std::size_t>(s)], {z, z, d, z, msl, z});
    }
  }
  if (lines) *lines = w.lines();
  return w.text();
}

// The same modes in the CSV form, with omega = sqrt(lambda) of the punched
// eigenvalue written to 17 significant digits (exact round trip).
std::string FixtureCsv() {
  std::string names = "field", plane = "plane", omega = "omega_rad_s", damp = "damping_ratio",
              mass = "generalized_mass_kg";
  for (const auto& m : kModes) {
    names += "," + m.name;
    plane += std::string(",") + (m.yaw ? "yaw" : "pitch");
    double lambda = 0;
    ParseDouble(PunchNumber(m.omega * m.omega), lambda);
    char buf[40];
    std::snprintf(buf, sizeof buf, ",%.17g", std::sqrt(lambda));
    omega += buf;
    damp += ",0.005";
    std::snprintf(buf, sizeof buf, ",%.17g", m.mass);
    mass += buf;
  }
  std::string text = names + "\n" + plane + "\n" + omega + "\n" + damp + "\n" + mass + "\n";
  for (int s = 0; s < 3; ++s) {
    std::string d = "displacement." + kStations[static_cast<std::size_t>(s)];
    std::string sl = "slope." + kStations[static_cast<std::size_t>(s)];
    for (const auto& m : kModes) {
      d += "," + PunchNumber(m.disp[static_cast<std::size_t>(s)]);
      sl += "," + PunchNumber(m.slope[static_cast<std::size_t>(s)]);
    }
    text += d + "\n" + sl + "\n";
  }
  return text;
}

PunchMapping FixtureMapping(bool rigid) {
  PunchMapping map;
  for (std::size_t s = 0; s < 3; ++s) map.station_grids.emplace_back(kStations[s], kGrids[s]);
  map.damping_ratio = 0.005;
  int mode = rigid ? 7 : 1;
  for (const auto& m : kModes) map.modes.push_back({mode++, m.name, std::nullopt, std::nullopt, m.mass});
  return map;
}

TEST(NastranPunch, ReadsEigenvectorsAndHeaders) {
  const auto dir = FreshTestDir("punch_read");
  const PunchFile p = ReadPunchEigenvectors(WriteText(dir / "g7.pch", FixturePunch(true)));
  EXPECT_EQ(p.title, "LVLIN TEST BEAM");
  EXPECT_EQ(p.label, "FIXTURE");
  ASSERT_EQ(p.eigenvectors.size(), 10u);
  const PunchEigenvector& e = p.eigenvectors[7];  // MODE 8 = pitch2
  EXPECT_EQ(e.mode, 8);
  EXPECT_EQ(e.eigenvalue, 3.684490E+03);  // 60.7^2 as punched
  EXPECT_EQ(e.header_line, 7 * 13 + 7);  // 13 cards per eigenvector
  ASSERT_EQ(e.grids.size(), 3u);
  EXPECT_EQ(e.grids.at(966).values[4], -1.86089);  // R2 = -slope
  EXPECT_EQ(e.grids.at(1212).values[2], 1.0);      // T3
}

TEST(NastranPunch, PunchImportEqualsCsvImport) {
  const auto dir = FreshTestDir("punch_vs_csv");
  const ModalCondition from_punch =
      ReadModalPunch(WriteText(dir / "g7.pch", FixturePunch(true)), 72.0, kStations, FixtureMapping(true));
  const ModalCondition from_csv = ReadModalCsv(WriteText(dir / "g7.csv", FixtureCsv()), 72.0, kStations, {});
  ASSERT_EQ(from_punch.modes.size(), from_csv.modes.size());
  for (std::size_t i = 0; i < from_csv.modes.size(); ++i) {
    const BendingMode& a = from_punch.modes[i];
    const BendingMode& b = from_csv.modes[i];
    SCOPED_TRACE(b.name);
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.plane, b.plane);
    EXPECT_EQ(a.omega_rad_s, b.omega_rad_s);  // identical, not merely close
    EXPECT_EQ(a.damping_ratio, b.damping_ratio);
    EXPECT_EQ(a.input_generalized_mass_kg, b.input_generalized_mass_kg);
    EXPECT_EQ(a.displacement, b.displacement);
    EXPECT_EQ(a.slope, b.slope);
    EXPECT_EQ(a.bending_moment.size(), b.bending_moment.size());
  }
  EXPECT_NEAR(from_punch.modes[1].omega_rad_s, 60.7, 1e-12);
  EXPECT_NEAR(from_punch.modes[1].slope(1), 1.86089 / std::sqrt(139372.0), 1e-16);
  EXPECT_NEAR(from_punch.modes[3].slope(2), -0.2126 / std::sqrt(23204.0), 1e-16);
  EXPECT_EQ(from_punch.modes[3].plane, BendingPlane::kYaw);
}

TEST(NastranPunch, ClassifiesPlaneAndNamesModesWhenNotGiven) {
  const auto dir = FreshTestDir("punch_classify");
  PunchMapping map = FixtureMapping(false);
  map.modes.clear();  // every eigenvector, unit generalised mass
  const ModalCondition c = ReadModalPunch(WriteText(dir / "g7.pch", FixturePunch(false)), 0.0, kStations, map);
  ASSERT_EQ(c.modes.size(), 4u);
  EXPECT_EQ(c.modes[2].name, "pitch3");
  EXPECT_EQ(c.modes[3].name, "yaw1");
  EXPECT_EQ(c.modes[3].plane, BendingPlane::kYaw);
  EXPECT_EQ(c.modes[0].slope(1), -0.17815);  // unit mass: not scaled
}

TEST(NastranPunch, SkipsOtherOutputBlocks) {
  PunchWriter w;
  w.Header("$TITLE   = STATIC");
  w.Header("$DISPLACEMENTS");
  w.Header("$REAL OUTPUT");
  w.Grid(400, {"9.9", "9.9", "9.9", "9.9", "9.9", "9.9"});
  const auto dir = FreshTestDir("punch_skip");
  const PunchFile p = ReadPunchEigenvectors(WriteText(dir / "mixed.pch", w.text() + FixturePunch(false)));
  ASSERT_EQ(p.eigenvectors.size(), 4u);
  EXPECT_EQ(p.eigenvectors[0].grids.at(400).values[0], 0.0);
}

// Error text of importing `text` with `map`, the directory stripped.
std::string PunchError(const std::string& name, const std::string& text, const PunchMapping& map) {
  const auto dir = FreshTestDir("punch_err_" + name);
  const auto file = WriteText(dir / "bad.pch", text);
  try {
    ReadModalPunch(file, 72.0, kStations, map);
  } catch (const InputError& e) {
    return std::string(e.what()).substr(file.string().size());
  }
  return "no error";
}

// Replaces card `line` (1-based; columns 1-72) of the rigid fixture.
std::string WithCard(int line, const std::string& card) {
  const std::string text = FixturePunch(true);
  const std::size_t start = static_cast<std::size_t>(line - 1) * 81;
  std::string c = card;
  c.resize(72, ' ');
  std::string out = text;
  out.replace(start, 72, c);
  return out;
}

TEST(NastranPunch, RecordTruncatedInItsLastFieldRefused) {
  // The file ends 12 columns into the R3 field of the last -CONT- card:
  // '-2.12' of '-2.126000E-01' would read as a number.
  std::string text = FixturePunch(true);
  text.pop_back();                          // the last newline
  const std::size_t last = text.rfind('\n') + 1;
  const int last_line = static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1;
  ASSERT_EQ(text.substr(last, 6), "-CONT-");
  text.resize(last + 66);
  EXPECT_EQ(PunchError("cut_field", text, FixtureMapping(true)),
            ":" + std::to_string(last_line) +
                ": GRID 1212 R3: the line ends at column 66, inside this field (columns 55-72): truncated record");
}

TEST(NastranPunch, ErrorsNameFileLineAndField) {
  const PunchMapping map = FixtureMapping(true);
  // Each rigid mode takes 7 header + 6 grid cards = 13; MODE 7 header at 78+7 = 85.
  // Grid 966 of MODE 7 is on card 85 + 3 = 88, its -CONT- on 89.
  EXPECT_EQ(PunchError("nan", WithCard(88, "       966       G      0.000000E+00      0.00000OE+00      0.000000E+00"), map),
            ":88: GRID 966 T2: not a number (columns 37-54): '0.00000OE+00'");
  EXPECT_EQ(PunchError("nan_cont", WithCard(89, "-CONT-                  0.000000E+00      1.781500E-01      x"), map),
            ":89: GRID 966 R3: not a number (columns 55-72): 'x'");

  PunchMapping missing_grid = map;
  missing_grid.station_grids[1].second = 967;
  EXPECT_EQ(PunchError("grid", FixturePunch(true), missing_grid),
            ":85: MODE 7: grid 967 (station sn966) missing from this eigenvector");

  PunchMapping unmapped = map;
  unmapped.station_grids.pop_back();
  EXPECT_EQ(PunchError("unmapped", FixturePunch(true), unmapped),
            ": pivot: station has no grid in the punch mapping (modes.punch.grids)");

  PunchMapping count = map;
  count.expected_mode_count = 12;
  EXPECT_EQ(PunchError("count", FixturePunch(true), count),
            ": MODE: the file holds 10 eigenvectors, the case expects 12");
  PunchMapping absent = map;
  absent.modes[3].mode = 11;
  EXPECT_EQ(PunchError("absent", FixturePunch(true), absent),
            ": MODE 11: not in the file (it holds MODE 1 2 3 4 5 6 7 8 9 10)");

  PunchMapping rigid = map;
  rigid.modes[0].mode = 3;  // lambda = -2.3e-6
  EXPECT_EQ(PunchError("lambda", FixturePunch(true), rigid),
            ":33: $EIGENVALUE: MODE 3: must be positive for a bending mode, got -2.3e-06 (leave rigid-body "
            "modes out of the selection)");

  EXPECT_EQ(PunchError("eig_nan", WithCard(85, "$EIGENVALUE =  3.5721OOE+02  MODE =     7"), map),
            ":85: $EIGENVALUE: not a number: '3.5721OOE+02'");
  EXPECT_EQ(PunchError("mode_nan", WithCard(85, "$EIGENVALUE =  3.572100E+02  MODE =   7.5"), map),
            ":85: MODE: not an integer: '7.5'");
  EXPECT_EQ(PunchError("mode_twice", WithCard(85, "$EIGENVALUE =  3.572100E+02  MODE =     6"), map),
            ":85: MODE 6: eigenvector given twice");
  EXPECT_EQ(PunchError("no_cont", WithCard(89, "      1212       G      0.000000E+00      0.000000E+00      1.000000E+00"), map),
            ":88: GRID 966: grid line without its -CONT- line (R1 R2 R3) before line 89");
  EXPECT_EQ(PunchError("dup_grid", WithCard(90, "       400       G      0.000000E+00      0.000000E+00      1.000000E+00"), map),
            ":90: GRID 400: given twice in MODE 7 (first on line 86)");
  EXPECT_EQ(PunchError("grid_id", WithCard(90, "      12x2       G      0.000000E+00      0.000000E+00      1.000000E+00"), map),
            ":90: GRID: not a grid id (columns 1-10): '12x2'");
}

TEST(ModalToml, ReadsCsvAndPunchConditions) {
  const auto dir = FreshTestDir("toml");
  WriteText(dir / "t072.pch", FixturePunch(true));
  WriteText(dir / "t000.csv", FixtureCsv());
  const std::string toml =
      "[modes]\n"
      "stations = [\"sn400\", \"sn966\", \"pivot\"]\n"
      "[modes.punch]\n"
      "grids = { sn400 = 400, sn966 = 966, pivot = 1212 }\n"
      "pitch = { displacement = \"T3\", slope = \"-R2\" }\n"
      "damping_ratio = 0.005\n"
      "mode_count = 10\n"
      "modes = [ { mode = 7, name = \"pitch1\", generalized_mass_kg = 23204 },\n"
      "          { mode = 8, name = \"pitch2\", generalized_mass_kg = 139372 },\n"
      "          { mode = 9, name = \"pitch3\", generalized_mass_kg = 26853 },\n"
      "          { mode = 10, name = \"yaw1\", plane = \"yaw\", generalized_mass_kg = 23204 } ]\n"
      "[[modes.condition]]\n"
      "flight_time_s = 0.5\n"
      "csv = \"t000.csv\"\n"
      "[[modes.condition]]\n"
      "flight_time_s = 72\n"
      "punch = \"t072.pch\"\n";
  const ModalData d = LoadModalData(WriteText(dir / "case.toml", toml));
  ASSERT_EQ(d.conditions.size(), 2u);
  EXPECT_EQ(d.conditions[1].flight_time_s, 72.0);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(d.conditions[0].modes[i].slope, d.conditions[1].modes[i].slope);
    EXPECT_EQ(d.conditions[0].modes[i].omega_rad_s, d.conditions[1].modes[i].omega_rad_s);
  }
  EXPECT_EQ(d.conditions[1].source, (dir / "t072.pch").string());

  // Errors name the TOML file, line and dotted key.
  auto error_of = [&](const std::string& name, const std::string& text) {
    const auto file = WriteText(dir / (name + ".toml"), text);
    try {
      LoadModalData(file);
    } catch (const InputError& e) {
      return std::string(e.what()).substr(file.string().size());
    }
    return std::string("no error");
  };
  std::string bad_axis = toml;
  bad_axis.replace(bad_axis.find("\"-R2\""), 5, "\"-R7\"");
  EXPECT_EQ(error_of("axis", bad_axis),
            ":5: modes.punch.pitch.slope: must be a Nastran component T1..T3 or R1..R3 with an optional sign, "
            "got '-R7'");
  std::string both = toml + "csv = \"t000.csv\"\n";
  EXPECT_EQ(error_of("both", both), ":15: modes.condition[1]: give exactly one of csv, punch and [[modes.condition.mode]] tables");
  std::string typo = toml;
  typo.replace(typo.find("damping_ratio"), 13, "damping_ratoi");
  EXPECT_EQ(error_of("typo", typo),
            ":6: modes.punch.damping_ratoi: unknown key; did you mean 'damping_ratio'?");
  std::string plane = toml;
  plane.replace(plane.find("plane = \"yaw\""), 13, "plane = \"yow\"");
  EXPECT_EQ(error_of("plane", plane), ":11: modes.punch.modes[3].plane: must be one of pitch, yaw, got 'yow'");
  std::string order = toml;
  order.replace(order.find("flight_time_s = 72"), 18, "flight_time_s = 0.1");
  EXPECT_EQ(error_of("order", order),
            ": modes.condition: flight times must be strictly increasing, got 0.5 s then 0.1 s");
}

TEST(ModalToml, InlineModesEqualCsv) {
  const auto dir = FreshTestDir("toml_inline");
  WriteText(dir / "t000.csv", FixtureCsv());
  std::string toml =
      "[modes]\n"
      "stations = [\"sn400\", \"sn966\", \"pivot\"]\n"
      "[[modes.condition]]\n"
      "flight_time_s = 0.5\n"
      "csv = \"t000.csv\"\n"
      "[[modes.condition]]\n"
      "flight_time_s = 72\n";
  for (const auto& m : kModes) {
    double lambda = 0;
    ParseDouble(PunchNumber(m.omega * m.omega), lambda);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", std::sqrt(lambda));
    toml += "[[modes.condition.mode]]\nname = \"" + m.name + "\"\nplane = \"" + (m.yaw ? "yaw" : "pitch") +
            "\"\nomega_rad_s = " + buf + "\ndamping_ratio = 0.005\n";
    std::snprintf(buf, sizeof buf, "%.17g", m.mass);
    toml += std::string("generalized_mass_kg = ") + buf + "\n";
    std::string d = "displacement = [", sl = "slope = [";
    for (std::size_t s = 0; s < 3; ++s) {
      d += (s ? ", " : "") + PunchNumber(m.disp[s]);
      sl += (s ? ", " : "") + PunchNumber(m.slope[s]);
    }
    toml += d + "]\n" + sl + "]\n";
  }
  const ModalData d = LoadModalData(WriteText(dir / "case.toml", toml));
  ASSERT_EQ(d.conditions.size(), 2u);
  ASSERT_EQ(d.conditions[1].modes.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const BendingMode& a = d.conditions[0].modes[i];
    const BendingMode& b = d.conditions[1].modes[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.plane, b.plane);
    EXPECT_EQ(a.omega_rad_s, b.omega_rad_s);
    EXPECT_EQ(a.input_generalized_mass_kg, b.input_generalized_mass_kg);
    EXPECT_EQ(a.displacement, b.displacement);
    EXPECT_EQ(a.slope, b.slope);
  }
  // A shape of the wrong length names the key and line.
  std::string bad = toml;
  bad.replace(bad.rfind("slope = ["), 9, "slope = [0.0, ");
  const auto file = WriteText(dir / "bad.toml", bad);
  try {
    LoadModalData(file);
    FAIL();
  } catch (const InputError& e) {
    const std::string what = std::string(e.what()).substr(file.string().size());
    EXPECT_EQ(what.substr(what.find(": modes")),
              ": modes.condition[1].mode[3].slope: expected 3 values (one per entry of modes.stations), got 4");
  }
}

}  // namespace
}  // namespace lvlin
