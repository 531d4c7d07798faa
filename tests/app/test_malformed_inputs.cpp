// The malformed-input corpus: every reader and every command of `lvlin`
// given one broken input each. Each entry starts from a working copy of the
// shipped cases (and, for the model readers, a model exported by `lvlin
// convert`), breaks one thing, runs one command and asserts
//   * exit status 2,
//   * exactly one line on stderr, the message given here (file, line and
//     key where the input has them),
//   * nothing on stdout, nothing written and nothing changed: every file
//     under the working folder has the same bytes before and after.
// A new reader or command adds its entries here.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "tests/utilities/run_lvlin.h"

namespace lvlin {
namespace {

namespace fs = std::filesystem;
using lvlin::testing::FreshTempDir;
using lvlin::testing::ReadText;
using lvlin::testing::RunLvlin;

/// One change to one file of the working copy: the first `find` in `file`
/// becomes `replace`; an empty `find` replaces (or creates) the whole file.
struct Edit {
  std::string file, find, replace;
};

struct Malformed {
  std::string name;     ///< test name (letters, digits, _)
  std::string command;  ///< lvlin arguments, run in the working folder
  std::vector<Edit> edits;
  std::string message;       ///< stderr without "lvlin: error: " and the newline
  bool needs_model = false;  ///< export a model into model/ first
};

void PrintTo(const Malformed& m, std::ostream* os) { *os << m.name; }

const char* kLiftoff = "case/liftoff.toml";

// The working folder: case/ (the shipped cases' files) and, when asked,
// model/ (cases/example/pitch_loop.mat converted to every form).
fs::path MakeWorkingCopy(const Malformed& m) {
  const fs::path dir = FreshTempDir("work");
  fs::create_directories(dir / "case");
  for (const auto& e : fs::directory_iterator(std::string(LVLIN_SOURCE_DIR) + "/cases"))
    if (e.is_regular_file()) fs::copy_file(e.path(), dir / "case" / e.path().filename());
  if (m.needs_model) {
    const auto r = RunLvlin("convert '" + std::string(LVLIN_SOURCE_DIR) + "/cases/example/pitch_loop.mat' --out model", dir);
    if (r.status != 0) ADD_FAILURE() << "convert failed: " << r.err;
    fs::remove(dir / "model" / ".lvlin-output");  // a user's model folder, not lvlin's output
  }
  for (const Edit& e : m.edits) {
    const fs::path p = dir / e.file;
    std::string text = e.find.empty() ? std::string() : ReadText(p);
    if (e.find.empty()) {
      text = e.replace;
    } else {
      const size_t at = text.find(e.find);
      if (at == std::string::npos) {
        ADD_FAILURE() << e.file << ": '" << e.find << "' not found";
        continue;
      }
      text.replace(at, e.find.size(), e.replace);
    }
    fs::create_directories(p.parent_path());
    lvlin::testing::WriteText(p, text);
  }
  return dir;
}

// Every file under `dir` (hidden ones too) with its bytes.
std::map<std::string, std::string> TreeSnapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    files[rel] = e.is_regular_file() ? ReadText(e.path()) : std::string("<folder>");
  }
  return files;
}

class MalformedInput : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedInput, IsRefusedWithItsMessageAndTouchesNothing) {
  const Malformed& m = GetParam();
  const fs::path dir = MakeWorkingCopy(m);
  const auto before = TreeSnapshot(dir);
  const auto r = RunLvlin(m.command, dir);
  EXPECT_EQ(r.status, 2) << m.command << "\n" << r.err;
  EXPECT_EQ(r.err, "lvlin: error: " + m.message + "\n") << m.command;
  EXPECT_EQ(r.out, "") << m.command;
  const auto after = TreeSnapshot(dir);
  EXPECT_EQ(after.size(), before.size()) << "files added or removed by: " << m.command;
  for (const auto& [path, bytes] : before) {
    const auto it = after.find(path);
    EXPECT_TRUE(it != after.end() && it->second == bytes) << path << " changed or removed by: " << m.command;
  }
}

