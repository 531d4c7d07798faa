// Control-structure interaction classification (analysis/csi.h) on
// constructed loops whose bending peaks are known in closed form.
//
// A bending mode enters a loop here as the factor
//     F(s) = (s^2 + 2 zz wm s + wm^2) / (s^2 + 2 zp wm s + wm^2),   zz > zp,
// whose magnitude peaks exactly at wm with |F(j wm)| = zz / zp and zero phase
// there (F(j wm) is real). So L = L_r F peaks at about |L_r(j wm)| zz / zp with
// the phase of L_r(j wm); away from wm, F's phase swings by up to +-90 deg.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include <nlohmann/json.hpp>

#include "analysis/csi.h"
#include "app/case_criteria.h"
#include "analysis/eigen_table.h"
#include "lib/errors.h"
#include "lib/toml_reader.h"
#include "models/transfer_function.h"
#include "tests/analysis/test_math.h"
#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

using testing::kPi;
constexpr double kModeHz = 5.0;
const double kWm = 2 * kPi * kModeHz;

LinearModel ModelOf(const TransferFunction& tf) {
  const SisoStateSpace ss = Realize(tf);
  LinearModel m;
  m.A = ss.A;
  m.B = ss.B;
  m.C = ss.C;
  m.D = Eigen::MatrixXd::Constant(1, 1, ss.D);
  for (int i = 0; i < ss.order(); ++i) {
    m.state_names.push_back("x" + std::to_string(i + 1));
    m.state_units.push_back("1");
  }
  m.input_names = {"gnc.pitch_cmd"};
  m.output_names = {"imu.att.pitch"};
  m.input_units = m.output_units = {"rad"};
  return m;
}

TransferFunction ModeFactor(double wm, double zz, double zp) {
  return {{1, 2 * zz * wm, wm * wm}, {1, 2 * zp * wm, wm * wm}};
}

// k * p / (s + p) (times -1 if `negative`), the loop seen by the mode.
TransferFunction Lag(double k, double p) { return {{k * p}, {1, p}}; }

using testing::Db;

struct ModeCase {
  TransferFunction loop;
  double expected_peak_db;
  double expected_phase_deg;
};

// A first-order lag of gain |L_r(j wm)| = 10^(lr_db/20) and phase
// phase_deg in (-90, 0) (or +180 added when flipped), times F with zz/zp = 10.
ModeCase MakeCase(double lr_db, double lag_phase_deg, bool flipped) {
  const double p = kWm / std::tan(-lag_phase_deg * kPi / 180);
  const double k = std::pow(10, lr_db / 20) * std::hypot(kWm, p) / p;
  TransferFunction lr = Lag(flipped ? -k : k, p);
  const std::complex<double> at = Evaluate(lr, {0, kWm});
  return {Cascade(lr, ModeFactor(kWm, 0.05, 0.005)), Db(std::abs(at) * 10), std::arg(at) * 180 / kPi};
}

const std::vector<CsiMode> kMode = {{"pitch1", kModeHz, 0.005}};

TEST(Csi, GainStabilisedModeAtItsKnownPeak) {
  const ModeCase c = MakeCase(-30.0, -45.0, false);  // peak -10 dB
  EXPECT_NEAR(c.expected_peak_db, -10.0, 1e-12);
  const CsiReport r = AnalyzeCsi(ModelOf(c.loop), 0, 0, +1.0, kMode);
  ASSERT_EQ(r.modes.size(), 1u);
  const CsiModeResult& m = r.modes[0];
  EXPECT_NEAR(m.peak_gain_db, c.expected_peak_db, 0.01);
  EXPECT_NEAR(m.peak_freq_hz, kModeHz, 1e-3 * kModeHz);
  EXPECT_NEAR(m.peak_phase_deg, -45.0, 0.5);
  EXPECT_EQ(m.classification, CsiClass::kGainStabilised);
  EXPECT_TRUE(m.pass);
  EXPECT_TRUE(m.gain_crossovers.empty());
  EXPECT_TRUE(r.pass);
  EXPECT_EQ(m.reason, "peak -10.0 dB at 5.000 Hz is at or below -6.0 dB");
  EXPECT_NEAR(m.window_lo_hz, kModeHz / 1.25, 1e-12);
}

TEST(Csi, PhaseStabilisedModeCrossesZeroDbAwayFromMinus180) {
  const ModeCase c = MakeCase(-10.0, -45.0, false);  // peak +10 dB, phase -45 deg
  const CsiReport r = AnalyzeCsi(ModelOf(c.loop), 0, 0, +1.0, kMode);
  const CsiModeResult& m = r.modes[0];
  EXPECT_NEAR(m.peak_gain_db, 10.0, 0.01);
  EXPECT_EQ(m.classification, CsiClass::kPhaseStabilised);
  ASSERT_EQ(m.gain_crossovers.size(), 2u);  // up and down through 0 dB around the peak
  for (const auto& g : m.gain_crossovers) EXPECT_GE(std::abs(g.phase_margin_deg), 30.0);
  EXPECT_GE(m.phase_distance_deg, 30.0);
  EXPECT_LT(m.phase_distance_deg, 135.0);  // the swing of F moved the phase towards -180
  EXPECT_TRUE(r.closed_loop_stable);
  EXPECT_TRUE(r.pass) << (r.violations.empty() ? "" : r.violations[0]);
}

