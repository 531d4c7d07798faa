// Modal data model and its CSV form (lib/modal_data.h).
//
// Fixture: G7 Appendix A bending data at t = 72 s (docs/references.md
// section 2): three pitch modes, generalised masses in kg, frequencies in
// rad/s, sigma (= dw/dx_B in lvlin's convention) at SN400, SN966 and the
// engine swivel SN1212; shapes normalised to 1 at the swivel. G7 gives no
// displacement at SN400 and SN966: the fixture puts 0 there.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "lib/errors.h"
#include "lib/modal_data.h"
#include "tests/lib/modal_fixtures.h"

namespace lvlin {
namespace {

using testing::FreshTestDir;
using testing::WriteText;

const std::vector<std::string> kG7Stations = {"sn400", "sn966", "pivot"};

constexpr const char* kG7At72s =
    "# G7 Appendix A, t = 72 s (docs/references.md section 2)\n"
    "field,               pitch1,   pitch2,   pitch3\n"
    "plane,               pitch,    pitch,    pitch\n"
    "omega_rad_s,         18.9,     60.7,     87.1\n"
    "damping_ratio,       0.005,    0.005,    0.005\n"
    "generalized_mass_kg, 23204,    139372,   26853\n"
    "\n"
    "displacement.sn400,  0,        0,        0\n"
    "slope.sn400,         0.01444,  -0.09055, -0.26673\n"
    "displacement.sn966,  0,        0,        0\n"
    "slope.sn966,         -0.17815, 1.86089,  -0.31201\n"
    "displacement.pivot,  1,        1,        1\n"
    "slope.pivot,         -0.2126,  -0.56102, 1.85367\n";

TEST(ModalCsv, ReadsG7AndNormalisesToUnitModalMass) {
  const auto dir = FreshTestDir("g7csv");
  const ModalCondition c = ReadModalCsv(WriteText(dir / "t072.csv", kG7At72s), 72.0, kG7Stations, {});
  ASSERT_EQ(c.modes.size(), 3u);
  EXPECT_EQ(c.flight_time_s, 72.0);
  EXPECT_EQ(c.NumModes(BendingPlane::kPitch), 3);
  EXPECT_EQ(c.NumModes(BendingPlane::kYaw), 0);
  const BendingMode& m2 = c.modes[1];
  EXPECT_EQ(m2.name, "pitch2");
  EXPECT_EQ(m2.omega_rad_s, 60.7);
  EXPECT_EQ(m2.damping_ratio, 0.005);
  EXPECT_EQ(m2.input_generalized_mass_kg, 139372.0);
  ASSERT_EQ(m2.displacement.size(), 3);
  EXPECT_EQ(m2.bending_moment.size(), 0);
  // phi / sqrt(M): unit generalised mass.
  EXPECT_NEAR(m2.displacement(2), 1.0 / std::sqrt(139372.0), 1e-16);
  EXPECT_NEAR(m2.slope(1), 1.86089 / std::sqrt(139372.0), 1e-16);
  EXPECT_NEAR(c.modes[2].slope(2), 1.85367 / std::sqrt(26853.0), 1e-16);
}

TEST(ModalCsv, FrequencyInHzAndBendingMoments) {
  const auto dir = FreshTestDir("hz");
  const std::string text =
      "field,pitch1,yaw1\n"
      "plane,pitch,yaw\n"
      "freq_hz,2.5,3\n"
      "damping_ratio,0.01,0\n"
      "displacement.pivot,1,-1\n"
      "slope.pivot,0.1,0.2\n"
      "bending_moment.sta12,4e5,-2e5\n";
  const ModalCondition c = ReadModalCsv(WriteText(dir / "m.csv", text), 0.0, {"pivot"}, {"sta12"});
  EXPECT_DOUBLE_EQ(c.modes[0].omega_rad_s, 2.0 * std::numbers::pi * 2.5);
  EXPECT_EQ(c.modes[1].plane, BendingPlane::kYaw);
  EXPECT_EQ(c.modes[1].damping_ratio, 0.0);
  EXPECT_EQ(c.modes[0].input_generalized_mass_kg, 1.0);  // default: already mass-normalised
  EXPECT_EQ(c.modes[1].bending_moment(0), -2e5);
  EXPECT_EQ(c.NumModes(BendingPlane::kYaw), 1);
}

// Replaces one line (1-based) of the G7 fixture and returns the error text.
std::string CsvError(const std::string& name, int line, const std::string& replacement,
                     const std::vector<std::string>& load_stations = {}) {
  std::string text = kG7At72s;
  std::string out;
  int n = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    const auto end = text.find('\n', start);
    ++n;
    const std::string l = text.substr(start, end - start);
    if (n == line) {
      if (!replacement.empty()) out += replacement + "\n";
    } else {
      out += l + "\n";
    }
    start = end + 1;
  }
  const auto dir = FreshTestDir("err_" + name);
  const auto file = WriteText(dir / "bad.csv", out);
  try {
    ReadModalCsv(file, 72.0, kG7Stations, load_stations);
  } catch (const InputError& e) {
    const std::string what = e.what();
    return what.substr(file.string().size());  // drop the directory part
  }
  return "no error";
}

TEST(ModalCsv, ErrorsNameFileLineAndField) {
  EXPECT_EQ(CsvError("count", 4, "omega_rad_s, 18.9, 60.7"),
            ":4: omega_rad_s: expected 3 values (one per mode in the header), got 2");
  EXPECT_EQ(CsvError("nan", 9, "slope.sn400, 0.01444, -0.09O55, -0.26673"),
            ":9: slope.sn400: mode pitch2: not a number: '-0.09O55'");
  EXPECT_EQ(CsvError("station", 8, "displacement.sn404, 0, 0, 0"),
            ":8: displacement.sn404: unknown station 'sn404' (the case's stations: sn400, sn966, pivot)");
  EXPECT_EQ(CsvError("missing", 10, ""), ": displacement.sn966: missing row");
  EXPECT_EQ(CsvError("freq", 4, "omega_rad_s, 18.9, 0, 87.1"),
            ":4: omega_rad_s: mode pitch2: must be positive, got 0");
  EXPECT_EQ(CsvError("damp", 5, "damping_ratio, 0.005, 0.005, -0.01"),
            ":5: damping_ratio: mode pitch3: must be non-negative, got -0.01");
  EXPECT_EQ(CsvError("plane", 3, "plane, pitch, roll, pitch"),
            ":3: plane: mode pitch2: must be pitch or yaw, got 'roll'");
  EXPECT_EQ(CsvError("mass", 6, "generalized_mass_kg, 23204, -1, 26853"),
            ":6: generalized_mass_kg: mode pitch2: must be positive, got -1");
  EXPECT_EQ(CsvError("dup", 2, "field, pitch1, pitch1, pitch3"), ":2: field: duplicate mode name 'pitch1'");
  EXPECT_EQ(CsvError("header", 2, "mode, pitch1, pitch2, pitch3"),
            ":2: mode: the first row must be the header 'field,<mode name>,...'");
  EXPECT_EQ(CsvError("moment", 13, "slope.pivot, -0.2126, -0.56102, 1.85367", {"sta1"}),
            ": bending_moment.sta1: missing row");
  EXPECT_EQ(CsvError("dupe", 12, "slope.sn400, 0, 0, 0"),
            ":12: slope.sn400: duplicate row (first given on line 9)");
}

ModalData TwoConditions() {
  ModalData d;
  d.stations = {"pivot"};
  for (double t : {0.0, 10.0}) {
    ModalCondition c;
    c.flight_time_s = t;
    BendingMode m;
    m.name = "pitch1";
    m.omega_rad_s = 20;
    m.displacement = Eigen::VectorXd::Ones(1);
    m.slope = Eigen::VectorXd::Zero(1);
    c.modes.push_back(m);
    d.conditions.push_back(c);
  }
  return d;
}

TEST(ModalData, ValidateChecksTheWholeSet) {
  ModalData d = TwoConditions();
  EXPECT_NO_THROW(ValidateModalData(d, "case.toml"));
  EXPECT_EQ(d.StationIndex("pivot"), 0);
  EXPECT_EQ(d.StationIndex("imu"), -1);

  ModalData late = d;
  late.conditions[1].flight_time_s = 0.0;
  EXPECT_THROW(
      {
        try {
          ValidateModalData(late, "case.toml");
        } catch (const InputError& e) {
          EXPECT_STREQ(e.what(),
                       "case.toml: modes.condition: flight times must be strictly increasing, got 0 s then 0 s");
          throw;
        }
      },
      InputError);

  ModalData more = d;
  more.conditions[1].modes.push_back(more.conditions[1].modes[0]);
  more.conditions[1].modes[1].name = "pitch2";
  more.conditions[1].source = "t010.csv";
  try {
    ValidateModalData(more, "case.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "t010.csv: modes: t = 10 s has 2 pitch modes, but t = 0 s has 1 (every condition needs the "
                 "same number per plane)");
  }

  ModalData shape = d;
  shape.conditions[0].modes[0].slope = Eigen::VectorXd::Zero(2);
  try {
    ValidateModalData(shape, "case.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "case.toml: pitch1: shapes have 1 displacement and 2 slope values for 1 station");
  }
}

}  // namespace
}  // namespace lvlin
