// Case files: the shipped lift-off case loads with its sourced numbers, and
// every kind of bad input is reported with file, line and key (exact text),
// by the loader and through `lvlin check` (exit 2, nothing written).
#include <gtest/gtest.h>

#include <array>

#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "lib/errors.h"
#include "lib/modal_data.h"
#include "lib/toml_reader.h"
#include "lib/signals.h"
#include "models/case_loader.h"
#include "tests/utilities/input_error.h"
#include "tests/utilities/minimal_case.h"
#include "tests/utilities/run_lvlin.h"
#include "tests/utilities/scratch.h"

namespace lvlin {
namespace {

namespace fs = std::filesystem;
using testing::EditCase;
using testing::kMinimalCase;
using testing::TwoNozzleCase;

fs::path TmpRoot() { return testing::TestScratchRoot(); }

// Writes `text` as <dir>/case.toml in a fresh folder named `name`.
fs::path WriteCase(const std::string& name, const std::string& text) {
  return testing::WriteText(testing::ScratchDir(name) / "case.toml", text);
}

std::string ReadCaseError(const fs::path& file) {
  return testing::InputErrorOf([&] { ReadCaseFile(file, "case.toml"); });
}

// Runs `lvlin check case.toml` inside the case's folder (so messages carry the
// relative name).
testing::RunResult RunCheck(const fs::path& case_file) {
  return testing::RunLvlin("check case.toml", case_file.parent_path());
}

// The loader's message and `lvlin check`'s: exit 2, the same text, no file written.
void ExpectBadCase(const std::string& name, const std::string& text, const std::string& message) {
  const fs::path file = WriteCase(name, text);
  EXPECT_EQ(ReadCaseError(file), message);
  const testing::RunResult r = RunCheck(file);
  EXPECT_EQ(r.status, 2) << name;
  EXPECT_EQ(r.err, "lvlin: error: " + message + "\n") << name;
  EXPECT_EQ(r.out, "") << name;
  EXPECT_EQ(testing::FilesIn(file.parent_path()), std::vector<std::string>{"case.toml"}) << name;
}

TEST(CaseLoader, MinimalCaseLoadsWithDefaults) {
  const fs::path file = WriteCase("minimal", kMinimalCase);
  const VehicleCase c = ReadCaseFile(file, "case.toml");
  EXPECT_EQ(c.name, "case");
  EXPECT_DOUBLE_EQ(c.mass.mass(5.0), 950.0);
  EXPECT_DOUBLE_EQ(c.mass.inertia(5.0)(1), 4750.0);
  EXPECT_DOUBLE_EQ(c.mass.inertia(5.0)(3), 0.0);  // Jxy defaults to 0
  EXPECT_DOUBLE_EQ(c.nozzle.inertia_cg(1, 1), 2.0);
  EXPECT_DOUBLE_EQ(c.nozzle.stiffness_yaw, 1000.0);
  EXPECT_DOUBLE_EQ(c.pistons[1].rod_damping, 0.0);
  EXPECT_TRUE(std::isinf(c.pistons[1].loop.rate_limit));
  EXPECT_DOUBLE_EQ(c.pistons[0].motor.screw_lead, 0.010);
  EXPECT_TRUE(c.environment.atmosphere.is_standard());
  EXPECT_TRUE(c.environment.wind.calm());
}

TEST(CaseLoader, ShippedLiftoffCase) {
  const fs::path file = fs::path(LVLIN_SOURCE_DIR) / "cases" / "liftoff.toml";
  const VehicleCase c = LoadCase(file);
  // docs/references.md §3: 137 t at lift-off, flexseal 1.52e4 N m/deg, 1.74e2 N m s/deg,
  // stroke 0.141 m; P80 peak thrust 250 t for 7 s.
  EXPECT_DOUBLE_EQ(c.mass.mass(0.0), 137000.0);
  EXPECT_NEAR(c.nozzle.stiffness_pitch, 1.52e4 * 180.0 / std::numbers::pi, 0.001 * 8.709e5);
  EXPECT_NEAR(c.nozzle.damping_yaw, 1.74e2 * 180.0 / std::numbers::pi, 0.001 * 9.97e3);
  EXPECT_DOUBLE_EQ(c.pistons[0].loop.stroke_limit, 0.141);
  EXPECT_NEAR(c.thrust.thrust(5.0), 250e3 * 9.80665, 0.001 * 2.452e6);
  // Nozzle inertia about the pivot: 1.40e3 kg m^2.
  EXPECT_NEAR(c.nozzle.inertia_cg(1, 1) + c.nozzle.mass * c.nozzle.cg_offset * c.nozzle.cg_offset,
              1400.0, 1e-9);
  // Lever arm 1.35 m of each actuator about the pivot (line parallel to x_B).
  for (const auto& p : c.pistons) {
    const Eigen::Vector3d pivot(c.nozzle.pivot_station, 0, 0);
    const Eigen::Vector3d e = (p.attach - p.anchor).normalized();
    EXPECT_NEAR(((p.anchor - pivot) - (p.anchor - pivot).dot(e) * e).norm(), 1.35, 1e-12);
  }
  // The TVC loop gains give the 6.4 Hz, damping 0.7 small loop of
  // docs/references.md §3 with a rigid rod and integral action:
  //   M s^3 + (rate_gain + c_L) s^2 + (rate_gain position_gain + k_L) s + rate_gain integral_gain
  // = M (s^2 + 2 zeta w s + w^2)(s + p), p on the command path's zero
  // integral_gain / position_gain (stroke / cmd the pure second order).
  const auto& p = c.pistons[0];
  const double lead_gain = 2 * std::numbers::pi * p.motor.gear_ratio / p.motor.screw_lead;
  const double m_eq = p.motor.rotor_inertia * lead_gain * lead_gain;
  const double arm2 = 1.35 * 1.35;
  const double M = m_eq + 1400.0 / arm2;
  const double k_L = c.nozzle.stiffness_pitch / arm2, c_L = c.nozzle.damping_pitch / arm2;
  const double a2 = (p.loop.rate_gain + c_L) / M, a1 = (p.loop.rate_gain * p.loop.position_gain + k_L) / M,
               a0 = p.loop.rate_gain * p.loop.integral_gain / M;
  const double pole = p.loop.integral_gain / p.loop.position_gain;
  // Deflate the real root -pole: s^2 + (a2 - pole) s + a0 / pole.
  const double omega = std::sqrt(a0 / pole);
  EXPECT_NEAR(omega / (2 * std::numbers::pi), 6.4, 0.001);
  EXPECT_NEAR((a2 - pole) / (2 * omega), 0.7, 0.0005);
  // -pole is a root: the cubic's remainder is zero (relative to its terms).
  EXPECT_NEAR((-pole * pole * pole + a2 * pole * pole - a1 * pole + a0) / a0, 0.0, 1e-4);
  // and it is the spring's pole k_L / (2 zeta w M) = 5.449 1/s.
  EXPECT_NEAR(pole, k_L / (2 * 0.7 * 2 * std::numbers::pi * 6.4 * M), 1e-3 * pole);
  // The off-nominal gust of the flexible-vehicle study: 9 m/s at 3500 m.
  ASSERT_TRUE(c.environment.wind.gust().has_value());
  EXPECT_NEAR(c.environment.wind.Speed(3500.0) - c.environment.wind.ProfileVelocityInertial(3500.0).norm(),
              9.0, 1e-9);
}

// [modes.adjust.<mode>] changes one mode's frequency and damping ratio in
// every flight condition, f -> f freq_scale + freq_offset_hz and
// zeta -> zeta damping_scale + damping_offset, and leaves the shapes and the
// other modes as they are.
TEST(CaseLoader, ModeAdjustmentsChangeOneModeInEveryCondition) {
  const fs::path cases = fs::path(LVLIN_SOURCE_DIR) / "cases";
  // The vehicle's sections (the campaign sections and [analysis] belong to
  // app/).
  std::string text = testing::ReadText(cases / "liftoff.toml");
  text = text.substr(0, text.find("# ---- Campaigns"));
  auto load = [&](const std::string& extra) {
    const TomlDocument doc = TomlDocument::Parse(text + extra, "liftoff.toml", cases);
    doc.root().SkipSection("analysis");
    return LoadCaseDocument(doc, "liftoff");
  };
  const VehicleCase nominal = load("");
  const int extra_line = static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1;
  const VehicleCase adjusted = load(R"(
[modes.adjust.pitch2]
freq_scale = 1.1
freq_offset_hz = 0.25
damping_scale = 3.0
damping_offset = 0.001
)");
  ASSERT_TRUE(nominal.modes && adjusted.modes);
  ASSERT_EQ(nominal.modes->conditions.size(), 3u);
  constexpr double kTwoPi = 2 * std::numbers::pi;
  for (std::size_t c = 0; c < 3; ++c) {
    const auto& before = nominal.modes->conditions[c].modes;
    const auto& after = adjusted.modes->conditions[c].modes;
    ASSERT_EQ(before.size(), after.size());
    for (std::size_t m = 0; m < before.size(); ++m) {
      const bool hit = before[m].name == "pitch2";
      const double f = before[m].omega_rad_s / kTwoPi, z = before[m].damping_ratio;
      EXPECT_NEAR(after[m].omega_rad_s / kTwoPi, hit ? 1.1 * f + 0.25 : f, 1e-12 * f) << before[m].name;
      EXPECT_NEAR(after[m].damping_ratio, hit ? 3.0 * z + 0.001 : z, 1e-15) << before[m].name;
      EXPECT_EQ(after[m].displacement, before[m].displacement);
      EXPECT_EQ(after[m].slope, before[m].slope);
    }
  }
  // Bad adjustments name the line and key.
  const std::string at = "liftoff.toml:" + std::to_string(extra_line + 1);
  EXPECT_EQ(testing::InputErrorOf([&] { load("\n[modes.adjust.pitch4]\nfreq_scale = 1.1\n"); }),
            at + ": modes.adjust.pitch4: no mode of the condition at t = 0 s is named 'pitch4'; closest known: "
                 "pitch1 pitch2 pitch3");
  EXPECT_EQ(testing::InputErrorOf([&] { load("\n[modes.adjust.yaw1]\nfreq_offset_hz = -5.0\n"); }),
            "liftoff.toml:" + std::to_string(extra_line + 2) +
                ": modes.adjust.yaw1.freq_offset_hz: makes the frequency at t = 0 s -0.365 Hz; it must stay positive");
  EXPECT_EQ(testing::InputErrorOf([&] { load("\n[modes.adjust.yaw1]\ndamping_offset = -0.01\n"); }),
            "liftoff.toml:" + std::to_string(extra_line + 2) +
                ": modes.adjust.yaw1.damping_offset: makes the damping ratio at t = 0 s -0.005; it must stay >= 0");
  EXPECT_EQ(testing::InputErrorOf([&] { load("\n[modes.adjust.yaw1]\nfreq_scale = 0.0\n"); }),
            "liftoff.toml:" + std::to_string(extra_line + 2) +
                ": modes.adjust.yaw1.freq_scale: must be positive, got 0");
  EXPECT_EQ(testing::InputErrorOf([&] { load("\n[modes.adjust.yaw1]\nfreq_scael = 1.0\n"); }),
            "liftoff.toml:" + std::to_string(extra_line + 2) +
                ": modes.adjust.yaw1.freq_scael: unknown key; did you mean 'freq_scale'?");
}

TEST(CaseLoader, LiftoffThroughCheckCommand) {
  const fs::path dir = fs::path(LVLIN_SOURCE_DIR);
  const fs::path out = TmpRoot() / "liftoff.stdout";
  const std::string cmd = "cd '" + dir.string() + "' && '" + std::string(LVLIN_EXE) +
                          "' check cases/liftoff.toml > '" + out.string() + "' 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 0);
  const std::string text = testing::ReadText(out);
  EXPECT_EQ(text.substr(0, text.find('\n')), "cases/liftoff.toml: ok");
  EXPECT_NE(text.find("mass 137000 kg"), std::string::npos) << text;
}

TEST(CaseLoader, MissingKey) {
  ExpectBadCase("missing_key", EditCase(kMinimalCase, "cg_station_m = [5.0, 5.5]\n", ""),
                "case.toml:1: mass.cg_station_m: missing required key");
  ExpectBadCase("missing_table", EditCase(kMinimalCase, "[imu]\nstation_m = 8.0\n", ""),
                "case.toml: imu: missing required key");
}

TEST(CaseLoader, WrongType) {
  ExpectBadCase("wrong_type", EditCase(kMinimalCase, "mass_kg = [1000.0, 900.0]", "mass_kg = \"heavy\""),
                "case.toml:3: mass.mass_kg: expected an array of numbers, got a string");
  ExpectBadCase("wrong_type_scalar", EditCase(kMinimalCase, "station_m = 8.0", "station_m = true"),
                "case.toml:48: imu.station_m: expected a number, got a boolean");
}

TEST(CaseLoader, NegativeMass) {
  ExpectBadCase("negative_mass",
                EditCase(kMinimalCase, "mass_kg = [1000.0, 900.0]", "mass_kg = [1000.0,\n  -900.0]"),
                "case.toml:4: mass.mass_kg: must be positive, got -900");
  ExpectBadCase("negative_nozzle_mass", EditCase(kMinimalCase, "mass_kg = 10.0", "mass_kg = -10.0"),
                "case.toml:15: nozzle.mass_kg: must be non-negative, got -10");
}

TEST(CaseLoader, InertiaNotPositiveDefinite) {
  ExpectBadCase("inertia_not_pd",
                EditCase(kMinimalCase, "Jzz_kg_m2 = [5000.0, 4500.0]\n",
                     "Jzz_kg_m2 = [5000.0, 4500.0]\nJxy_kg_m2 = [0.0, 3000.0]\n"),
                "case.toml:5: mass.Jxx_kg_m2: inertia tensor at time_s = 10 is not positive "
                "definite (principal moments -1428.17, 4500, 6018.17 kg m^2)");
  ExpectBadCase("inertia_triangle",
                EditCase(kMinimalCase, "Jxx_kg_m2 = [100.0, 90.0]", "Jxx_kg_m2 = [100.0, 9500.0]"),
                "case.toml:5: mass.Jxx_kg_m2: inertia tensor at time_s = 10 violates the triangle "
                "inequality of a rigid body (principal moments 4500, 4500, 9500 kg m^2)");
  ExpectBadCase("nozzle_inertia",
                EditCase(kMinimalCase, "inertia_cg_kg_m2 = [1.0, 2.0, 2.0]",
                     "inertia_cg_kg_m2 = [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, -2.0]]"),
                "case.toml:17: nozzle.inertia_cg_kg_m2: inertia tensor is not positive "
                "semi-definite (principal moments -2, 1, 2 kg m^2)");
}

TEST(CaseLoader, UnsortedTimeTable) {
  ExpectBadCase("unsorted_time",
                EditCase(kMinimalCase, "time_s = [0.0, 10.0]\nthrust_N", "time_s = [10.0, 0.0]\nthrust_N"),
                "case.toml:10: thrust.time_s: must be strictly increasing, got 0 after 10");
}

TEST(CaseLoader, UnknownKey) {
  ExpectBadCase("unknown_key",
                EditCase(kMinimalCase, "rod_damping_Ns_m = 100.0", "rod_dampng_Ns_m = 100.0"),
                "case.toml:25: piston1.rod_dampng_Ns_m: unknown key; did you mean 'rod_damping_Ns_m'?");
  ExpectBadCase("unknown_table",
                EditCase(kMinimalCase, "station_m = 8.0\n", "station_m = 8.0\n[imu.gyro]\nstation_m = 3.0\n"),
                "case.toml:49: imu.gyro: unknown key; known keys here: gyro2_station_m station_m");
}

TEST(CaseLoader, TablesFromCsvNameTheirFileAndLine) {
  const std::string text =
      EditCase(kMinimalCase,
           "time_s = [0.0, 10.0]\nmass_kg = [1000.0, 900.0]\ncg_station_m = [5.0, 5.5]\n"
           "Jxx_kg_m2 = [100.0, 90.0]\nJyy_kg_m2 = [5000.0, 4500.0]\nJzz_kg_m2 = [5000.0, 4500.0]\n",
           "csv = \"data/mass.csv\"\n");
  const fs::path file = WriteCase("csv_mass", text);
  fs::create_directories(file.parent_path() / "data");
  const std::string header = "time_s, mass_kg, cg_station_m, Jxx_kg_m2, Jyy_kg_m2, Jzz_kg_m2\n";
  std::ofstream(file.parent_path() / "data" / "mass.csv")
      << "# test\n" << header << "0, 1000, 5, 100, 5000, 5000\n10, 900, 5.5, 90, 4500, 4500\n";
  EXPECT_DOUBLE_EQ(ReadCaseFile(file, "case.toml").mass.cg_station(5.0), 5.25);

  std::ofstream(file.parent_path() / "data" / "mass.csv")
      << header << "0, 1000, 5, 100, 5000, 5000\n10, -900, 5.5, 90, 4500, 4500\n";
  EXPECT_EQ(ReadCaseError(file), "data/mass.csv:3: mass_kg: must be positive, got -900");
  std::ofstream(file.parent_path() / "data" / "mass.csv")
      << header << "10, 1000, 5, 100, 5000, 5000\n0, 900, 5.5, 90, 4500, 4500\n";
  EXPECT_EQ(ReadCaseError(file), "data/mass.csv:3: time_s: must be strictly increasing, got 0 after 10");
  std::ofstream(file.parent_path() / "data" / "mass.csv")
      << "time_s, mass_kg, cg_station_m, Jxx_kg_m2, Jyy_kg_m2, Jzz_kg_m2, Jxy_kgm2\n"
      << "0, 1000, 5, 100, 5000, 5000, 0\n";
  EXPECT_EQ(ReadCaseError(file), "data/mass.csv:1: Jxy_kgm2: unknown column; did you mean 'Jxx_kg_m2'?");
  fs::remove(file.parent_path() / "data" / "mass.csv");
  EXPECT_EQ(ReadCaseError(file), "case.toml:2: mass.csv: cannot open CSV file '" +
                                 (file.parent_path() / "data" / "mass.csv").string() + "'");
}

TEST(CaseLoader, EnvironmentAndControllerSections) {
  const std::string extra = R"(
[gnc.pitch]
type = "pid"
kp = 2.0
ki_1_s = 0.5
kd_s = 1.0
tau_filter_s = 0.02

[[gnc.pitch.filter]]
type = "notch"
freq_hz = 8.0
zeta_num = 0.01
zeta_den = 0.5

[gnc.pitch_programme]
time_s = [0.0, 10.0]
pitch_deg = [0.0, 9.0]

[environment.atmosphere]
model = "table"
altitude_m = [0.0, 1000.0]
temperature_K = [300.0, 293.5]
pressure_Pa = [100000.0, 88000.0]
density_kg_m3 = [1.16, 1.04]

[environment.wind]
altitude_m = [0.0, 1000.0]
speed_m_s = [10.0, 20.0]
direction_deg = [270.0, 270.0]

[environment.gust]
amplitude_m_s = 9.0
center_altitude_m = 500.0
thickness_m = 200.0
direction_deg = 270.0
)";
  const fs::path file = WriteCase("environment", EditCase(kMinimalCase, "[analysis]", extra + "\n[analysis]"));
  const VehicleCase c = ReadCaseFile(file, "case.toml");
  // Controller: PID times notch, 8 Hz notch depth zeta_num/zeta_den.
  const std::complex<double> s(0.0, 2 * std::numbers::pi * 8.0);
  const std::complex<double> pid = 2.0 + 0.5 / s + 1.0 * s / (0.02 * s + 1.0);
  EXPECT_NEAR(std::abs(Evaluate(c.gnc.pitch.At(0.0), s) / pid), 0.02, 1e-9);
  EXPECT_NEAR(c.gnc.pitch_programme(5.0), 4.5 * std::numbers::pi / 180, 1e-15);
  EXPECT_FALSE(c.environment.atmosphere.is_standard());
  EXPECT_NEAR(c.environment.atmosphere.At(500.0).pressure_Pa, std::sqrt(100000.0 * 88000.0), 1e-6);
  // West wind (from 270 deg) blows towards +y (east); gust adds 9 m/s at 500 m.
  EXPECT_NEAR(c.environment.wind.VelocityInertial(500.0).y(), 24.0, 1e-12);