TEST(Csi, ModeAboveAttenuationNearMinus180IsAViolation) {
  // Peak -3 dB: not gain-stabilised; phase about -170 deg: not phase-stabilised.
  const ModeCase c = MakeCase(-23.0, -10.0, true);
  EXPECT_NEAR(c.expected_phase_deg, 170.0, 1e-9);
  const CsiReport r = AnalyzeCsi(ModelOf(c.loop), 0, 0, +1.0, kMode);
  const CsiModeResult& m = r.modes[0];
  EXPECT_NEAR(m.peak_gain_db, -3.0, 0.01);
  EXPECT_NEAR(std::abs(m.peak_phase_deg), 170.0, 0.5);
  EXPECT_EQ(m.classification, CsiClass::kViolation);
  EXPECT_FALSE(m.pass);
  EXPECT_LT(m.phase_distance_deg, 10.5);
  EXPECT_FALSE(r.pass);
  ASSERT_FALSE(r.violations.empty());
  EXPECT_EQ(r.violations[0].rfind("bending mode 'pitch1' (5.000 Hz): peak -3.0 dB at 5.000 Hz is above -6.0 dB and "
                                  "the phase comes within ", 0),
            0u)
      << r.violations[0];
  EXPECT_NE(r.violations[0].find("criteria 6 dB (lvlin default) attenuation, 30 deg (lvlin default) phase"),
            std::string::npos);

  // A case that asks for only 2 dB attenuation accepts the same mode.
  CsiCriteria relaxed;
  relaxed.flex_gain_attenuation_db = 2.0;
  relaxed.user_set = {"flex_gain_attenuation_db"};
  const CsiReport r2 = AnalyzeCsi(ModelOf(c.loop), 0, 0, +1.0, kMode, relaxed);
  EXPECT_EQ(r2.modes[0].classification, CsiClass::kGainStabilised);
  EXPECT_EQ(relaxed.Describe("flex_gain_attenuation_db"), "2 dB (case)");
}

TEST(Csi, RigidBodyAndAerodynamicMargins) {
  // PD attitude loop on an aerodynamically unstable airframe with an actuator:
  //   L = K (s + z) / (s^2 - mu) * wa^2 / (s^2 + 2 za wa s + wa^2)
  // L(0) = -K z / mu: the static phase crossover, the low-frequency
  // (gain-reduction) margin 20 log10(K z / mu) (G7: stable needs K z > mu).
  const double mu = 4.0, z = 1.0, wa = 60.0, za = 0.7;
  const TransferFunction act = {{wa * wa}, {1, 2 * za * wa, wa * wa}};
  // A bending mode at 150 rad/s rides on the loop, above the actuator where
  // |L_r| is about -35 dB: with zz/zp = 10 it peaks near -15 dB.
  const double wm = 150.0;
  const std::vector<CsiMode> mode = {{"pitch1", wm / (2 * kPi), 0.005}};
  auto loop = [&](double K) { return Cascade(Cascade({{K, K * z}, {1, 0, -mu}}, act), ModeFactor(wm, 0.05, 0.005)); };

  const CsiReport r = AnalyzeCsi(ModelOf(loop(16.0)), 0, 0, +1.0, mode);
  ASSERT_FALSE(r.rigid.empty());
  const CsiRigidCheck& aero = r.rigid.front();
  EXPECT_EQ(aero.kind, "gain margin (low frequency, aerodynamic)");
  EXPECT_EQ(aero.freq_hz, 0.0);
  EXPECT_NEAR(aero.value, Db(16.0 * z / mu), 1e-6);  // 12.04 dB
  EXPECT_TRUE(aero.pass);
  bool has_pm = false;
  for (const auto& c : r.rigid)
    if (c.kind == "phase margin") {
      has_pm = true;
      EXPECT_GT(c.value, 30.0);
    }
  EXPECT_TRUE(has_pm);
  EXPECT_TRUE(r.closed_loop_stable);
  EXPECT_EQ(r.modes[0].classification, CsiClass::kGainStabilised);
  EXPECT_LT(r.modes[0].peak_gain_db, -10.0);
  EXPECT_TRUE(r.pass) << (r.violations.empty() ? "" : r.violations[0]);
  // Every rigid check is a crossover of margins.h outside the mode window.
  EXPECT_EQ(r.rigid.size(), r.margins.gain_crossovers.size() + r.margins.phase_crossovers.size());

  // K z / mu = 1.6: stable, but only 4.08 dB of gain reduction left.
  const CsiReport low = AnalyzeCsi(ModelOf(loop(6.4)), 0, 0, +1.0, mode);
  EXPECT_TRUE(low.closed_loop_stable);
  EXPECT_FALSE(low.pass);
  ASSERT_EQ(low.violations.size(), 1u);
  EXPECT_EQ(low.violations[0],
            "rigid body gain margin (low frequency, aerodynamic) 4.08 dB at 0.000 Hz is below 6 dB (lvlin default)");
}