std::string Check(const char* file = kLiftoff) { return std::string("check ") + file; }

// ---- case files: TOML, keys, values, signals ----------------------------------
const std::vector<Malformed> kCaseFile = {
    {"TomlSyntax",
     Check(),
     {{kLiftoff, "mass_kg = 800.0", "mass_kg = = 800.0"}},
     "case/liftoff.toml:47: TOML syntax error (column 11): Error while parsing value: could not determine value type"},
    {"UnknownKey",
     Check(),
     {{kLiftoff, "stiffness_Nm_rad = 8.709e5", "stifness_Nm_rad = 8.709e5"}},
     "case/liftoff.toml:45: nozzle.stiffness_Nm_rad: missing required key; is 'stifness_Nm_rad' on line 50 meant to be "
     "'stiffness_Nm_rad'?"},
    {"UnknownSection",
     Check(),
     {{kLiftoff, "[gnc.yaw]", "[gnc.yaww]"},
      {kLiftoff, "[gnc.yaw.schedule]", "[gnc.yaww.schedule]"},
      {kLiftoff, "[[gnc.yaw.filter]]", "[[gnc.yaww.filter]]"},
      {kLiftoff, "[gnc.yaw.filter.schedule]", "[gnc.yaww.filter.schedule]"},
      {kLiftoff, "[[gnc.yaw.filter]]", "[[gnc.yaww.filter]]"}},
     "case/liftoff.toml:183: gnc.yaww: unknown key; did you mean 'yaw'?"},
    {"MisspeltHeaderLeavesFilterBehind",
     Check(),
     {{kLiftoff, "[gnc.yaw]", "[gnc.yaww]"}},
     "case/liftoff.toml:187: gnc.yaw.tau_filter_s: missing required key; is '[gnc.yaww]' on line 183 meant to be "
     "'[gnc.yaw]'?"},
    {"MissingRequiredKey",
     Check(),
     {{kLiftoff, "pivot_station_m = 2.0\n", ""}},
     "case/liftoff.toml:45: nozzle.pivot_station_m: missing required key"},
    {"StringForNumber",
     Check(),
     {{kLiftoff, "mass_kg = 800.0", "mass_kg = \"800\""}},
     "case/liftoff.toml:47: nozzle.mass_kg: expected a number, got a string"},
    {"NegativeNozzleMass",
     Check(),
     {{kLiftoff, "mass_kg = 800.0", "mass_kg = -800.0"}},
     "case/liftoff.toml:47: nozzle.mass_kg: must be non-negative, got -800"},
    {"NanStiffness",
     Check(),
     {{kLiftoff, "stiffness_Nm_rad = 8.709e5", "stiffness_Nm_rad = nan"}},
     "case/liftoff.toml:50: nozzle.stiffness_Nm_rad: must be finite, got nan"},
    {"InfiniteDamping",
     Check(),
     {{kLiftoff, "damping_Nms_rad = 9.97e3", "damping_Nms_rad = inf"}},
     "case/liftoff.toml:51: nozzle.damping_Nms_rad: must be finite, got inf"},
    {"ThrustTimesNotIncreasing",
     Check(),
     {{kLiftoff, "time_s   = [0.0,    2.0,", "time_s   = [0.0,    0.0,"}},
     "case/liftoff.toml:32: thrust.time_s: must be strictly increasing, got 0 after 0"},
    {"ThrustTableLengths",
     Check(),
     {{kLiftoff, "1.20e6, 0.40e6, 0.0]", "1.20e6, 0.40e6]"}},
     "case/liftoff.toml:33: thrust.thrust_N: has 8 values but time_s has 9"},
    {"InertiaOfTwoAxes",
     Check(),
     {{kLiftoff, "[400.0, 752.0, 752.0]", "[400.0, 752.0]"}},
     "case/liftoff.toml:49: nozzle.inertia_cg_kg_m2: expected [Ixx, Iyy, Izz] or a 3 x 3 tensor, got 2 numbers"},
    {"IntegerArrayElementType",
     Check(),
     {{kLiftoff, "anchor_m = [3.2, 1.35, 0.0]", "anchor_m = [3.2, \"a\", 0.0]"}},
     "case/liftoff.toml:83: piston1.anchor_m: element 2: expected a number, got a string"},
    {"ClampedNotABool",
     Check(),
     {{kLiftoff, "damping_Nms_rad = 9.97e3", "damping_Nms_rad = 9.97e3\nclamped = \"yes\""}},
     "case/liftoff.toml:52: nozzle.clamped: expected true or false, got a string"},
    {"PistonsCoincide",
     Check(),
     {{kLiftoff, "anchor_m = [3.2, 1.35, 0.0]", "anchor_m = [2.0, 1.35, 0.0]"}},
     "case/liftoff.toml:84: piston1.attach_m: coincides with anchor_m: the actuator has no length"},
    {"BadSignalName",
     Check(),
     {{kLiftoff, "inputs = [\"piston1.cmd\"", "inputs = [\"Piston1 cmd\""}},
     "case/liftoff.toml:292: analysis.inputs: 'Piston1 cmd' is not a signal name (dotted lowercase, e.g. piston1.cmd)"},
    {"UnknownSignal",
     Check(),
     {{kLiftoff, "inputs = [\"piston1.cmd\"", "inputs = [\"piston3.cmd\""}},
     "case/liftoff.toml:292: analysis.inputs: unknown signal 'piston3.cmd'; closest known: piston1.cmd piston2.cmd "
     "piston1.pos"},
    {"ReadoutAsInputPoint",
     Check(),
     {{kLiftoff, "inputs = [\"piston1.cmd\"", "inputs = [\"nozzle.pitch\""}},
     "case/liftoff.toml:292: analysis.inputs: 'nozzle.pitch' is an output point only (the plant records it; no block "
     "reads it through the signal router): as an input point it would change nothing"},
    {"ReadoutAsOpening",
     Check(),
     {{kLiftoff, "openings = [\"gnc.piston_cmd\"]", "openings = [\"body.pitch\"]"}},
     "case/liftoff.toml:305: analysis.openings: 'body.pitch' is an output point only (the plant records it; no block "
     "reads it through the signal router): as a loop opening it would change nothing"},
    {"InputListedTwice",
     Check(),
     {{kLiftoff, "inputs = [\"piston1.cmd\", \"piston2.cmd\"", "inputs = [\"piston1.cmd\", \"piston1.cmd\""}},
     "case/liftoff.toml:292: analysis.inputs: signal 'piston1.cmd' listed twice"},
    {"FrequencyRangeReversed",
     Check(),
     {{kLiftoff, "freq_max_hz = 1000.0", "freq_max_hz = 0.001"}},
     "case/liftoff.toml:307: analysis.freq_max_hz: must exceed freq_min_hz (0.01), got 0.001"},
    {"OneFrequencyPoint",
     Check(),
     {{kLiftoff, "freq_points = 400", "freq_points = 1"}},
     "case/liftoff.toml:308: analysis.freq_points: must be in [2, 1000000], got 1"},
    {"FrequencyPointsAsFloat",
     Check(),
     {{kLiftoff, "freq_points = 400", "freq_points = 400.0"}},
     "case/liftoff.toml:308: analysis.freq_points: expected an integer, got a number"},
    {"UnknownResponseMethod",
     Check(),
     {{kLiftoff, "freq_points = 400", "freq_points = 400\nfrequency_response_method = \"fast\""}},
     "case/liftoff.toml:309: analysis.frequency_response_method: must be one of auto, dense, sparse, bordered, got "
     "'fast'"},
    {"UnknownReference",
     Check(),
     {{kLiftoff, "reference = \"case\"", "reference = \"sim\""}},
     "case/liftoff.toml:289: analysis.reference: must be one of case, simulation, got 'sim'"},
    {"LoopSignTwo",
     Check(),
     {{kLiftoff, "sign = -1.0", "sign = 2.0"}},
     "case/liftoff.toml:324: analysis.loop[0].sign: must be +1 or -1, got 2"},
    {"LoopWithoutName",
     Check(),
     {{kLiftoff, "name = \"gnc.pitch\"\n", ""}},
     "case/liftoff.toml:319: analysis.loop[0].name: missing required key"},
    {"NegativeCriterion",
     Check(),
     {{kLiftoff, "[[analysis.bode]]", "[criteria]\nrigid_gain_margin_db = -6.0\n\n[[analysis.bode]]"}},
     "case/liftoff.toml:311: criteria.rigid_gain_margin_db: must be positive, got -6"},
    {"UnknownAtmosphere",
     Check(),
     {{kLiftoff, "model = \"us1976\"", "model = \"us1962\""}},
     "case/liftoff.toml:223: environment.atmosphere.model: must be one of us1976, table, got 'us1962'"},
    {"WindDirectionsShort",
     Check(),
     {{kLiftoff, "90.0,    90.0,    90.0,    90.0]", "90.0,    90.0,    90.0]"}},
     "case/liftoff.toml:228: environment.wind.direction_deg: has 9 values but altitude_m has 10"},
    {"ModalConditionsNotIncreasing",
     Check(),
     {{kLiftoff, "flight_time_s = 60.0", "flight_time_s = 120.0"}},
     "case/liftoff.toml:270: modes.condition: flight times must be strictly increasing, got 120 s then 110 s"},
    {"ModalStationUnknown",
     Check(),
     {{kLiftoff, "stations = [\"pivot\",", "stations = [\"pivott\","}},
     "case/liftoff_modes_t000.csv:8: displacement.pivot: unknown station 'pivot' (the case's stations: pivott, "
     "piston1.anchor, piston2.anchor, imu, slice01, slice02, slice03, slice04, slice05, slice06, slice07, slice08, "
     "slice09, slice10, slice11, slice12, slice13, slice14, slice15, slice16, slice17, slice18, slice19, slice20, "
     "slice21, slice22, slice23, slice24, slice25, slice26, slice27, slice28, slice29, slice30)"},
    {"MissingCase", "check case/nope.toml", {}, "case/nope.toml: cannot open case file"},
    {"CaseIsAFolder", "check case", {}, "case: is a folder, not a case file"},
    {"EmptyCase", Check(), {{kLiftoff, "", ""}}, "case/liftoff.toml: mass: missing required key"},
};