  ExpectBadCase("bad_filter", EditCase(testing::ReadText(file), "type = \"notch\"", "type = \"nocth\""),
                "case.toml:59: gnc.pitch.filter[0].type: must be one of notch, lowpass2, lag, "
                "second_order, tf, got 'nocth'");
  ExpectBadCase("improper_tf",
                EditCase(testing::ReadText(file), "type = \"pid\"\nkp = 2.0\nki_1_s = 0.5\nkd_s = 1.0\ntau_filter_s = 0.02\n",
                     "type = \"tf\"\nnum = [1.0, 2.0, 3.0]\nden = [1.0, 1.0]\n"),
                "case.toml:51: gnc.pitch: transfer function is improper: numerator degree 2 exceeds "
                "denominator degree 1");
  ExpectBadCase("gust_thickness", EditCase(testing::ReadText(file), "thickness_m = 200.0", "thickness_m = 0.0"),
                "case.toml:83: environment.gust.thickness_m: must be positive, got 0");
  ExpectBadCase("wind_unsorted",
                EditCase(testing::ReadText(file), "altitude_m = [0.0, 1000.0]\nspeed_m_s", "altitude_m = [0.0,\n 0.0]\nspeed_m_s"),
                "case.toml:77: environment.wind.altitude_m: must be strictly increasing, got 0 after 0");
}

// The line of the first `needle` in `text` (1-based), for messages.
int FirstLineOf(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// A channel's numbers scheduled in flight time: each scheduled number is
// interpolated linearly between its knots and held outside them, and the
// channel at t is the one written out with the numbers of t.
TEST(CaseLoader, ScheduledChannelIsTheChannelOfTheNumbersAtEachTime) {
  const std::string extra = R"(
[gnc.pitch]
type = "pd"
tau_filter_s = 0.02

[gnc.pitch.schedule]
time_s = [86.0, 94.0]
kp = [2.0, 0.5]
kd_s = [0.8, 0.5]

[[gnc.pitch.filter]]
type = "lowpass2"
zeta = 0.7

[gnc.pitch.filter.schedule]
time_s = [80.0, 96.0]
freq_hz = [8.0, 3.0]

[[gnc.pitch.filter]]
type = "notch"
freq_hz = 15.0
zeta_num = 0.05
zeta_den = 0.35
)";
  const std::string text = EditCase(kMinimalCase, "[analysis]", extra + "\n[analysis]");
  const fs::path file = WriteCase("scheduled", text);
  const VehicleCase c = ReadCaseFile(file, "case.toml");
  ASSERT_TRUE(c.gnc.pitch.scheduled());
  EXPECT_FALSE(c.gnc.yaw.scheduled());
  EXPECT_EQ(c.gnc.pitch.knots(), (std::vector<double>{80.0, 86.0, 94.0, 96.0}));
  EXPECT_EQ(c.gnc.pitch.CheckedOrder({}), 5);
  const double two_pi = 2 * std::numbers::pi;
  auto written_out = [&](double kp, double kd, double lowpass_hz) {
    return Cascade(Cascade(Pd(kp, kd, 0.02), LowPass2(two_pi * lowpass_hz, 0.7)), Notch(two_pi * 15.0, 0.05, 0.35));
  };
  // (t, kp, kd, low-pass): held before the first knot and after the last,
  // linear between (at 90 s: half way for the PD, 5/8 of the way for the
  // low-pass).
  const std::vector<std::array<double, 4>> points = {
      {0.0, 2.0, 0.8, 8.0}, {86.0, 2.0, 0.8, 8.0 - 5.0 * 6.0 / 16.0}, {90.0, 1.25, 0.65, 8.0 - 5.0 * 10.0 / 16.0},
      {94.0, 0.5, 0.5, 8.0 - 5.0 * 14.0 / 16.0}, {108.0, 0.5, 0.5, 3.0}};
  for (const auto& [t, kp, kd, hz] : points) {
    const TransferFunction got = c.gnc.pitch.At(t), want = written_out(kp, kd, hz);
    ASSERT_EQ(got.den.size(), want.den.size()) << t;
    for (double w : {0.1, 3.0, 20.0, 60.0, 94.2, 300.0}) {
      const std::complex<double> s(0.0, w);
      EXPECT_LT(std::abs(Evaluate(got, s) - Evaluate(want, s)), 1e-12 * std::abs(Evaluate(want, s))) << t << " s, " << w;
    }
  }

  // Bad schedules: exit 2, file, line and key.
  const int schedule = FirstLineOf(text, "[gnc.pitch.schedule]");
  ExpectBadCase("sched_both", EditCase(text, "tau_filter_s = 0.02\n", "tau_filter_s = 0.02\nkp = 2.0\n"),
                "case.toml:" + std::to_string(schedule - 1) + ": gnc.pitch.kp: is also scheduled, on line " +
                    std::to_string(schedule + 3) + "; give it either as a number or in the schedule");
  ExpectBadCase("sched_length", EditCase(text, "kd_s = [0.8, 0.5]", "kd_s = [0.8, 0.5, 0.4]"),
                "case.toml:" + std::to_string(schedule + 3) +
                    ": gnc.pitch.schedule.kd_s: has 3 values but time_s has 2");
  ExpectBadCase("sched_order", EditCase(text, "time_s = [86.0, 94.0]", "time_s = [94.0, 86.0]"),
                "case.toml:" + std::to_string(schedule + 1) +
                    ": gnc.pitch.schedule.time_s: must be strictly increasing, got 86 after 94");
  ExpectBadCase("sched_rule", EditCase(text, "freq_hz = [8.0, 3.0]", "freq_hz = [8.0, -3.0]"),
                "case.toml:" + std::to_string(FirstLineOf(text, "freq_hz = [8.0, 3.0]")) +
                    ": gnc.pitch.filter[0].schedule.freq_hz: must be positive, got -3");
  ExpectBadCase("sched_nothing",
                EditCase(EditCase(text, "zeta = 0.7\n", "zeta = 0.7\nfreq_hz = 8.0\n"), "freq_hz = [8.0, 3.0]\n", ""),
                "case.toml:" + std::to_string(FirstLineOf(text, "time_s = [80.0, 96.0]") + 1) +
                    ": gnc.pitch.filter[0].schedule.time_s: the schedule gives no number of this stage in flight "
                    "time");
  ExpectBadCase("sched_unknown", EditCase(text, "kd_s = [0.8, 0.5]", "kd_s = [0.8, 0.5]\nki_1_s = [0.1, 0.2]"),
                "case.toml:" + std::to_string(schedule + 4) + ": gnc.pitch.schedule.ki_1_s: unknown key; known keys here: kd_s kp tau_filter_s time_s");
  // A derivative without its filter at one knot: improper there.
  ExpectBadCase("sched_improper",
                EditCase(EditCase(text, "tau_filter_s = 0.02\n", ""), "kd_s = [0.8, 0.5]",
                     "kd_s = [0.8, 0.5]\ntau_filter_s = [0.02, 0.0]"),
                "case.toml:" + std::to_string(schedule - 4) +
                    ": gnc.pitch: at the scheduled knot t = 94 s: an unfiltered derivative (tau = 0) is improper; "
                    "give a filter time constant");
  // The structure may not change: a derivative filter that vanishes at a
  // knot takes the PD's pole with it.
  ExpectBadCase("sched_structure",
                EditCase(EditCase(text, "tau_filter_s = 0.02\n", "kd_s = 0.0\n"), "kd_s = [0.8, 0.5]",
                     "tau_filter_s = [0.02, 0.0]"),
                "case.toml:" + std::to_string(schedule - 4) +
                    ": gnc.pitch: the schedule changes the controller's order from 1 at t = 86 s to 0 at t = 94 s; "
                    "a schedule may change the numbers of a channel, not its structure");
  const std::string tf = EditCase(text, "type = \"notch\"\nfreq_hz = 15.0\nzeta_num = 0.05\nzeta_den = 0.35\n",
                              "type = \"tf\"\nnum = [1.0]\nden = [0.01, 1.0]\n\n[gnc.pitch.filter.schedule]\n"
                              "time_s = [0.0, 1.0]\n");
  ExpectBadCase("sched_tf", tf,
                "case.toml:" + std::to_string(FirstLineOf(tf, "time_s = [0.0, 1.0]") - 1) +
                    ": gnc.pitch.filter[1].schedule: a stage given by num and den cannot be scheduled; give its "
                    "numbers (type \"pd\", \"pid\", \"gain\" or a filter type) and schedule those");
}

TEST(CaseLoader, PlantChecksGetTheCaseFile) {
  // A nozzle heavier than the vehicle passes the loader's own checks; the plant
  // refuses it, and the message names the case file and the line of the
  // whole-vehicle mass it is checked against.
  const fs::path file = WriteCase("plant_check", EditCase(kMinimalCase, "mass_kg = 10.0", "mass_kg = 2000.0"));
  const testing::RunResult r = RunCheck(file);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "lvlin: error: case.toml:3: mass.mass_kg: whole-vehicle mass at t = 0 s does not exceed the nozzle "
            "mass\n");
}