TEST(Csi, ModesFromEigenTableAndModalData) {
  std::vector<EigenEntry> table(3);
  table[0].value = {-0.1, 15.0};
  table[0].freq_hz = 2.39;
  table[0].damping = 0.0067;
  table[0].dominant = {"mode01.eta", "mode01.eta_dot"};
  table[1].value = {-0.1, -15.0};  // conjugate: skipped
  table[1].dominant = {"mode01.eta"};
  table[2].value = {-20, 40};
  table[2].freq_hz = 7.1;
  table[2].dominant = {"nozzle.pitch"};
  const auto modes = CsiModesFromEigenTable(table);
  ASSERT_EQ(modes.size(), 1u);
  EXPECT_EQ(modes[0].name, "mode01");
  EXPECT_EQ(modes[0].freq_hz, 2.39);
  EXPECT_EQ(modes[0].damping_ratio, 0.0067);

  ModalCondition c;
  BendingMode a;
  a.name = "pitch1";
  a.omega_rad_s = 18.9;  // G7 Appendix A, t = 72 s, mode 1
  a.damping_ratio = 0.005;
  BendingMode b = a;
  b.name = "yaw1";
  b.plane = BendingPlane::kYaw;
  c.modes = {a, b};
  const auto pitch = CsiModesFromModalCondition(c, BendingPlane::kPitch);
  ASSERT_EQ(pitch.size(), 1u);
  EXPECT_NEAR(pitch[0].freq_hz, 18.9 / (2 * kPi), 1e-15);
}

TEST(Csi, CriteriaFromCaseFile) {
  const TomlDocument doc = TomlDocument::Parse(
      "[criteria]\nflex_gain_attenuation_db = 9\nrigid_phase_margin_deg = 35.0\n", "case.toml");
  const CsiCriteria c = ReadCsiCriteria(doc.root().Table("criteria"));
  EXPECT_EQ(c.flex_gain_attenuation_db, 9.0);
  EXPECT_EQ(c.rigid_phase_margin_deg, 35.0);
  EXPECT_EQ(c.aero_gain_margin_db, 6.0);
  EXPECT_FALSE(c.IsDefault("rigid_phase_margin_deg"));
  EXPECT_TRUE(c.IsDefault("aero_gain_margin_db"));
  EXPECT_EQ(c.Describe("aero_gain_margin_db"), "6 dB (lvlin default)");

  const TomlDocument bad = TomlDocument::Parse("[criteria]\nflex_phase_margin_deg = -30\n", "case.toml");
  EXPECT_EQ(testing::InputErrorOf([&] { ReadCsiCriteria(bad.root().Table("criteria")); }),
            "case.toml:2: criteria.flex_phase_margin_deg: must be positive, got -30");
}

TEST(Csi, ReportTableJsonAndNicholsZones) {
  const ModeCase c = MakeCase(-30.0, -45.0, false);
  const CsiReport r = AnalyzeCsi(ModelOf(c.loop), 0, 0, +1.0, kMode);
  const std::string md = CsiMarkdown(r);
  EXPECT_NE(md.find("### CSI: gnc.pitch_cmd -> imu.att.pitch (sign +1)"), std::string::npos) << md;
  EXPECT_NE(md.find("| mode pitch1 (gain-stabilised) | 5.000 Hz | peak -10.0 dB, phase -4"), std::string::npos) << md;
  EXPECT_NE(md.find("peak <= -6 dB (lvlin default) or phase distance >= 30 deg (lvlin default) | pass |"),
            std::string::npos)
      << md;
  const nlohmann::json j = CsiJson(r);
  EXPECT_EQ(j["modes"][0]["classification"], "gain-stabilised");
  EXPECT_NEAR(j["modes"][0]["peak_gain_db"].get<double>(), -10.0, 0.01);
  EXPECT_TRUE(j["modes"][0]["phase_distance_deg"].is_null());  // never above -6 dB
  EXPECT_EQ(j["criteria"]["flex_gain_attenuation_db"]["default"], true);

  CsiCriteria k;
  k.flex_phase_margin_deg = 45;
  const auto zones = CsiExclusionZones(k);
  ASSERT_EQ(zones.size(), 2u);
  EXPECT_EQ(zones[0].label, "rigid");
  EXPECT_EQ(zones[0].phase_min_deg, -210.0);
  EXPECT_EQ(zones[0].gain_min_db, -6.0);
  EXPECT_EQ(zones[0].gain_max_db, 6.0);
  EXPECT_EQ(zones[1].phase_max_deg, -135.0);
  EXPECT_EQ(zones[1].gain_min_db, -6.0);
  EXPECT_TRUE(std::isinf(zones[1].gain_max_db));
}

}  // namespace
}  // namespace lvlin
