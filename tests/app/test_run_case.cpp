// `lvlin run` on the lift-off case (analysis/run_case.h): trim, the main
// model and the loop models, the analyses, the files; the simulation
// reference; and the CLI's bad-input behaviour (exit 2, nothing written).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "app/case_file.h"
#include "app/run_case.h"
#include "analysis/eigen_decomposition.h"
#include "analysis/margins.h"
#include "analysis/sensitivity.h"
#include "tests/utilities/run_lvlin.h"
#include "lib/errors.h"
#include "lib/model_io.h"
#include "models/case_loader.h"
#include "models/launch_vehicle_plant.h"

namespace lvlin {
namespace {

namespace fs = std::filesystem;
using testing::FreshTempDir;
using testing::ReadText;
using testing::RunLvlin;

using testing::kLiftoffCase;

const CaseFile& LiftoffFile() {
  static const CaseFile c = LoadCaseFile(kLiftoffCase);
  return c;
}
const VehicleCase& Liftoff() { return LiftoffFile().vehicle; }
const AnalysisRequest& LiftoffRequest() { return LiftoffFile().analysis; }

const RunCaseResult& LiftoffRun() {
  static const RunCaseResult r = RunCase(Liftoff(), LiftoffRequest());
  return r;
}

const LoopAnalysis& Loop(const RunCaseResult& r, const std::string& input) {
  for (const LoopAnalysis& l : r.report.loops)
    if (l.margins.input == input) return l;
  throw std::runtime_error("no loop at " + input);
}

// Every chosen residual of the trim below 1e-9 (scaled, 1/s), every tangent
// component reported; the untrimmed ones are the translational rates and the
// roll acceleration (no roll authority).
TEST(RunCase, LiftoffTrimsBelowTheToleranceAndReportsEveryResidual) {
  const RunCaseResult& r = LiftoffRun();
  ASSERT_EQ(static_cast<int>(r.trim.residuals.size()), r.main.model.num_states());
  int trimmed = 0;
  for (const TrimResidual& res : r.trim.residuals) {
    if (!res.trimmed) {
      EXPECT_TRUE(res.name.rfind("body.pos.", 0) == 0 || res.name.rfind("body.vel.", 0) == 0 ||
                  res.name == "body.rate.p")
          << res.name;
      continue;
    }
    ++trimmed;
    EXPECT_LT(std::abs(res.scaled), 1e-9) << res.name;
  }
  EXPECT_EQ(trimmed, r.main.model.num_states() - 7);  // translation and roll acceleration
  // The free vertical acceleration (T - W)/m is the one large untrimmed rate:
  // 2.30e6 N / 137 t - g, about 7 m/s^2.
  const auto& up = r.trim.residuals[3];
  EXPECT_EQ(up.name, "body.vel.x");
  EXPECT_GT(up.value, 5.0);
  EXPECT_LT(up.value, 9.0);
}

// Omitted openings mean the documented default, GNC open at gnc.piston_cmd,
// whatever else [analysis] names; `openings = []` asks for the closed vehicle.
TEST(RunCase, OmittedOpeningsOpenTheGncLoop) {
  const std::string text = ReadText(kLiftoffCase);
  const std::string with = "openings = [\"gnc.piston_cmd\"]\n";
  ASSERT_NE(text.find(with), std::string::npos);
  std::string omitted = text, closed = text;
  omitted.replace(omitted.find(with), with.size(), "");
  closed.replace(closed.find(with), with.size(), "openings = []\n");
  const fs::path dir = fs::path(kLiftoffCase).parent_path();
  const CaseFile a = LoadCaseText(omitted, "omitted.toml", dir, "omitted");
  const CaseFile b = LoadCaseText(closed, "closed.toml", dir, "closed");
  EXPECT_EQ(MainRequest(a.vehicle, a.analysis).openings, (std::vector<std::string>{"gnc.piston_cmd"}));
  EXPECT_TRUE(MainRequest(b.vehicle, b.analysis).openings.empty());
}

// A GNC channel of high order closed inside the plant is the channel closed
// by the analysis at its opening. The shipped channels are the PD, a
// second-order low-pass and a 15 Hz notch: fifth-order controllers whose
// companion form reaches a_n = 1.1e9. The pitch loop's model closed at
// gnc.pitch_cmd and the actuator loop's model (both GNC channels closed
// inside the plant) closed at its piston are the same vehicle with every
// loop closed, so they have the same poles. Before the plant balanced its
// controller realisation (models/transfer_function.h), the Jacobian's step
// of a controller state moved the command by radians into the actuator's
// limits: the plant-closed channel's first bending mode came out unstable
// (+0.048 1/s at 4.53 Hz) and the analysis-closed one stable.
TEST(RunCase, AHighOrderGncChannelClosedInThePlantIsTheChannelClosedAtItsOpening) {
  const VehicleCase& vehicle = Liftoff();
  ASSERT_EQ(Realize(vehicle.gnc.pitch.At(0.0)).order(), 5);
  const RunCaseResult r = RunCase(vehicle, LiftoffRequest());
  auto closed_poles = [&](const std::string& name) {
    for (const LinearizedLoop& l : r.loops)
      if (l.spec.name == name)
        return ComputeEigenvalues(CloseLoops(l.taylor.model, {0}, {0}, l.spec.sign).A);
    throw std::runtime_error("no loop " + name);
  };
  const Eigen::VectorXcd by_analysis = closed_poles("gnc.pitch"), by_plant = closed_poles("actuator.piston1");
  ASSERT_EQ(by_analysis.size(), by_plant.size());
  int matched = 0;
  for (const std::complex<double>& p : by_analysis) {
    if (std::abs(p) < 0.05) continue;  // the slow trajectory cluster (1e-3 rad/s), set apart by the margins
    double nearest = std::numeric_limits<double>::infinity();
    for (const std::complex<double>& q : by_plant) nearest = std::min(nearest, std::abs(p - q));
    EXPECT_LT(nearest, 1e-6 * std::abs(p)) << "pole " << p;
    EXPECT_LT(p.real(), 0.0) << "pole " << p;
    ++matched;
  }
  EXPECT_GT(matched, 30);
}

// A scheduled channel is linearised as the channel of its numbers at the
// flight time (frozen time): the shipped lift-off case at 90 s, half way
// through its gain schedule and 5/8 of the way through its low-pass's,
// against the same case with those numbers written out unscheduled
// (kp 1.25, kd 0.65 s, low-pass 5.5 Hz). Same trim, same models, same
// margins; and the schedule does move them (the 0 s numbers differ).
TEST(RunCase, AScheduledChannelIsTheChannelOfItsNumbersAtTheFlightTime) {
  std::string scheduled = ReadText(kLiftoffCase);
  const std::string at_zero = "flight_time_s = 0.0\nreference = \"case\"";
  ASSERT_NE(scheduled.find(at_zero), std::string::npos);
  scheduled.replace(scheduled.find(at_zero), at_zero.size(), "flight_time_s = 90.0\nreference = \"case\"");
  std::string written = scheduled;
  for (const char* ch : {"pitch", "yaw"}) {
    const std::string c = ch;
    const std::string from = "[gnc." + c + ".schedule]\ntime_s = [86.0, 94.0]\nkp     = [2.0,  0.5]\nkd_s   = [0.8,  0.5]\n";
    const std::string lp = "[gnc." + c + ".filter.schedule]\ntime_s  = [86.0, 94.0]\nfreq_hz = [8.0,  3.0]\n";
    ASSERT_NE(written.find(from), std::string::npos) << c;
    written.replace(written.find(from), from.size(), "");
    const std::string header = "[gnc." + c + "]\ntype = \"pd\"\n";
    ASSERT_NE(written.find(header), std::string::npos) << c;
    written.insert(written.find(header) + header.size(), "kp = 1.25\nkd_s = 0.65\n");
    ASSERT_NE(written.find(lp), std::string::npos) << c;
    written.replace(written.find(lp), lp.size(), "");
    const std::string zeta = "[[gnc." + c + ".filter]]\ntype = \"lowpass2\"\nzeta = 0.7\n";
    ASSERT_NE(written.find(zeta), std::string::npos) << c;
    written.insert(written.find(zeta) + zeta.size(), "freq_hz = 5.5\n");
  }
  const fs::path dir = fs::path(kLiftoffCase).parent_path();
  const CaseFile a = LoadCaseText(scheduled, "scheduled.toml", dir, "scheduled");
  const CaseFile b = LoadCaseText(written, "written.toml", dir, "written");
  ASSERT_TRUE(a.vehicle.gnc.pitch.scheduled());
  ASSERT_FALSE(b.vehicle.gnc.pitch.scheduled());
  const RunCaseResult ra = RunCase(a.vehicle, a.analysis), rb = RunCase(b.vehicle, b.analysis);
  ASSERT_EQ(ra.main.model.A.rows(), rb.main.model.A.rows());
  const double scale = rb.main.model.A.cwiseAbs().maxCoeff();
  EXPECT_LT((ra.main.model.A - rb.main.model.A).cwiseAbs().maxCoeff(), 1e-9 * scale);
  for (const char* in : {"gnc.pitch_cmd", "gnc.yaw_cmd"}) {
    const LoopMargins& ma = Loop(ra, in).margins;
    const LoopMargins& mb = Loop(rb, in).margins;
    ASSERT_EQ(ma.gain_crossovers.size(), mb.gain_crossovers.size()) << in;
    for (std::size_t i = 0; i < ma.gain_crossovers.size(); ++i) {
      EXPECT_NEAR(ma.gain_crossovers[i].freq_hz, mb.gain_crossovers[i].freq_hz, 1e-8) << in;
      EXPECT_NEAR(ma.gain_crossovers[i].phase_margin_deg, mb.gain_crossovers[i].phase_margin_deg, 1e-6) << in;
    }
  }
  // At 0 s the schedule holds its first numbers: a different loop.
  std::string early = scheduled;
  early.replace(early.find("flight_time_s = 90.0"), 20, "flight_time_s = 0.0");
  const CaseFile early_case = LoadCaseText(early, "early.toml", dir, "early");
  const RunCaseResult r0 = RunCase(early_case.vehicle, early_case.analysis);
  EXPECT_GT(std::abs(Loop(r0, "gnc.pitch_cmd").margins.gain_crossovers.front().freq_hz -
                     Loop(ra, "gnc.pitch_cmd").margins.gain_crossovers.front().freq_hz),
            0.01);
}

// A clamped nozzle ([nozzle] clamped = true) has no free angle or rate:
// the trim holds the nozzle at its initial (centred) angles with zero rates,
// leaves the angular accelerations as the affine offset (nothing steers the
// thrust) and the linear model does not read the rate states. The thrust's
// moment about the CG per nozzle angle is then the rigid control
// effectiveness -mu_c = -T l_c / J: at max q 1.92e6 N * 11.92 m /
// 5.57e6 kg m^2 = 4.109 1/s^2 (cases/maxq.toml's header, numbers to 3-4
// digits, hence 1 %). Before the fix the trim used the rate states as knobs
// and set nozzle.pitch_rate to whatever cancelled the moment.
TEST(RunCase, ClampedNozzleHasNoFreeAngleOrRate) {
  for (const char* name : {"liftoff.toml", "maxq.toml"}) {
    const std::string file = std::string(LVLIN_SOURCE_DIR) + "/cases/" + name;
    const std::string damping = "damping_Nms_rad = 9.97e3\n";
    std::string text = ReadText(file);
    ASSERT_NE(text.find(damping), std::string::npos) << name;
    text.replace(text.find(damping), damping.size(), damping + "clamped = true\n");
    const CaseFile clamped = LoadCaseText(text, name, fs::path(file).parent_path(), "clamped");
    const VehicleCase& vehicle = clamped.vehicle;
    ASSERT_TRUE(vehicle.nozzle.clamped);
    const RunCaseResult r = RunCase(vehicle, clamped.analysis);
    const LinearModel& m = r.main.model;
    const auto state = [&](const std::string& s) {
      const auto it = std::find(m.state_names.begin(), m.state_names.end(), s);
      EXPECT_NE(it, m.state_names.end()) << s;
      return static_cast<int>(it - m.state_names.begin());
    };
    const LaunchVehiclePlant plant(vehicle);
    const Eigen::VectorXd& x = r.trim.point.x;
    EXPECT_EQ(x.segment(plant.nozzle_angle().x, 2).norm(), 0.0) << name;
    EXPECT_EQ(x.segment(plant.nozzle_rate().x, 2).norm(), 0.0) << name;
    for (const char* s : {"nozzle.pitch", "nozzle.yaw", "nozzle.pitch_rate", "nozzle.yaw_rate"})
      EXPECT_EQ(m.A.row(state(s)).norm(), 0.0) << name << " " << s;  // held
    for (const char* s : {"nozzle.pitch_rate", "nozzle.yaw_rate"})
      EXPECT_EQ(m.A.col(state(s)).norm(), 0.0) << name << " " << s;  // not read
    for (const TrimResidual& res : r.trim.residuals) {
      const bool angular = res.name.rfind("body.rate.", 0) == 0, nozzle = res.name.rfind("nozzle.", 0) == 0;
      EXPECT_EQ(res.trimmed, !angular && !nozzle && res.name.rfind("body.pos.", 0) != 0 &&
                                 res.name.rfind("body.vel.", 0) != 0)
          << name << " " << res.name;
      if (res.trimmed) {
        EXPECT_LT(std::abs(res.scaled), 1e-9) << name << " " << res.name;
      }
    }
    if (std::string(name) == "maxq.toml") {
      EXPECT_NEAR(m.A(state("body.rate.q"), state("nozzle.pitch")), -4.109, 0.01 * 4.109);
      EXPECT_NEAR(m.A(state("body.rate.r"), state("nozzle.yaw")), -4.109, 0.01 * 4.109);
    }
  }
}

// Closed-loop responses (app/closed_loop_response.h) at max q: the linear
// model's unit step of each attitude command against the nonlinear model's
// 1e-4 rad step from the trim point, over 3 s; on-axis outputs within 2 %
// (the measured differences are 0.2 to 0.7 %: the frozen-time model against
// a flight whose mass and thrust change), the wind within 20 % (the
// vehicle's speed and dynamic pressure drift over the window). At lift-off
// (q = 0) the wind inputs and aerodynamic angles are left out.
TEST(RunCase, ClosedLoopStepMatchesTheNonlinearSmallStep) {
  RunCaseOptions o;
  o.closed_loop_responses = true;
  o.disk_margins = false;
  const CaseFile maxq = LoadCaseFile(std::string(LVLIN_SOURCE_DIR) + "/cases/maxq.toml");
  const RunCaseResult r = RunCase(maxq.vehicle, maxq.analysis, o);
  const ClosedLoopResponses& cl = r.closed_loop;
  ASSERT_EQ(cl.inputs.size(), 4u);
  EXPECT_TRUE(cl.request.openings.empty());
  const auto output = [&](const std::string& name) {
    const auto& n = cl.taylor.model.output_names;
    return static_cast<std::size_t>(std::find(n.begin(), n.end(), name) - n.begin());
  };
  for (const ClosedLoopInputResponse& in : cl.inputs) {
    ASSERT_EQ(in.relative_difference.size(), 6u) << in.input;
    EXPECT_EQ(in.step.time.size(), 301u);
    if (in.input == "gnc.pitch_ref" || in.input == "gnc.yaw_ref") {
      const std::string axis = in.input == "gnc.pitch_ref" ? "pitch" : "yaw";
      for (const std::string& out : {"body." + axis, "nozzle." + axis})
        EXPECT_LT(in.relative_difference[output(out)], 0.02) << in.input << " -> " << out;
      // The attitude follows its command with the PD loop's overshoot.
      const Eigen::Index body = static_cast<Eigen::Index>(output("body." + axis));
      EXPECT_GT(in.step.outputs.col(body).maxCoeff(), 1.2);
      EXPECT_LT(in.step.outputs.col(body).maxCoeff(), 1.7);
    } else {
      for (std::size_t j = 0; j < in.relative_difference.size(); ++j)
        EXPECT_LT(in.relative_difference[j], 0.2) << in.input << " -> " << cl.taylor.model.output_names[j];
    }
  }
  const ReportSection* section = nullptr;
  for (const ReportSection& sec : r.report.sections)
    if (sec.name == "closed_loop") section = &sec;
  ASSERT_NE(section, nullptr);
  EXPECT_EQ(section->json["inputs"].size(), 4u);

  const LaunchVehiclePlant liftoff(Liftoff());
  const LinearizationRequest lo = ClosedLoopRequest(liftoff, LiftoffRequest(), LiftoffRun().trim.point);
  EXPECT_EQ(lo.inputs, (std::vector<std::string>{"gnc.pitch_ref", "gnc.yaw_ref"}));
  EXPECT_EQ(lo.outputs.size(), 4u);
}

// [analysis.closed_loop] chooses the responses: here a piston command (the
// GNC's output, injected with every loop closed) to the piston's stroke, the
// nozzle and the attitude; the linear step matches the nonlinear 0.1 mm step
// to 2.0 % (the frozen-time model against a lift-off whose mass and thrust
// change over the 3 s window).
TEST(RunCase, CaseChoosesTheClosedLoopInputsAndOutputs) {
  AnalysisRequest a = LiftoffRequest();
  a.closed_loop_inputs = {"piston1.cmd"};
  a.closed_loop_outputs = {"piston1.pos", "nozzle.yaw", "body.yaw"};
  const LaunchVehiclePlant plant(Liftoff());
  const LinearizationRequest req = ClosedLoopRequest(plant, a, LiftoffRun().trim.point);
  EXPECT_EQ(req.inputs, a.closed_loop_inputs);
  EXPECT_EQ(req.outputs, a.closed_loop_outputs);
  RunCaseOptions o;
  o.closed_loop_responses = true;
  o.disk_margins = false;
  const RunCaseResult r = RunCase(Liftoff(), a, o);
  ASSERT_EQ(r.closed_loop.inputs.size(), 1u);
  const ClosedLoopInputResponse& in = r.closed_loop.inputs.front();
  EXPECT_EQ(in.input, "piston1.cmd");
  EXPECT_EQ(in.amplitude, ClosedLoopResponseOptions{}.attitude_step_rad);
  ASSERT_EQ(in.relative_difference.size(), 3u);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_LT(in.relative_difference[j], 0.03) << j;
  // Only the outputs' default is replaced when only they are given.
  AnalysisRequest outputs_only = LiftoffRequest();
  outputs_only.closed_loop_outputs = {"body.pitch"};
  const LinearizationRequest o2 = ClosedLoopRequest(plant, outputs_only, LiftoffRun().trim.point);
  EXPECT_EQ(o2.inputs, (std::vector<std::string>{"gnc.pitch_ref", "gnc.yaw_ref"}));
  EXPECT_EQ(o2.outputs, outputs_only.closed_loop_outputs);
}

// The sensitivity peak of every loop bounds its classical margins
// (analysis/sensitivity.h): gain margins at least Ms/(Ms-1) up and
// Ms/(Ms+1) down, phase margin at least 2 asin(1/(2 Ms)); the grid's peak
// is at most the true one, hence the small allowance.
TEST(RunCase, SensitivityPeakBoundsTheClassicalMargins) {
  for (const LoopAnalysis& l : LiftoffRun().report.loops) {
    const LoopSensitivity st = ComputeLoopSensitivity(l.loop_response);
    const SensitivityMarginBounds b = MarginBoundsFromPeak(std::pow(10.0, st.s_peak.peak_db / 20.0));
    for (const PhaseCrossover& p : l.margins.phase_crossovers) {
      if (p.gain_margin_db > 0) EXPECT_GE(p.gain_margin_db, b.gain_increase_db - 0.05) << l.margins.input;
      else EXPECT_LE(p.gain_margin_db, b.gain_reduction_db + 0.05) << l.margins.input;
    }
    for (const GainCrossover& g : l.margins.gain_crossovers)
      EXPECT_GE(std::abs(g.phase_margin_deg), b.phase_deg - 0.2) << l.margins.input;
    EXPECT_GT(st.s_peak.peak_db, 0.0) << l.margins.input;  // every loop crosses over
  }
}

// A tolerance far below round-off (1e-30 1/s) cannot be met by any iterate:
// the trim then stops at each residual's round-off floor (measured noise and
// Jacobian-propagated rounding, TrimOptions::roundoff_factor) instead of
// reporting a failure at round-off, and that floor is far below 1e-9.
TEST(RunCase, TrimAcceptsTheRoundoffFloorBelowAnUnreachableTolerance) {
  RunCaseOptions o;
  o.trim.tolerance = 1e-30;
  const RunCaseResult r = RunCase(Liftoff(), LiftoffRequest(), o);
  int trimmed = 0;
  for (const TrimResidual& res : r.trim.residuals) {
    if (!res.trimmed) continue;
    ++trimmed;
    EXPECT_LT(std::abs(res.scaled), 1e-10) << res.name;
  }
  EXPECT_GT(trimmed, 10);
  // Without the floor the same trim cannot converge.
  o.trim.roundoff_factor = 0.0;
  EXPECT_THROW(RunCase(Liftoff(), LiftoffRequest(), o), InputError);
}

// The main model has the case's request and signals; the report
// carries the trim point and every residual as sections.
TEST(RunCase, LiftoffMainModelAndReportSections) {
  const RunCaseResult& r = LiftoffRun();
  const LinearModel& m = r.main.model;
  EXPECT_EQ(m.input_names.front(), "piston1.cmd");
  EXPECT_EQ(m.num_inputs(), 5);
  EXPECT_GE(m.num_outputs(), 28);  // the case's list, gnc.piston_cmd a 2-vector
  ASSERT_EQ(r.report.bode.size(), 2u);
  EXPECT_EQ(r.report.bode[0].output, "nozzle.yaw");
  EXPECT_EQ(r.report.bode[1].output, "piston2.force");
  EXPECT_EQ(r.report.bode[0].freq_hz.front(), 0.01);
  EXPECT_EQ(r.report.bode[0].freq_hz.back(), 1000.0);
  ASSERT_EQ(r.report.loops.size(), 4u);
  EXPECT_FALSE(r.report.eigen.empty());
  const nlohmann::json j = ReportJson(r.report);
  ASSERT_TRUE(j.contains("trim"));
  ASSERT_TRUE(j.contains("residuals"));
  EXPECT_EQ(j["residuals"].size(), static_cast<size_t>(m.num_states()));
  EXPECT_EQ(j["trim"]["reference"], "case");
  EXPECT_GT(r.model_evaluations, r.trim.evaluations + r.main.evaluations);
}

// Piston 1 steers yaw. Below the TVC bandwidth the integral of the position
// loop holds the commanded stroke (TvcLoopParams): the geometric stroke is
// the command whatever the flexseal load and the rod's compression, so
//     nozzle.yaw / piston1.cmd = 1 / arm = 0.7407 rad/m
// and the static error is what is left at the lowest frequency of the case's
// grid (0.01 Hz, far below the integral's 0.87 Hz pole): the test asks for
// less than 0.1 % (1 % is the requirement). A proportional loop leaves
// k_L / (Kr Kp + k_L) = 19 % of the stroke behind against the spring.
TEST(RunCase, LiftoffBodeOfPiston1ToNozzleYawHasTheTvcLoopDcGain) {
  const VehicleCase& c = Liftoff();
  const PistonParams& p = c.pistons[0];
  ASSERT_GT(p.loop.integral_gain, 0.0);
  const double arm = 1.35;  // attach point 1.35 m out along +y_B (case comment)
  const double k_l = c.nozzle.stiffness_yaw / (arm * arm);
  const double dc = 1.0 / arm;
  const BodeCurve& b = LiftoffRun().report.bode[0];
  ASSERT_EQ(b.input, "piston1.cmd");
  const double g0 = std::abs(b.response.front());
  EXPECT_NEAR(g0, dc, 1e-3 * dc);
  EXPECT_NEAR(b.phase_deg.front(), 0.0, 1.0);
  // Piston 2 (pitch) barely feels piston 1: the cross-coupling force is far
  // below piston 1's own load.
  const BodeCurve& x = LiftoffRun().report.bode[1];
  EXPECT_LT(std::abs(x.response.front()), 1e-2 * k_l * dc * arm);
}

// GNC loops (pitch, yaw; symmetric vehicle: the same numbers) have their
// rigid-body gain crossover (the first) near 0.52 Hz, the case's design
// note: |(kp + kd s) mu_c / s^2| = 1 at w^2 = (6.59 + sqrt(6.59^2 + 4 * 41.2)) / 2
// with kp = 2, kd = 0.8 s, mu_c = 3.21 1/s^2 (w = 3.24 rad/s, 0.516 Hz;
// the actuator holds the commanded angle, so it adds only its lag), with a
// finite, positive phase margin, and a rigid-body
// gain margin against a gain increase between 1 and 5 Hz; bending modes may
// add crossings above. The actuator loops cross near 10 Hz.
TEST(RunCase, LiftoffMarginsAreFiniteAndPhysicallySensible) {
  const RunCaseResult& r = LiftoffRun();
  for (const std::string ch : {"gnc.pitch_cmd", "gnc.yaw_cmd"}) {
    const LoopMargins& m = Loop(r, ch).margins;
    EXPECT_EQ(Loop(r, ch).sign, -1.0);
    ASSERT_GE(m.gain_crossovers.size(), 1u) << m.note;
    EXPECT_NEAR(m.gain_crossovers[0].freq_hz, 0.516, 0.03);
    for (const GainCrossover& g : m.gain_crossovers) {
      EXPECT_TRUE(std::isfinite(g.phase_margin_deg));
      EXPECT_GT(g.freq_hz, 0.01);
    }
    EXPECT_GT(m.gain_crossovers[0].phase_margin_deg, 30.0);
    EXPECT_LT(m.gain_crossovers[0].phase_margin_deg, 45.0);
    EXPECT_TRUE(std::isfinite(m.gain_crossovers[0].delay_margin_s));
    bool upper = false;
    for (const PhaseCrossover& p : m.phase_crossovers) {
      EXPECT_TRUE(std::isfinite(p.gain_margin_db));
      EXPECT_TRUE(p.freq_hz == 0.0 || p.freq_hz >= 0.01) << p.freq_hz;  // the case's band
      if (p.freq_hz > 1.0 && p.freq_hz < 5.0) {
        upper = true;
        EXPECT_GT(p.gain_margin_db, 8.0);
        EXPECT_LT(p.gain_margin_db, 25.0);
      }
    }
    EXPECT_TRUE(upper) << m.note;
  }
  const LoopMargins& p = Loop(r, "gnc.pitch_cmd").margins;
  const LoopMargins& y = Loop(r, "gnc.yaw_cmd").margins;
  EXPECT_NEAR(p.gain_crossovers[0].phase_margin_deg, y.gain_crossovers[0].phase_margin_deg, 0.1);
  for (const std::string a : {"piston1.motor_cmd", "piston2.motor_cmd"}) {
    const LoopMargins& m = Loop(r, a).margins;
    ASSERT_GE(m.gain_crossovers.size(), 1u) << m.note;
    EXPECT_GT(m.gain_crossovers[0].freq_hz, 5.0);
    EXPECT_LT(m.gain_crossovers[0].freq_hz, 20.0);
    EXPECT_GT(m.gain_crossovers[0].phase_margin_deg, 45.0);
    // Broken one at a time with the GNC loop closed: the vehicle with every
    // loop closed is stable, whichever loop is opened to measure it.
    EXPECT_TRUE(m.closed_loop_stable) << a << ": " << m.note;
  }
}

// The disk margin of each loop (analysis/disk_margins.h) never exceeds its
// classical margins; the loop sets' loop-at-a-time margins (diagonal of the
// set's S, from one model with every loop of the set opened) are the loops'
// own disk margins (each from its own model) to linearisation accuracy; the
// simultaneous margin is at most the smallest of them.
void ExpectDiskMarginsConsistent(const RunCaseResult& r, const std::vector<std::string>& sets) {
  for (const LoopAnalysis& l : r.report.loops) {
    ASSERT_TRUE(l.disk.has_value()) << l.margins.input;
    const LoopDiskMargin& d = *l.disk;
    ASSERT_EQ(d.status, DiskMarginStatus::kComputed) << d.input << ": " << d.note;
    EXPECT_GT(d.margin.alpha, 0.1) << d.input;
    for (const PhaseCrossover& pc : l.margins.phase_crossovers) {
      if (pc.gain_margin_db < 0) EXPECT_GE(d.margin.gain_margin_lower_db, pc.gain_margin_db - 1e-6) << d.input;
      else EXPECT_LE(d.margin.gain_margin_upper_db, pc.gain_margin_db + 1e-6) << d.input;
    }
    for (const GainCrossover& gc : l.margins.gain_crossovers)
      EXPECT_LE(d.margin.phase_margin_deg, std::abs(gc.phase_margin_deg) + 1e-6) << d.input;
  }
  ASSERT_EQ(r.loop_sets.size(), sets.size());
  for (std::size_t s = 0; s < sets.size(); ++s) {
    const LinearizedLoopSet& ls = r.loop_sets[s];
    EXPECT_EQ(ls.set.name, sets[s]);
    ASSERT_EQ(ls.disk.status, DiskMarginStatus::kComputed) << ls.disk.note;
    ASSERT_EQ(ls.disk.loop_at_a_time.size(), ls.set.loops.size());
    EXPECT_EQ(ls.disk.bound_is_exact, ls.set.loops.size() <= 3);
    for (std::size_t i = 0; i < ls.set.loops.size(); ++i) {
      const DiskMargin& lat = ls.disk.loop_at_a_time[i];
      EXPECT_LE(ls.disk.simultaneous.alpha, lat.alpha + 1e-12) << ls.set.loops[i].name;
      const LoopDiskMargin& own = *Loop(r, ls.set.loops[i].input).disk;
      EXPECT_NEAR(lat.alpha, own.margin.alpha, 1e-5 * own.margin.alpha) << ls.set.loops[i].name;
      EXPECT_NEAR(lat.freq_hz, own.margin.freq_hz, 1e-3 * own.margin.freq_hz) << ls.set.loops[i].name;
    }
  }
}

TEST(RunCase, LiftoffDiskMarginsOfEachLoopAndOfTheLoopSets) {
  const RunCaseResult& r = LiftoffRun();
  ExpectDiskMarginsConsistent(r, {"gnc", "actuators"});
  // Pitch and yaw are nearly decoupled at lift-off: the simultaneous margin
  // is within 1 % of the smaller loop-at-a-time one.
  const MultiLoopDiskMargin& gnc = r.loop_sets[0].disk;
  const double smaller = std::min(gnc.loop_at_a_time[0].alpha, gnc.loop_at_a_time[1].alpha);
  EXPECT_GT(gnc.simultaneous.alpha, 0.99 * smaller);
  // With the second bending modes gain-stabilised by the notch, each GNC
  // loop's disk margin binds at the rigid-body crossover, between the gain
  // crossover (0.49 Hz) and the phase crossover (1.5 Hz), far below the
  // first bending mode (4.5 Hz).
  for (const CsiReport& csi : r.csi) {
    const LoopAnalysis& l = Loop(r, csi.input);
    ASSERT_FALSE(l.margins.gain_crossovers.empty()) << csi.input;
    ASSERT_FALSE(csi.modes.empty()) << csi.input;
    const double f = l.disk->margin.freq_hz;
    EXPECT_GT(f, 0.8 * l.margins.gain_crossovers.front().freq_hz) << csi.input << " binds at " << f << " Hz";
    EXPECT_LT(f, 0.5 * csi.modes.front().mode_freq_hz) << csi.input << " binds at " << f << " Hz";
  }
  const nlohmann::json j = ReportJson(r.report);
  ASSERT_TRUE(j.contains("disk_margins"));
  EXPECT_EQ(j["disk_margins"].size(), 2u);
  EXPECT_EQ(j["disk_margins"][0]["set"], "gnc");
  EXPECT_EQ(j["disk_margins"][0]["loops"], nlohmann::json({"gnc.pitch", "gnc.yaw"}));
  EXPECT_EQ(j["disk_margins"][0]["loop_at_a_time"].size(), 2u);
  for (const auto& m : j["margins"]) {
    ASSERT_TRUE(m.contains("disk_margin")) << m["input"];
    EXPECT_EQ(m["disk_margin"]["skew"], 0.0);
    EXPECT_EQ(m["disk_margin"]["status"], "computed");
  }
  const std::string md = ReportMarkdown(r.report);
  EXPECT_NE(md.find("## Disk margins, loops together"), std::string::npos);
  EXPECT_NE(md.find("- Disk margin (skew 0): alpha "), std::string::npos);
}

// The written folder: four exports per model, report.json/.md.
TEST(RunCase, WritesExportsAndReports) {
  const fs::path dir = FreshTempDir("run_case_write") / "out";
  RunCaseResult r = LiftoffRun();
  RunCaseOptions o;
  o.plots = false;
  WriteRunOutput(r, dir, o);
  for (const std::string model : {"model_main", "model_gnc.pitch", "model_gnc.yaw",
                                  "model_actuator.piston1", "model_actuator.piston2"}) {
    for (const std::string f : {"model.mat", "model.json", "mtx/A.mtx", "mtx/D.mtx", "csv/A.csv",
                                "csv/names.json"})
      EXPECT_TRUE(fs::exists(dir / model / f)) << model << "/" << f;
  }
  EXPECT_TRUE(fs::exists(dir / "report.json"));
  EXPECT_TRUE(fs::exists(dir / "report.md"));
  const LinearModel back = ImportLinearModel(dir / "model_main" / "model.mat");
  EXPECT_EQ(back.A, r.main.model.A);
  const std::string md = ReadText(dir / "report.md");
  EXPECT_NE(md.find("Trim point"), std::string::npos);
  EXPECT_NE(md.find("body.vel.x"), std::string::npos);
}

// analysis.reference = "simulation": the nominal flight to t = 8 s (past the
// 6 s vertical rise, into the pitch-over) gives a moving, pitched vehicle, and
// the trim still converges from there.
TEST(RunCase, SimulationReferenceFliesToTheFlightTimeAndTrims) {
  AnalysisRequest a = LiftoffRequest();
  a.reference = ReferenceKind::kSimulation;
  a.flight_time = 8.0;
  a.freq_points = 50;
  RunCaseOptions o;
  o.simulation_step = 2e-3;
  const RunCaseResult r = RunCase(Liftoff(), a, o);
  EXPECT_EQ(r.reference.steps, 4000);
  const Eigen::VectorXd& x = r.reference.final_state;
  EXPECT_GT(x(3), 30.0);  // climbing at tens of m/s after 8 s
  for (const TrimResidual& res : r.trim.residuals)
    if (res.trimmed) {
      EXPECT_LT(std::abs(res.scaled), 1e-9) << res.name;
    }
  EXPECT_EQ(ReportJson(r.report)["trim"]["reference"], "simulation");
  // Not the case's state: the linearisation point has the velocity flown.
  EXPECT_NEAR(r.trim.point.x(3), x(3), 1e-12);
  EXPECT_GT(r.main.model.A.cwiseAbs().maxCoeff(), 0.0);
}

TEST(RunCase, SimulationReferenceNeedsALaterFlightTime) {
  AnalysisRequest a = LiftoffRequest();
  a.reference = ReferenceKind::kSimulation;
  a.flight_time = 0.0;
  try {
    RunCase(Liftoff(), a);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("analysis.flight_time_s: with reference = \"simulation\""),
              std::string::npos)
        << e.what();
  }
}

// A trim that cannot converge (one LM iteration allowed) is an InputError
// that lists the remaining residuals.
TEST(RunCase, NonConvergingTrimListsTheResiduals) {
  RunCaseOptions o;
  o.trim.max_iterations = 1;
  try {
    RunCase(Liftoff(), LiftoffRequest(), o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(": trim: trim did not converge (1 iterations"), std::string::npos) << msg;
    EXPECT_NE(msg.find("residuals above 1e-09 1/s (scaled) and above their round-off floor: "), std::string::npos) << msg;
  }
}

// The CSI check of the GNC loops: one report per loop, the first bending
// mode of the loop's plane (mode.pitch1 in the pitch loop) checked, criteria
// labelled as lvlin defaults when the case has no [criteria].
TEST(RunCase, CsiChecksTheGncLoopsBendingModes) {
  const RunCaseResult& r = LiftoffRun();
  ASSERT_EQ(r.csi.size(), 2u);
  EXPECT_EQ(r.csi[0].input, "gnc.pitch_cmd");
  ASSERT_FALSE(r.csi[0].modes.empty());
  EXPECT_EQ(r.csi[0].modes[0].name, "mode.pitch1");
  ASSERT_EQ(r.csi[0].modes.size(), 3u);  // three modes per plane, each once
  for (const CsiModeResult& m : r.csi[0].modes) EXPECT_EQ(m.name.rfind("mode.pitch", 0), 0u);
  EXPECT_EQ(r.csi[0].modes[2].name, "mode.pitch3");
  EXPECT_TRUE(r.csi[0].criteria.user_set.empty());
  const nlohmann::json j = ReportJson(r.report);
  ASSERT_TRUE(j.contains("csi"));
  EXPECT_EQ(j["csi"].size(), 2u);
  EXPECT_EQ(j["csi"][1]["loop"], "gnc.yaw");
  EXPECT_NE(ReportMarkdown(r.report).find("(lvlin default)"), std::string::npos);
}

// The GNC loops' Nichols curves pass through every bending-mode mark and every
// crossing: their frequencies are points of the drawn curve, and the mark's
// gain is the curve's there (the 400-point report grid alone misses a
// lightly damped peak by decibels); and the curve is refined where it turns.
TEST(RunCase, NicholsCurvesPassThroughTheModeMarksAndCrossings) {
  const RunCaseResult& r = LiftoffRun();
  for (const std::string input : {"gnc.pitch_cmd", "gnc.yaw_cmd"}) {
    const LoopAnalysis& l = Loop(r, input);
    const BodeCurve& c = l.loop_response;
    ASSERT_EQ(l.nichols_marks.size(), 3u) << input;
    auto at = [&](double f_hz) {
      const auto it = std::find(c.freq_hz.begin(), c.freq_hz.end(), f_hz);
      return it == c.freq_hz.end() ? -1 : static_cast<int>(it - c.freq_hz.begin());
    };
    for (const NicholsMark& m : l.nichols_marks) {
      const int i = at(m.freq_hz);
      ASSERT_GE(i, 0) << input << " " << m.label;
      EXPECT_NEAR(c.mag_db[i], m.gain_db, 1e-6) << input << " " << m.label;
    }
    for (const GainCrossover& g : l.margins.gain_crossovers) {
      const int i = at(g.freq_hz);
      ASSERT_GE(i, 0) << input << " gain crossover " << g.freq_hz;
      EXPECT_NEAR(c.mag_db[i], 0.0, 1e-6);
    }
    for (const PhaseCrossover& p : l.margins.phase_crossovers) {
      if (p.freq_hz > c.freq_hz.front() && p.freq_hz < c.freq_hz.back()) {
        EXPECT_GE(at(p.freq_hz), 0);
      }
    }
    EXPECT_TRUE(std::is_sorted(c.freq_hz.begin(), c.freq_hz.end()));
    // Refined until no step turns the phase by more than 5 deg or the gain
    // by more than 1 dB.
    double phase_step = 0, gain_step = 0;
    for (std::size_t i = 0; i + 1 < c.freq_hz.size(); ++i) {
      phase_step = std::max(phase_step, std::abs(c.phase_deg[i + 1] - c.phase_deg[i]));
      gain_step = std::max(gain_step, std::abs(c.mag_db[i + 1] - c.mag_db[i]));
    }
    EXPECT_LE(phase_step, 5.0) << input;
    EXPECT_LE(gain_step, 1.0) << input;
    EXPECT_LT(c.freq_hz.size(), 6000u) << input;
  }
}

// --- The command -------------------------------------------------------------

std::string CopyCase(const fs::path& dir, const std::string& edit_from, const std::string& edit_to) {
  for (const auto& e : fs::directory_iterator(fs::path(LVLIN_SOURCE_DIR) / "cases"))
    if (e.path().extension() == ".csv") fs::copy_file(e.path(), dir / e.path().filename());
  std::string text = ReadText(kLiftoffCase);
  if (!edit_from.empty()) {
    const size_t at = text.find(edit_from);
    if (at == std::string::npos) throw std::runtime_error("not in the case: " + edit_from);
    text.replace(at, edit_from.size(), edit_to);
  }
  std::ofstream(dir / "case.toml") << text;
  return (dir / "case.toml").string();
}

TEST(RunCommand, LiftoffWritesTheOutputFolder) {
  const fs::path dir = FreshTempDir("run_cmd_liftoff");
  const auto r = RunLvlin("run '" + kLiftoffCase + "' --out out --no-plots", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("lvlin run: wrote out"), std::string::npos) << r.out;
  for (const std::string f : {"report.json", "report.md", "model_main/model.mat",
                              "model_gnc.pitch/model.json", "model_actuator.piston1/mtx/A.mtx"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  const nlohmann::json j = nlohmann::json::parse(ReadText(dir / "out" / "report.json"));
  EXPECT_EQ(j["margins"].size(), 4u);
  EXPECT_EQ(j["trim"]["reference"], "case");
}

TEST(RunCommand, UnknownClosedLoopSignalNamesFileLineAndKey) {
  const fs::path dir = FreshTempDir("run_cmd_closed_loop_signal");
  const std::string c = CopyCase(dir, "[[analysis.bode]]\n",
                                 "[analysis.closed_loop]\ninputs = [\"gnc.pitch_ref\"]\noutputs = [\"body.pich\"]\n\n"
                                 "[[analysis.bode]]\n");
  const std::string text = ReadText(c);
  const size_t at = text.find("outputs = [\"body.pich\"]");
  const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
  const auto r = RunLvlin("check case.toml", dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err, "lvlin: error: case.toml:" + std::to_string(line) +
                       ": analysis.closed_loop.outputs: unknown signal 'body.pich'; closest known: body.pitch "
                       "body.roll body.speed\n");
}

TEST(RunCommand, UnknownSignalInAnalysisNamesFileLineAndKey) {
  const fs::path dir = FreshTempDir("run_cmd_signal");
  const std::string c = CopyCase(dir, "output = \"nozzle.yaw\"", "output = \"nozle.yaw\"");
  const std::string text = ReadText(c);
  const size_t at = text.find("output = \"nozle.yaw\"");
  const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
  const auto r = RunLvlin("run case.toml --out out", dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("lvlin: error: case.toml:" + std::to_string(line) +
                       ": analysis.bode[0].output: unknown signal 'nozle.yaw'; closest known: "
                       "nozzle.yaw"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// A consistency check of the plant (not of a single value) names the line
// of the case file where the parameter is written.
TEST(RunCommand, PlantConsistencyErrorsNameTheCaseFileLine) {
  const fs::path dir = FreshTempDir("run_cmd_plant_line");
  const std::string case_file = CopyCase(dir, "[nozzle]\npivot_station_m = 2.0\nmass_kg = 800.0",
                                         "[nozzle]\npivot_station_m = 2.0\nmass_kg = 2.0e5");
  const auto r = RunLvlin("run case.toml --out out", dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err, "lvlin: error: case.toml:24: mass: whole-vehicle mass at t = 0 s does not exceed the nozzle mass\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// [analysis] frequency_response_method chooses the evaluation of every
// response of the run: the sparse path gives the lift-off margins of the
// default (dense) one; bordered is refused for a model without the
// structure, at the case key and naming the model; a bad word is refused.
TEST(RunCase, FrequencyResponseMethodOfTheCase) {
  AnalysisRequest a = LiftoffRequest();
  a.frequency_response_method = FrequencyResponseMethod::kSparse;
  const RunCaseResult sparse = RunCase(Liftoff(), a);
  const LoopMargins& d = Loop(LiftoffRun(), "gnc.pitch_cmd").margins;
  const LoopMargins& s = Loop(sparse, "gnc.pitch_cmd").margins;
  ASSERT_EQ(s.gain_crossovers.size(), d.gain_crossovers.size());
  for (std::size_t i = 0; i < s.gain_crossovers.size(); ++i) {
    EXPECT_NEAR(s.gain_crossovers[i].freq_hz, d.gain_crossovers[i].freq_hz, 1e-9 * d.gain_crossovers[i].freq_hz);
    EXPECT_NEAR(s.gain_crossovers[i].phase_margin_deg, d.gain_crossovers[i].phase_margin_deg, 1e-6);
  }
  ASSERT_EQ(s.phase_crossovers.size(), d.phase_crossovers.size());
  for (std::size_t i = 0; i < s.phase_crossovers.size(); ++i) {
    EXPECT_NEAR(s.phase_crossovers[i].freq_hz, d.phase_crossovers[i].freq_hz, 1e-9 * d.phase_crossovers[i].freq_hz);
    EXPECT_NEAR(s.phase_crossovers[i].gain_margin_db, d.phase_crossovers[i].gain_margin_db, 1e-6);
  }
  // No static margin: L(0) lies among the slow trajectory poles.
  EXPECT_GT(d.phase_crossovers.front().freq_hz, 0.0);
}

TEST(RunCommand, FrequencyResponseMethodErrorsNameTheCaseKey) {
  const fs::path dir = FreshTempDir("run_cmd_method");
  CopyCase(dir, "[analysis]\n", "[analysis]\nfrequency_response_method = \"bordered\"\n");
  const auto r = RunLvlin("run case.toml --out out", dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err.rfind("lvlin: error: case.toml:", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(": analysis.frequency_response_method: bordered: the state matrix is not bordered block "
                       "diagonal"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("use auto, dense or sparse (model main)\n"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  const fs::path bad = FreshTempDir("run_cmd_method_word");
  CopyCase(bad, "[analysis]\n", "[analysis]\nfrequency_response_method = \"fast\"\n");
  const auto w = RunLvlin("run case.toml --out out", bad);
  EXPECT_EQ(w.status, 2) << w.err;
  EXPECT_NE(w.err.find(": analysis.frequency_response_method: must be one of"), std::string::npos) << w.err;
  EXPECT_NE(w.err.find(", got 'fast'\n"), std::string::npos) << w.err;
  EXPECT_FALSE(fs::exists(bad / "out"));
}

TEST(RunCommand, DiskMarginSkewIsCheckedAtTheCaseKey) {
  for (const auto& [value, problem] : std::vector<std::pair<std::string, std::string>>{
           {"1.5", "must be in [-1, 1], got 1.5"}, {"-2", "must be in [-1, 1], got -2"}}) {
    const fs::path dir = FreshTempDir("run_cmd_skew");
    const std::string c = CopyCase(dir, "[analysis]\n", "[analysis]\ndisk_margin_skew = " + value + "\n");
    const std::string text = ReadText(c);
    const size_t at = text.find("disk_margin_skew");
    const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
    for (const std::string cmd : {"check case.toml", "run case.toml --out out"}) {
      const auto r = RunLvlin(cmd, dir);
      EXPECT_EQ(r.status, 2) << r.err;
      EXPECT_EQ(r.err, "lvlin: error: case.toml:" + std::to_string(line) + ": analysis.disk_margin_skew: " +
                           problem + "\n");
      EXPECT_FALSE(fs::exists(dir / "out"));
    }
  }
  const fs::path dir = FreshTempDir("run_cmd_skew_word");
  CopyCase(dir, "[analysis]\n", "[analysis]\ndisk_margin_skew = \"balanced\"\n");
  const auto r = RunLvlin("check case.toml", dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(": analysis.disk_margin_skew: "), std::string::npos) << r.err;
}

TEST(RunCommand, MissingCaseFileExits2AndWritesNothing) {
  const fs::path dir = FreshTempDir("run_cmd_missing");
  const auto r = RunLvlin("run nowhere.toml --out out", dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("nowhere.toml"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// A trim that cannot converge: the rate and stroke limits saturate a piston
// (a 1 mm stroke limit cannot hold the nozzle against the thrust
// misalignment), so the rotational rates cannot all vanish.
TEST(RunCommand, NonConvergingTrimExits2ListsResidualsAndWritesNothing) {
  const fs::path dir = FreshTempDir("run_cmd_trim");
  CopyCase(dir, "misalignment_yaw_deg = 0.0", "misalignment_yaw_deg = 3.0");
  std::string text = ReadText(dir / "case.toml");
  const std::string from = "stroke_limit_m = 0.141        # docs/references.md §3";
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "stroke_limit_m = 0.001");
  std::ofstream(dir / "case.toml") << text;
  const auto r = RunLvlin("run case.toml --out out", dir);
  EXPECT_EQ(r.status, 2) << r.err << r.out;
  EXPECT_NE(r.err.find("trim did not converge"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("residuals above 1e-09 1/s (scaled) and above their round-off floor: "), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}


TEST(RunCommand, CriteriaFromTheCaseAndBadCriteriaKeys) {
  const fs::path dir = FreshTempDir("run_cmd_criteria");
  CopyCase(dir, "[analysis]\n", "[criteria]\nrigid_phase_margin_deg = 35.0\n\n[analysis]\n");
  const auto ok = RunLvlin("run case.toml --out out --no-plots", dir);
  ASSERT_EQ(ok.status, 0) << ok.err;
  EXPECT_NE(ReadText(dir / "out" / "report.md").find("35 deg (case)"), std::string::npos);
  const fs::path bad = FreshTempDir("run_cmd_criteria_bad");
  CopyCase(bad, "[analysis]\n", "[criteria]\nrigid_phase_margn_deg = 35.0\n\n[analysis]\n");
  const auto r = RunLvlin("run case.toml --out out", bad);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(": criteria.rigid_phase_margn_deg: unknown key"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(bad / "out"));
}

// ------------------------------------------------------------ heavy lifter
// cases/heavy_lift.toml: a core and four boosters, five gimballed nozzles.
const RunCaseResult& HeavyLiftRun() {
  static const CaseFile c = LoadCaseFile(std::string(LVLIN_SOURCE_DIR) + "/cases/heavy_lift.toml");
  static const RunCaseResult r = RunCase(c.vehicle, c.analysis);
  return r;
}

// The trim frees every piston command and trims every nozzle's states and
// the roll acceleration (the boosters give roll authority): only the
// translational rates stay untrimmed. At lift-off, symmetric, the trim is the
// undeflected vehicle.
// Three GNC channels (pitch, yaw, roll): the D-scaled bound is still mu.
TEST(RunCase, HeavyLiftDiskMarginsOfTheThreeGncChannels) {
  const RunCaseResult& r = HeavyLiftRun();
  ExpectDiskMarginsConsistent(r, {"gnc", "actuators"});
  EXPECT_EQ(r.loop_sets[0].set.loops.size(), 3u);
}

TEST(RunCase, HeavyLiftTrimsEveryNozzleAndRoll) {
  const RunCaseResult& r = HeavyLiftRun();
  const int n = r.main.model.num_states();
  // rigid body (tangent), 5 nozzles, 3 PD + low-pass controllers, 6 modes, 10 TVC integrals
  EXPECT_EQ(n, 13 - 1 + 8 * 5 + 9 + 12 + 10);
  int trimmed = 0;
  for (const TrimResidual& res : r.trim.residuals) {
    if (!res.trimmed) {
      EXPECT_TRUE(res.name.rfind("body.pos.", 0) == 0 || res.name.rfind("body.vel.", 0) == 0) << res.name;
      continue;
    }
    ++trimmed;
    EXPECT_LT(std::abs(res.scaled), 1e-9) << res.name;
  }
  EXPECT_EQ(trimmed, n - 6);
  // Thrust 1.0e7 N on 600 t: (T - W) / m = 6.9 m/s^2 up.
  EXPECT_NEAR(r.trim.residuals[3].value, 1.0e7 / 6.0e5 - 9.80, 0.05);
  EXPECT_EQ(r.main.model.input_names.front(), "core.piston1.cmd");
}

// The core's yaw actuator holds the commanded stroke (integral action):
// DC gain 1 / arm to 0.1 %; booster1's nozzle feels it only through
// the vehicle's motion (far below); all five loops of the case have margins.
TEST(RunCase, HeavyLiftBodesAndLoops) {
  const RunCaseResult& r = HeavyLiftRun();
  const VehicleCase c = LoadCase(std::string(LVLIN_SOURCE_DIR) + "/cases/heavy_lift.toml");
  const NozzleAssemblyParams& core = c.nozzles[0];
  const PistonParams& p = core.pistons[0];
  const double arm = 1.35;
  ASSERT_GT(p.loop.integral_gain, 0.0);
  const double dc = 1.0 / arm;
  ASSERT_EQ(r.report.bode.size(), 3u);
  const BodeCurve& b = r.report.bode[0];
  EXPECT_EQ(b.input, "core.piston1.cmd");
  EXPECT_EQ(b.output, "core.nozzle.yaw");
  EXPECT_NEAR(std::abs(b.response.front()), dc, 1e-3 * dc);
  const BodeCurve& x = r.report.bode[1];
  EXPECT_EQ(x.output, "booster1.nozzle.yaw");
  EXPECT_LT(std::abs(x.response.front()), 1e-2 * dc);
  EXPECT_GT(std::abs(x.response.front()), 0.0);
  ASSERT_EQ(r.report.loops.size(), 5u);
  for (const std::string ch : {"gnc.pitch_cmd", "gnc.yaw_cmd", "gnc.roll_cmd"}) {
    const LoopMargins& m = Loop(r, ch).margins;
    ASSERT_GE(m.gain_crossovers.size(), 1u) << ch << ": " << m.note;
    EXPECT_GT(m.gain_crossovers[0].phase_margin_deg, 20.0) << ch;
  }
  // Pitch and yaw of the symmetric vehicle are the same loop.
  EXPECT_NEAR(Loop(r, "gnc.pitch_cmd").margins.gain_crossovers[0].freq_hz,
              Loop(r, "gnc.yaw_cmd").margins.gain_crossovers[0].freq_hz, 1e-6);
  // Roll: the four boosters' thrust at 3.5 m on the roll inertia,
  // mu = 4 T r / Jxx = 5.9 1/s^2, crosses a PD (1, 0.4 s) above pitch.
  EXPECT_GT(Loop(r, "gnc.roll_cmd").margins.gain_crossovers[0].freq_hz,
            Loop(r, "gnc.pitch_cmd").margins.gain_crossovers[0].freq_hz);
  for (const std::string a : {"core.piston1.motor_cmd", "booster1.piston2.motor_cmd"})
    EXPECT_GE(Loop(r, a).margins.gain_crossovers.size(), 1u) << a;
  // The case's attitude controller meets the default CSI criteria: rigid
  // phase margin about 42 deg (>= 30), bending modes stabilised, every GNC
  // loop closed-loop stable.
  ASSERT_EQ(r.csi.size(), 3u);
  for (const CsiReport& csi : r.csi) {
    EXPECT_TRUE(csi.pass) << csi.input;
    EXPECT_TRUE(csi.closed_loop_stable) << csi.input;
  }
  EXPECT_NEAR(Loop(r, "gnc.pitch_cmd").margins.gain_crossovers[0].phase_margin_deg, 42.4, 1.0);
}

TEST(RunCommand, HeavyLiftWritesTheOutputFolder) {
  const fs::path dir = FreshTempDir("run_heavy_lift");
  const auto r = RunLvlin("run '" + std::string(LVLIN_SOURCE_DIR) + "/cases/heavy_lift.toml' --out out --no-plots", dir);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out" / "report.md"));
  const auto check = RunLvlin("check '" + std::string(LVLIN_SOURCE_DIR) + "/cases/heavy_lift.toml'", dir);
  EXPECT_EQ(check.status, 0) << check.err;
  EXPECT_NE(check.out.find("thrust 10000000 N (5 nozzles)"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("booster4.nozzle      pivot station 2.000 m (y 0.000, z -3.500 m)"), std::string::npos)
      << check.out;
}

}  // namespace
}  // namespace lvlin