TEST(CaseLoader, TomlSyntaxError) {
  ExpectBadCase("syntax", EditCase(kMinimalCase, "station_m = 8.0", "station_m = = 8.0"),
                "case.toml:48: TOML syntax error (column 13): Error while parsing value: could not "
                "determine value type");
}

// ------------------------------------------------------------ [[nozzles]]
TEST(CaseLoader, SeveralNozzlesLoadWithTheirOwnThrustAndPistons) {
  const fs::path file = WriteCase("two_nozzles", TwoNozzleCase());
  const VehicleCase c = LoadCase(file);
  ASSERT_EQ(c.nozzles.size(), 2u);
  EXPECT_EQ(c.nozzles[0].name, "core");
  EXPECT_EQ(c.nozzles[1].name, "side");
  EXPECT_EQ(c.nozzles[1].nozzle.pivot_station, 1.0);
  EXPECT_EQ(c.nozzles[1].nozzle.pivot_y, 0.5);
  EXPECT_EQ(c.nozzles[1].nozzle.pivot_z, 0.0);
  EXPECT_EQ(c.nozzles[0].thrust.thrust(10.0), 10000.0);
  EXPECT_EQ(c.nozzles[1].thrust.thrust(10.0), 0.0);  // its own table
  EXPECT_EQ(c.nozzles[1].pistons[0].anchor, Eigen::Vector3d(1.5, 0.8, 0.0));
  EXPECT_EQ(c.nozzles[1].pistons[1].loop.position_gain, 40.0);
  // pivot_station_m means on the axis.
  const VehicleCase on_axis = LoadCase(WriteCase(
      "two_nozzles_station", EditCase(TwoNozzleCase(), "pivot_m = [1.0, 0.0, 0.0]", "pivot_station_m = 1.2")));
  EXPECT_EQ(on_axis.nozzles[0].nozzle.pivot_station, 1.2);
  EXPECT_EQ(on_axis.nozzles[0].nozzle.pivot_y, 0.0);
}