// ---- the case's CSV tables --------------------------------------------------------
const std::vector<Malformed> kCaseTables = {
    {"MassCsvMissing",
     Check(),
     {{kLiftoff, "csv = \"liftoff_mass.csv\"", "csv = \"mass.csv\""}},
     "case/liftoff.toml:25: mass.csv: cannot open CSV file 'case/mass.csv'"},
    {"MassCsvNotANumber",
     Check(),
     {{"case/liftoff_mass.csv", "2, 135205,", "2, 135205x,"}},
     "case/liftoff_mass.csv:22: mass_kg: not a number: '135205x'"},
    {"MassCsvShortRow",
     Check(),
     {{"case/liftoff_mass.csv", "5, 132427, 12.176, 1.59e+05, 7.019e+06, 7.019e+06",
       "5, 132427, 12.176, 1.59e+05, 7.019e+06"}},
     "case/liftoff_mass.csv:23: expected 6 fields, got 5"},
    {"MassCsvTimesNotIncreasing",
     Check(),
     {{"case/liftoff_mass.csv", "\n5, 132427,", "\n1, 132427,"}},
     "case/liftoff_mass.csv:23: time_s: must be strictly increasing, got 1 after 2"},
    {"MassCsvColumnMissing",
     Check(),
     {{"case/liftoff_mass.csv", "time_s, mass_kg,", "time_s, mass,"}},
     "case/liftoff_mass.csv:20: mass_kg: no such column; columns are time_s, mass, cg_station_m, Jxx_kg_m2, Jyy_kg_m2, "
     "Jzz_kg_m2"},
    {"AeroCsvMachNotIncreasing",
     Check(),
     {{"case/liftoff_aero.csv", "0.5,  2.70,", "0.0,  2.70,"}},
     "case/liftoff_aero.csv:13: mach: must be strictly increasing, got 0 after 0"},
    {"SlicesCsvNotANumber",
     Check(),
     {{"case/vega_slices.csv", "1, 0.6, 1.2, 7.0686, 0, 0.1,", "1, 0.6, 1.2, 7.0686, 0, O.1,"}},
     "case/vega_slices.csv:14: alpha_deg: not a number: 'O.1'"},
    {"ModalCsvFrequencyNotANumber",
     Check(),
     {{"case/liftoff_modes_t000.csv", "freq_hz,4.5,", "freq_hz,4.5x,"}},
     "case/liftoff_modes_t000.csv:5: freq_hz: mode pitch1: not a number: '4.5x'"},
    {"ModalCsvNegativeDamping",
     Check(),
     {{"case/liftoff_modes_t000.csv", "damping_ratio,0.005,", "damping_ratio,-0.005,"}},
     "case/liftoff_modes_t000.csv:6: damping_ratio: mode pitch1: must be non-negative, got -0.005"},
    {"ModalCsvStationMissing",
     Check(),
     {{"case/liftoff_modes_t000.csv", "displacement.pivot,", "displacement.pivotx,"}},
     "case/liftoff_modes_t000.csv:8: displacement.pivotx: unknown station 'pivotx' (the case's stations: pivot, "
     "piston1.anchor, piston2.anchor, imu, slice01, slice02, slice03, slice04, slice05, slice06, slice07, slice08, "
     "slice09, slice10, slice11, slice12, slice13, slice14, slice15, slice16, slice17, slice18, slice19, slice20, "
     "slice21, slice22, slice23, slice24, slice25, slice26, slice27, slice28, slice29, slice30)"},
    {"ModalCsvUnknownPlane",
     Check(),
     {{"case/liftoff_modes_t000.csv", "plane,pitch,", "plane,roll,"}},
     "case/liftoff_modes_t000.csv:4: plane: mode pitch1: must be pitch or yaw, got 'roll'"},
};

