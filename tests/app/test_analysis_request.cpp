// The analysis request (app/analysis_request.h): the case file's [analysis]
// read with its defaults, its signal names checked for their syntax and
// against the plant's registry with file, line and key (exact text), by the
// application's case reader and through `lvlin check` (exit 2, nothing
// written); the reference vehicle's request of the tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "app/analysis_request.h"
#include "app/case_file.h"
#include "app/run_case.h"
#include "lib/errors.h"
#include "lib/signals.h"
#include "lib/toml_reader.h"
#include "models/case_loader.h"
#include "models/launch_vehicle_plant.h"
#include "tests/utilities/test_vehicle.h"
#include "tests/utilities/input_error.h"
#include "tests/utilities/minimal_case.h"
#include "tests/utilities/run_lvlin.h"

namespace lvlin {
namespace {

namespace fs = std::filesystem;
using testing::EditCase;
using testing::kMinimalCase;

// Writes `text` as case.toml in a fresh folder `name`; returns the file.
fs::path WriteCase(const std::string& name, const std::string& text) {
  return testing::WriteText(testing::ScratchDir(name) / "case.toml", text);
}

// The whole case as `lvlin` reads it (app/case_file.h), named case.toml in
// messages.
CaseFile Load(const std::string& text) {
  return LoadCaseText(text, "case.toml", testing::FreshTempDir("load"), "case");
}

// The reader's message and `lvlin check`'s: exit 2, the same text, nothing written.
void ExpectBadCase(const std::string& name, const std::string& text, const std::string& message) {
  EXPECT_EQ(testing::InputErrorOf([&] { Load(text); }), message) << name;
  const fs::path file = WriteCase(name, text);
  const testing::RunResult r = testing::RunLvlin("check case.toml", file.parent_path());
  EXPECT_EQ(r.status, 2) << name;
  EXPECT_EQ(r.err, "lvlin: error: " + message + "\n") << name;
  EXPECT_EQ(r.out, "") << name;
  EXPECT_EQ(testing::FilesIn(file.parent_path()), std::vector<std::string>{"case.toml"}) << name;
}

TEST(AnalysisRequest, MinimalCaseReadsWithDefaultsAndTheLineOfEveryName) {
  const TomlDocument doc = TomlDocument::Parse(kMinimalCase, "case.toml", testing::FreshTempDir("minimal"));
  std::vector<SignalNameUse> names;
  const AnalysisRequest a = ReadAnalysisRequest(doc.root().Table("analysis"), 2.5, names);
  EXPECT_EQ(a.flight_time, 2.5);  // the initial time given
  EXPECT_EQ(a.reference, ReferenceKind::kCase);
  EXPECT_EQ(a.frequency_response_method, FrequencyResponseMethod::kAuto);
  EXPECT_EQ(a.freq_points, 400);
  EXPECT_DOUBLE_EQ(a.freq_min_hz, 0.01);
  EXPECT_DOUBLE_EQ(a.freq_max_hz, 1000.0);
  EXPECT_DOUBLE_EQ(a.slow_pole_limit_hz, 2e-3);
  EXPECT_EQ(a.disk_margin_skew, 0.0);
  EXPECT_TRUE(a.bode.empty());
  EXPECT_TRUE(a.loops.empty());
  ASSERT_EQ(names.size(), 5u);
  EXPECT_EQ(names[3].name, "piston2.force");
  EXPECT_EQ(*names[3].where.line, 52);
  EXPECT_EQ(names[3].where.key, "analysis.outputs");
  EXPECT_EQ(names[3].injected_as, "");
  EXPECT_EQ(names[0].injected_as, "an input point");
  EXPECT_EQ(names[4].injected_as, "a loop opening");
}

// The flight time defaults to the case's initial.time_s; the reference and
// the frequency-response method are read into their types.
TEST(AnalysisRequest, FlightTimeDefaultsToTheInitialTimeAndChoicesAreTyped) {
  const std::string text = EditCase(kMinimalCase, "[analysis]\n",
                                    "[initial]\ntime_s = 4.0\n\n[analysis]\nreference = \"simulation\"\n"
                                    "frequency_response_method = \"bordered\"\n");
  const CaseFile c = Load(text);
  EXPECT_EQ(c.analysis.flight_time, 4.0);
  EXPECT_EQ(c.analysis.reference, ReferenceKind::kSimulation);
  EXPECT_EQ(ToString(c.analysis.reference), "simulation");
  EXPECT_EQ(c.analysis.frequency_response_method, FrequencyResponseMethod::kBordered);
  const CaseFile given = Load(EditCase(text, "reference = ", "flight_time_s = 6.5\nreference = "));
  EXPECT_EQ(given.analysis.flight_time, 6.5);
  EXPECT_EQ(Load(kMinimalCase).analysis.flight_time, 0.0);  // no [initial]: t = 0
}

TEST(AnalysisRequest, ShippedLiftoffRequest) {
  const CaseFile c = LoadCaseFile(fs::path(LVLIN_SOURCE_DIR) / "cases" / "liftoff.toml");
  EXPECT_EQ(c.analysis.bode.size(), 2u);
  EXPECT_EQ(c.analysis.bode[0].input, "piston1.cmd");
  EXPECT_EQ(c.analysis.bode[0].output, "nozzle.yaw");
  EXPECT_EQ(c.analysis.bode[1].output, "piston2.force");
  EXPECT_DOUBLE_EQ(c.analysis.freq_max_hz, 1000.0);
}

// The vehicle's reader leaves [analysis] and [criteria] to the application:
// a typo there passes ReadCaseFile and is refused by LoadCaseFile.
TEST(AnalysisRequest, TheVehicleReaderLeavesTheApplicationSectionsToTheirReaders) {
  const std::string text = EditCase(kMinimalCase, "openings = ", "freq_pionts = 10\nopenings = ");
  const fs::path file = WriteCase("typo", text);
  EXPECT_EQ(ReadCaseFile(file, "case.toml").imu.station, 8.0);
  EXPECT_EQ(testing::InputErrorOf([&] { Load(text); }),
            "case.toml:53: analysis.freq_pionts: unknown key; did you mean 'freq_points'?");
}

TEST(AnalysisRequest, BadSignalName) {
  ExpectBadCase("bad_signal",
                EditCase(kMinimalCase, "\"nozzle.yaw\", \"piston2.force\"", "\"nozzle.yaw\", \"Piston2 force\""),
                "case.toml:52: analysis.outputs: 'Piston2 force' is not a signal name (dotted "
                "lowercase, e.g. piston1.cmd)");
}

TEST(AnalysisRequest, UnknownSignalAgainstRegistry) {
  const TomlDocument doc = TomlDocument::Parse(kMinimalCase, "case.toml", testing::FreshTempDir("registry"));
  std::vector<SignalNameUse> names;
  ReadAnalysisRequest(doc.root().Table("analysis"), 0.0, names);
  SignalRegistry reg;
  const int a = reg.Add("piston1.cmd", "m"), b = reg.Add("piston2.cmd", "m");
  reg.Add("nozzle.yaw", "rad");
  reg.Add("piston2.pos", "m");
  reg.AddGroup("gnc.piston_cmd", {a, b});
  EXPECT_EQ(testing::InputErrorOf([&] { CheckSignalNames(names, reg); }),
            "case.toml:52: analysis.outputs: unknown signal 'piston2.force'; closest "
            "known: piston2.pos piston2.cmd piston1.cmd");
}

TEST(AnalysisRequest, UnknownSignalThroughCheckCommand) {
  // Names are checked against the signals the plant registers.
  ExpectBadCase("unknown_signal", EditCase(kMinimalCase, "\"nozzle.yaw\", ", "\"nozle.yaw\", "),
                "case.toml:52: analysis.outputs: unknown signal 'nozle.yaw'; closest known: nozzle.yaw "
                "body.yaw nozzle.pitch");
}

TEST(AnalysisRequest, ReadoutsAreNeitherInputPointsNorOpenings) {
  // nozzle.pitch is recorded from the state; as an input point it passed
  // check and run and gave an all-zero column of B and D.
  ExpectBadCase("readout_input", EditCase(kMinimalCase, "inputs = [\"piston1.cmd\", ", "inputs = [\"nozzle.pitch\", "),
                "case.toml:51: analysis.inputs: 'nozzle.pitch' is an output point only (the plant "
                "records it; no block reads it through the signal router): as an input point it would change "
                "nothing");
  ExpectBadCase("readout_opening",
                EditCase(kMinimalCase, "openings = [\"gnc.piston_cmd\"]", "openings = [\"body.rate.q\"]"),
                "case.toml:53: analysis.openings: 'body.rate.q' is an output point only (the plant "
                "records it; no block reads it through the signal router): as a loop opening it would change "
                "nothing");
}

TEST(AnalysisRequest, SingleNozzleNamesDoNotExistOnAVehicleWithSeveral) {
  const std::string unprefixed = EditCase(testing::TwoNozzleCase(), "\"core.nozzle.yaw\", \"side.piston2.force\"",
                                          "\"nozzle.yaw\", \"side.piston2.force\"");
  EXPECT_EQ(testing::InputErrorOf([&] { Load(unprefixed); }),
            "case.toml:83: analysis.outputs: unknown signal 'nozzle.yaw'; closest known: "
            "body.yaw core.nozzle.yaw side.nozzle.yaw");
}

// The tests' request of the reference vehicle names signals its plant
// registers, and is the main request and the loops lvlin runs.
TEST(AnalysisRequest, ReferenceVehicleRequestNamesItsPlantsSignals) {
  const VehicleCase vehicle = testing::TestVehicle();
  const AnalysisRequest a = testing::TestVehicleRequest();
  const LaunchVehiclePlant plant(vehicle);
  std::vector<SignalNameUse> names;
  for (const std::string& n : a.inputs) names.push_back({n, {}, "an input point"});
  for (const std::string& n : a.outputs) names.push_back({n, {}, ""});
  for (const std::string& n : a.openings) names.push_back({n, {}, "a loop opening"});
  for (const LoopSpec& l : a.loops) {
    names.push_back({l.input, {}, "an input point"});
    names.push_back({l.output, {}, ""});
  }
  EXPECT_NO_THROW(CheckSignalNames(names, plant.signals()));
  const LinearizationRequest main = MainRequest(vehicle, a);
  EXPECT_EQ(main.inputs, a.inputs);
  EXPECT_EQ(main.outputs, a.outputs);
  EXPECT_EQ(main.openings, (std::vector<std::string>{"gnc.piston_cmd"}));
  const std::vector<LoopSpec> loops = LoopSpecs(vehicle, a);
  ASSERT_EQ(loops.size(), 4u);
  EXPECT_EQ(loops[2].name, "actuator.piston1");
}

}  // namespace
}  // namespace lvlin