TEST(CaseLoader, SeveralNozzlesBadInput) {
  const std::string two = TwoNozzleCase();
  ExpectBadCase("nozzles_duplicate_name", EditCase(two, "name = \"side\"", "name = \"core\""),
                "case.toml:41: nozzles[1].name: duplicate nozzle name 'core' (also nozzles[0])");
  for (const std::string block : {"gnc", "piston2", "slice07"})
    EXPECT_EQ(ReadCaseError(WriteCase("nozzles_block_name_" + block,
                                      EditCase(two, "name = \"side\"", "name = \"" + block + "\""))),
              "case.toml:41: nozzles[1].name: '" + block +
                  "' is a block of the plant's signals (aero, body, gnc, gyro2, imu, load, mode, nozzle, thrust, "
                  "wind, pistonN, sliceNN); choose another name");
  EXPECT_EQ(ReadCaseError(WriteCase("nozzles_bad_name", EditCase(two, "name = \"side\"", "name = \"Side-1\""))),
            "case.toml:41: nozzles[1].name: 'Side-1' is not a lowercase identifier (a letter, then letters, "
            "digits or _), e.g. core, booster1");
  EXPECT_EQ(ReadCaseError(WriteCase("nozzles_coincident",
                                    EditCase(two, "pivot_m = [1.0, 0.5, 0.0]", "pivot_m = [1.0, 0.0, 0.0]"))),
            "case.toml:42: nozzles[1].pivot_m: coincides with the pivot of nozzles[0] ('core')");
  EXPECT_EQ(ReadCaseError(WriteCase("nozzles_both_pivots",
                                    EditCase(two, "pivot_m = [1.0, 0.5, 0.0]", "pivot_m = [1.0, 0.5, 0.0]\npivot_station_m = 1.0"))),
            "case.toml:43: nozzles[1].pivot_station_m: give the pivot either as pivot_m = [station, y_B, z_B] "
            "or as pivot_station_m (on the axis), not both");
  EXPECT_EQ(ReadCaseError(WriteCase("nozzles_no_pivot", EditCase(two, "pivot_m = [1.0, 0.5, 0.0]\n", ""))),
            "case.toml:40: nozzles[1].pivot_m: missing required key");
  // The second nozzle's thrust table is missing (its piston1 follows).
  const size_t at = two.find("[nozzles.thrust]", two.find("name = \"side\""));
  std::string no_thrust = two;
  no_thrust.erase(at, no_thrust.find("[nozzles.piston1]", at) - at);
  EXPECT_EQ(ReadCaseError(WriteCase("nozzles_no_thrust", no_thrust)), "case.toml:40: nozzles[1].thrust: missing required key");
  ExpectBadCase("nozzles_mixed_forms",
                EditCase(two, "[aero]", "[thrust]\ntime_s = [0.0]\nthrust_N = [1.0]\n\n[aero]"),
                "case.toml:71: thrust: [thrust] is the single-nozzle form; with [[nozzles]] give it inside each "
                "nozzle (nozzles.thrust, nozzles.piston1, ...), not both");
  EXPECT_EQ(ReadCaseError(WriteCase("nozzles_unknown_key",
                                    EditCase(two, "rod_stiffness_N_m = 1.0e7\n\n[nozzles.piston1.loop]\nposition_gain_1_s = 40.0\n"
                                              "rate_gain_Ns_m = 1000.0\n\n[nozzles.piston2]\nanchor_m = [1.5, 0.5, 0.3]",
                                         "rod_stifness_N_m = 1.0e7\n\n[nozzles.piston1.loop]\nposition_gain_1_s = 40.0\n"
                                         "rate_gain_Ns_m = 1000.0\n\n[nozzles.piston2]\nanchor_m = [1.5, 0.5, 0.3]"))),
            "case.toml:53: nozzles[1].piston1.rod_stiffness_N_m: missing required key; is "
            "'rod_stifness_N_m' on line 56 meant to be 'rod_stiffness_N_m'?");
  EXPECT_EQ(ReadCaseError(WriteCase("nozzles_mixing_size",
                                    EditCase(two, "[imu]", "[gnc]\nmixing_m_rad = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]\n\n[imu]"))),
            "case.toml:79: gnc.mixing_m_rad: expected 4 rows (piston1, piston2 of 2 nozzles) of 3 entries "
            "(pitch, yaw, roll), got 2 x 3");
}

}  // namespace
}  // namespace lvlin