// ---- the other commands' options and campaign sections ------------------------------
const std::vector<Malformed> kCommands = {
    {"RunWithoutOut", "run case/liftoff.toml", {}, "--out is required (see lvlin run --help)"},
    {"RunOntoTheCaseFolder",
     "run case/liftoff.toml --out case",
     {},
     "case: holds case/liftoff.toml, an input of this run; lvlin never replaces a folder with its inputs (choose "
     "another --out)"},
    {"SimulateStepNegative",
     "simulate case/liftoff.toml --out out --step -1",
     {},
     "--step: must be a finite positive number, got -1"},
    {"SimulateTimesReversed",
     "simulate case/liftoff.toml --out out --t0 5 --t1 1",
     {},
     "--t1: must exceed --t0 (5 s), got 1 s"},
    {"SimulateUnknownOption",
     "simulate case/liftoff.toml --out out --speed 2",
     {},
     "The following arguments were not expected: 2 --speed (see lvlin simulate --help)"},
    {"SweepCountZero",
     "sweep case/liftoff.toml --out out",
     {{kLiftoff, "count = 19", "count = 0"}},
     "case/liftoff.toml:360: sweep.count: must be at least 1, got 0"},
    {"SweepStopBeforeStart",
     "sweep case/liftoff.toml --out out",
     {{kLiftoff, "stop_s = 108.0", "stop_s = -1.0"}},
     "case/liftoff.toml:359: sweep.stop_s: must be non-negative, got -1"},
    {"SweepJobsNegative",
     "sweep case/liftoff.toml --out out --jobs -1",
     {},
     "--jobs: must be >= 0 (0: every core), got -1"},
    {"MonteCarloNoSamples",
     "montecarlo case/liftoff.toml --out out",
     {{kLiftoff, "samples = 1000", "samples = 0"}},
     "case/liftoff.toml:369: montecarlo.samples: must be at least 1, got 0"},
    {"MonteCarloUnknownDistribution",
     "montecarlo case/liftoff.toml --out out",
     {{kLiftoff, "distribution = \"gaussian\"", "distribution = \"gauss\""}},
     "case/liftoff.toml:374: montecarlo.dispersion[0].distribution: must be one of uniform, gaussian, grid, circle, "
     "got 'gauss'"},
    {"MonteCarloUnknownParameter",
     "montecarlo case/liftoff.toml --out out",
     {{kLiftoff, "key = \"nozzle.stiffness_Nm_rad\"", "key = \"nozzle.stiffnes_Nm_rad\""}},
     "case/liftoff.toml:393: montecarlo.dispersion[3].key: 'nozzle.stiffnes_Nm_rad' is not in the case file; did you "
     "mean 'nozzle.stiffness_Nm_rad'?"},
    {"MonteCarloNegativeSigma",
     "montecarlo case/liftoff.toml --out out",
     {{kLiftoff, "sigma = 0.02", "sigma = -0.02"}},
     "case/liftoff.toml:390: montecarlo.dispersion[2].sigma: sigma must be >= 0, got -0.02"},
    {"MonteCarloTruncationWithoutMean",
     "montecarlo case/liftoff.toml --out out",
     {{kLiftoff, "truncate = [-0.3, 0.3]", "truncate = [0.3, -0.3]"}},
     "case/liftoff.toml:377: montecarlo.dispersion[0].truncate: truncation interval [0.3, -0.3] is empty: lo must be < "
     "hi"},
    {"MonteCarloShardOutOfRange",
     "montecarlo case/liftoff.toml --out out --shard 3/2",
     {},
     "--shard: must be K/N with 1 <= K <= N (e.g. 3/16), got '3/2'"},
    {"MergeOfAForeignFolder", "merge case --out out", {}, "case: is not a campaign folder (no campaign.json)"},
};

// ---- model files: .mat, JSON, Matrix Market, CSV; analyze and convert --------------
const std::vector<Malformed> kModels = {
    {"MatNotAMatFile",
     "analyze model/model.mat --out out",
     {{"model/model.mat", "", "not a MAT file\n"}},
     "model/model.mat: not a MATLAB .mat file (or unreadable): no level 5 or 7.3 MAT-file header (level 4 files "
     "are not read)",
     true},
    // Found by fuzzing (tests/fuzz/fuzz_mat): 33 bytes that libmatio took for a
    // level 4 file with a 1.9 GB variable name, which it allocated.
    {"MatLevel4HeaderWithHugeName",
     "analyze model/model.mat --out out",
     {{"model/model.mat", "", std::string("\0\0\0\0\0\0Stat\x06\0\0\0\0\0Stat\x06\0\0\0e\0\0\0\0\0e\0\0", 33)}},
     "model/model.mat: not a MATLAB .mat file (or unreadable): no level 5 or 7.3 MAT-file header (level 4 files "
     "are not read)",
     true},
    {"JsonSyntax",
     "analyze model/model.json --out out",
     {{"model/model.json", "\"A\": [", "\"A\": [[,"}},
     "model/model.json: invalid JSON: parse error at line 2, column 10: syntax error while parsing value - unexpected "
     "','; expected '[', '{', or a literal",
     true},
    {"JsonMissingMatrix",
     "analyze model/model.json --out out",
     {{"model/model.json", "\"A\":", "\"AA\":"}},
     "model/model.json: no key 'A'",
     true},
    {"JsonOverflow",
     "analyze model/model.json --out out",
     {{"model/model.json", "[0.0,", "[1e400,"}},
     "model/model.json: A(1,1): number overflow parsing '1e400' (beyond the range of a double)",
     true},
    {"JsonDimsDisagree",
     "analyze model/model.json --out out",
     {{"model/model.json", "\"states\": ", "\"states\": 1"}},
     "model/model.json: A: has 4 rows, expected 14",
     true},
    {"MtxIndexOutOfRange",
     "convert model/mtx --out out",
     {{"model/mtx/B.mtx", "", "%%MatrixMarket matrix coordinate real general\n2 1 1\n3 1 1.0\n"}},
     "model/mtx/B.mtx:3: row index 3 out of range 1..2 (size on line 2)",
     true},
    {"MtxTrailingField",
     "convert model/mtx --out out",
     {{"model/mtx/B.mtx", "", "%%MatrixMarket matrix coordinate real general\n2 1 1\n1 1 1.0 2.0\n"}},
     "model/mtx/B.mtx:3: expected 'row column value', got '1 1 1.0 2.0'",
     true},
    {"MtxTooFewEntries",
     "convert model/mtx --out out",
     {{"model/mtx/B.mtx", "", "%%MatrixMarket matrix array real general\n2 1\n1.0\n"}},
     "model/mtx/B.mtx:3: the file ends after 1 entry, the size line (line 2) declares 2",
     true},
    {"MtxNotFinite",
     "convert model/mtx --out out",
     {{"model/mtx/B.mtx", "", "%%MatrixMarket matrix array real general\n2 1\n1.0\nnan\n"}},
     "model/mtx/B.mtx:4: 'nan' is not a finite number",
     true},
    {"CsvModelNotANumber",
     "convert model/csv --out out",
     {{"model/csv/A.csv", ",0", ",O"}},
     "model/csv/A.csv:2: column 2: 'O' is not a number",
     true},
    {"NamesDisagreeWithMatrices",
     "convert model/csv --out out",
     {{"model/csv/names.json", "\"states\": 4", "\"states\": 3"}},
     "model/csv/names.json: dims say 3 states, 2 inputs, 5 outputs but the matrices have 4, 2, 5",
     true},
    {"ModelMissing", "analyze model/none.mat --out out", {}, "model/none.mat: no such file", true},
    {"AnalyzeBadHz",
     "analyze model/model.mat --out out --hz 10:1:100",
     {},
     "--hz: MAX must be greater than MIN, got '10:1:100'",
     true},
    {"AnalyzeHzNotNumbers",
     "analyze model/model.mat --out out --hz a:b:c",
     {},
     "--hz: MIN is not a finite number in 'a:b:c'",
     true},
    {"AnalyzeLoopOutOfRange",
     "analyze model/model.mat --out out --loop 9:1",
     {},
     "model/model.mat: input index 9 out of range 1..2",
     true},
    {"ConvertUnknownInput",
     "convert model/model.mat --out out --inputs nope",
     {},
     "model/model.mat: unknown input 'nope'; closest known: wind.alpha actuator.cmd",
     true},
    {"ConvertOntoItsInput",
     "convert model/model.mat --out model",
     {},
     "model: holds model/model.mat, an input of this run; lvlin never replaces a folder with its inputs (choose "
     "another --out)",
     true},
};

std::string Name(const ::testing::TestParamInfo<Malformed>& info) { return info.param.name; }

INSTANTIATE_TEST_SUITE_P(CaseFile, MalformedInput, ::testing::ValuesIn(kCaseFile), Name);
INSTANTIATE_TEST_SUITE_P(CaseTables, MalformedInput, ::testing::ValuesIn(kCaseTables), Name);
INSTANTIATE_TEST_SUITE_P(Commands, MalformedInput, ::testing::ValuesIn(kCommands), Name);
INSTANTIATE_TEST_SUITE_P(Models, MalformedInput, ::testing::ValuesIn(kModels), Name);

}  // namespace
}  // namespace lvlin
