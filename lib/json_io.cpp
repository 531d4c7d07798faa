#include "lib/json_io.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "lib/errors.h"
#include "lib/format_number.h"
#include "lib/linear_model_ops.h"

namespace lvlin {
namespace fs = std::filesystem;
using nlohmann::json;
namespace {

constexpr const char* kFormat = "lvlin.linear_model";
constexpr int kFormatVersion = 1;

json NumberOrNull(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json MatrixToJson(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

json VectorToJson(const Eigen::VectorXd& v) {
  json list = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) list.push_back(v(i));
  return list;
}

// operating_point.<key>: a list of numbers, of `expected` entries when
// `expected` >= 0.
Eigen::VectorXd VectorFromJson(const json& op, const char* key, long long expected, const std::string& source) {
  const std::string name = std::string("operating_point.") + key;
  if (!op.contains(key)) ThrowFileError(source, "no key '" + name + "'");
  const json& a = op.at(key);
  if (!a.is_array()) ThrowFileError(source, name + ": must be a list of numbers");
  if (expected >= 0 && static_cast<long long>(a.size()) != expected)
    ThrowFileError(source, name + ": has " + Counted(static_cast<long long>(a.size()), "entry", "entries") + ", expected " +
                               std::to_string(expected));
  Eigen::VectorXd v(static_cast<Eigen::Index>(a.size()));
  for (size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_number()) ThrowFileError(source, name + "[" + std::to_string(i) + "] is not a number");
    v(static_cast<Eigen::Index>(i)) = a[i].get<double>();
  }
  return v;
}

// Rows of `key`, all of `cols` entries; `rows` < 0 means "take what is there".
// Every row is checked before the matrix is allocated, so the allocation is
// no larger than what the file lists.
const json& RowsFromJson(const json& j, const char* key, Eigen::Index rows, Eigen::Index cols,
                         const std::string& source) {
  if (!j.contains(key)) ThrowFileError(source, std::string("no key '") + key + "'");
  const json& a = j.at(key);
  if (!a.is_array()) ThrowFileError(source, std::string(key) + ": must be a list of rows");
  if (rows >= 0 && static_cast<Eigen::Index>(a.size()) != rows)
    ThrowFileError(source, std::string(key) + ": has " + Counted(static_cast<long long>(a.size()), "row") + ", expected " +
                               std::to_string(rows));
  for (size_t i = 0; i < a.size(); ++i) {
    const json& row = a[i];
    if (!row.is_array()) ThrowFileError(source, std::string(key) + ": row " + std::to_string(i + 1) + " is not a list");
    if (static_cast<Eigen::Index>(row.size()) != cols)
      ThrowFileError(source, std::string(key) + ": row " + std::to_string(i + 1) + " has " +
                                 Counted(static_cast<long long>(row.size()), "entry", "entries") + ", expected " +
                                 std::to_string(cols));
  }
  return a;
}

Eigen::MatrixXd MatrixFromJson(const json& j, const char* key, Eigen::Index rows, Eigen::Index cols,
                               const std::string& source) {
  const json& a = RowsFromJson(j, key, rows, cols, source);
  Eigen::MatrixXd m(static_cast<Eigen::Index>(a.size()), cols);
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t k = 0; k < a[i].size(); ++k) {
      if (!a[i][k].is_number())
        ThrowFileError(source, std::string(key) + "(" + std::to_string(i + 1) + "," + std::to_string(k + 1) + ") is not a number");
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = a[i][k].get<double>();
    }
  return m;
}

// Column count of a list of rows (the first row's length), or -1 if unknown.
Eigen::Index ColumnsOf(const json& j, const char* key) {
  if (!j.contains(key) || !j.at(key).is_array() || j.at(key).empty() || !j.at(key)[0].is_array()) return -1;
  return static_cast<Eigen::Index>(j.at(key)[0].size());
}

Eigen::Index RowsOf(const json& j, const char* key) {
  if (!j.contains(key) || !j.at(key).is_array()) return -1;
  return static_cast<Eigen::Index>(j.at(key).size());
}

Eigen::Index ListSize(const json& j, const char* key) {
  if (!j.contains(key) || !j.at(key).is_array()) return -1;
  return static_cast<Eigen::Index>(j.at(key).size());
}

// `label` names the list in messages (default: `key`).
void ReadStrings(const json& j, const char* key, size_t expected, std::vector<std::string>& out,
                 const std::string& source, const std::string& label = {}) {
  if (!j.contains(key)) return;
  const std::string name = label.empty() ? std::string(key) : label;
  const json& a = j.at(key);
  if (!a.is_array()) ThrowFileError(source, name + ": must be a list of strings");
  std::vector<std::string> list;
  for (const json& s : a) {
    if (!s.is_string()) ThrowFileError(source, name + ": must be a list of strings");
    list.push_back(s.get<std::string>());
  }
  if (list.size() != expected)
    ThrowFileError(source, name + ": has " + Counted(static_cast<long long>(list.size()), "entry", "entries") +
                               ", expected " + std::to_string(expected));
  out = std::move(list);
}

std::string TextField(const json& p, const char* key) {
  return p.contains(key) && p.at(key).is_string() ? p.at(key).get<std::string>() : std::string();
}

double NumberField(const json& p, const char* key) {
  return p.contains(key) && p.at(key).is_number() ? p.at(key).get<double>()
                                                  : std::numeric_limits<double>::quiet_NaN();
}

Eigen::Index DimOr(const json& j, const char* key, Eigen::Index fallback, const std::string& source) {
  if (!j.contains("dims") || !j.at("dims").contains(key)) return fallback;
  const json& d = j.at("dims").at(key);
  if (!d.is_number_integer() || d.get<long long>() < 0)
    ThrowFileError(source, std::string("dims.") + key + ": must be a non-negative integer");
  if (d.get<long long>() > kMaxReaderSignals)
    ThrowFileError(source, std::string("dims.") + key + ": " + std::to_string(d.get<long long>()) + " is more than lvlin's limit of " +
                               std::to_string(kMaxReaderSignals));
  return static_cast<Eigen::Index>(d.get<long long>());
}

// nlohmann's message without its "[json.exception.parse_error.101] " prefix.
std::string WithoutExceptionId(std::string what) {
  if (const auto close = what.find("] "); what.rfind("[json.exception", 0) == 0 && close != std::string::npos)
    what = what.substr(close + 2);
  return what;
}

// Builds the document as json::parse does and knows where it is: Path() is
// the entry being parsed ("A(2,3)" for a matrix entry, "provenance.notes",
// "state_names[2]"), for errors the parser throws mid-way.
class PathTrackingSax : public nlohmann::detail::json_sax_dom_parser<json> {
  using Base = nlohmann::detail::json_sax_dom_parser<json>;

 public:
  explicit PathTrackingSax(json& result) : Base(result, true) {}

  bool null() { return Value(), Base::null(); }
  bool boolean(bool b) { return Value(), Base::boolean(b); }
  bool number_integer(number_integer_t x) { return Value(), Base::number_integer(x); }
  bool number_unsigned(number_unsigned_t x) { return Value(), Base::number_unsigned(x); }
  bool number_float(number_float_t x, const string_t& s) { return Value(), Base::number_float(x, s); }
  bool string(string_t& s) { return Value(), Base::string(s); }
  bool binary(binary_t& b) { return Value(), Base::binary(b); }
  bool start_object(std::size_t n) { return Open(false), Base::start_object(n); }
  bool key(string_t& k) { return frames_.back().key = k, Base::key(k); }
  bool end_object() { return frames_.pop_back(), Base::end_object(); }
  bool start_array(std::size_t n) { return Open(true), Base::start_array(n); }
  bool end_array() { return frames_.pop_back(), Base::end_array(); }

  /// The entry whose value comes next (the one that failed).
  std::string Path() const {
    std::string out;
    std::vector<size_t> indices;
    for (size_t f = 0; f < frames_.size(); ++f) {
      const Frame& fr = frames_[f];
      if (!fr.array) {
        out += (out.empty() ? "" : ".") + fr.key;
        continue;
      }
      // The innermost frame's next value has not started yet.
      indices.push_back(f + 1 == frames_.size() ? fr.count : fr.count - 1);
      const bool last_index = f + 1 == frames_.size() || !frames_[f + 1].array;
      if (last_index) out += Indices(indices, out.size() == 1), indices.clear();
    }
    return out;
  }

 private:
  struct Frame {
    bool array = false;
    size_t count = 0;  // values started in this array
    std::string key;
  };

  // A matrix entry A[i][j] reads A(i+1,j+1); other lists name[i].
  static std::string Indices(const std::vector<size_t>& k, bool matrix) {
    if (matrix && k.size() == 2) return "(" + std::to_string(k[0] + 1) + "," + std::to_string(k[1] + 1) + ")";
    std::string out;
    for (size_t i : k) out += "[" + std::to_string(i) + "]";
    return out;
  }
  void Value() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().count;
  }
  void Open(bool array) {
    Value();
    frames_.push_back(Frame{array, 0, {}});
  }

  std::vector<Frame> frames_;
};

}  // namespace

json LinearModelMetadataToJson(const LinearModel& model) {
  json j;
  j["format"] = kFormat;
  j["format_version"] = kFormatVersion;
  j["dims"] = {{"states", model.num_states()}, {"inputs", model.num_inputs()}, {"outputs", model.num_outputs()}};
  j["state_names"] = model.state_names;
  j["state_units"] = model.state_units;
  j["input_names"] = model.input_names;
  j["input_units"] = model.input_units;
  j["output_names"] = model.output_names;
  j["output_units"] = model.output_units;
  const Provenance& p = model.provenance;
  j["provenance"] = {{"source", p.source},
                     {"flight_time_s", NumberOrNull(p.flight_time_s)},
                     {"trim_residual_norm", NumberOrNull(p.trim_residual_norm)},
                     {"lvlin_version", p.lvlin_version},
                     {"notes", p.notes}};
  if (const auto& op = model.operating_point) {
    j["operating_point"] = {{"t_s", NumberOrNull(op->t_s)},
                            {"x0_names", op->x0_names},
                            {"x0_units", op->x0_units},
                            {"x0", VectorToJson(op->x0)},
                            {"u0", VectorToJson(op->u0)},
                            {"y0", VectorToJson(op->y0)},
                            {"residual", VectorToJson(op->residual)}};
  }
  return j;
}

void ReadLinearModelMetadata(const json& j, LinearModel& model, const std::string& source) {
  if (!j.is_object()) ThrowFileError(source, "must be a JSON object");
  if (j.contains("dims")) {
    const Eigen::Index n = DimOr(j, "states", model.num_states(), source);
    const Eigen::Index m = DimOr(j, "inputs", model.num_inputs(), source);
    const Eigen::Index p = DimOr(j, "outputs", model.num_outputs(), source);
    if (n != model.num_states() || m != model.num_inputs() || p != model.num_outputs())
      ThrowFileError(source, "dims say " + Counted(n, "state") + ", " + Counted(m, "input") + ", " + Counted(p, "output") +
                                 " but the matrices have " + std::to_string(model.num_states()) +
                                 ", " + std::to_string(model.num_inputs()) + ", " + std::to_string(model.num_outputs()));
  }
  const auto n = static_cast<size_t>(model.num_states()), m = static_cast<size_t>(model.num_inputs()),
             p = static_cast<size_t>(model.num_outputs());
  ReadStrings(j, "state_names", n, model.state_names, source);
  ReadStrings(j, "state_units", n, model.state_units, source);
  ReadStrings(j, "input_names", m, model.input_names, source);
  ReadStrings(j, "input_units", m, model.input_units, source);
  ReadStrings(j, "output_names", p, model.output_names, source);
  ReadStrings(j, "output_units", p, model.output_units, source);
  FillDefaultNames(model);
  model.provenance = Provenance{};
  model.provenance.lvlin_version.clear();
  if (j.contains("provenance") && j.at("provenance").is_object()) {
    const json& pj = j.at("provenance");
    model.provenance.source = TextField(pj, "source");
    model.provenance.flight_time_s = NumberField(pj, "flight_time_s");
    model.provenance.trim_residual_norm = NumberField(pj, "trim_residual_norm");
    model.provenance.lvlin_version = TextField(pj, "lvlin_version");
    model.provenance.notes = TextField(pj, "notes");
  }
  if (model.provenance.source.empty()) model.provenance.source = source;
  model.operating_point.reset();
  if (j.contains("operating_point") && !j.at("operating_point").is_null()) {
    const json& oj = j.at("operating_point");
    if (!oj.is_object()) ThrowFileError(source, "operating_point: must be an object");
    ModelOperatingPoint op;
    if (oj.contains("t_s") && !oj.at("t_s").is_null()) {
      if (!oj.at("t_s").is_number()) ThrowFileError(source, "operating_point.t_s: must be a number");
      op.t_s = oj.at("t_s").get<double>();
    }
    op.x0 = VectorFromJson(oj, "x0", -1, source);
    const auto n0 = static_cast<size_t>(op.x0.size());
    for (const char* key : {"x0_names", "x0_units"})
      if (!oj.contains(key)) ThrowFileError(source, std::string("no key 'operating_point.") + key + "'");
    ReadStrings(oj, "x0_names", n0, op.x0_names, source, "operating_point.x0_names");
    ReadStrings(oj, "x0_units", n0, op.x0_units, source, "operating_point.x0_units");
    op.u0 = VectorFromJson(oj, "u0", model.num_inputs(), source);
    op.y0 = VectorFromJson(oj, "y0", model.num_outputs(), source);
    op.residual = VectorFromJson(oj, "residual", model.num_states(), source);
    model.operating_point = std::move(op);
  }
}

json LinearModelToJson(const LinearModel& model) {
  json j = LinearModelMetadataToJson(model);
  j["A"] = MatrixToJson(model.A);
  j["B"] = MatrixToJson(model.B);
  j["C"] = MatrixToJson(model.C);
  j["D"] = MatrixToJson(model.D);
  return j;
}

LinearModel LinearModelFromJson(const json& j, const std::string& source) {
  if (!j.is_object()) ThrowFileError(source, "must be a JSON object");
  // Sizes: "dims" when present, else what the matrices and name lists show.
  auto pick = [](std::initializer_list<Eigen::Index> guesses) {
    for (Eigen::Index g : guesses)
      if (g >= 0) return g;
    return Eigen::Index{0};
  };
  const Eigen::Index n = DimOr(j, "states", pick({RowsOf(j, "A"), ListSize(j, "state_names")}), source);
  const Eigen::Index m =
      DimOr(j, "inputs", pick({ColumnsOf(j, "B"), ColumnsOf(j, "D"), ListSize(j, "input_names")}), source);
  const Eigen::Index p =
      DimOr(j, "outputs", pick({RowsOf(j, "C"), RowsOf(j, "D"), ListSize(j, "output_names")}), source);
  LinearModel model;
  model.A = MatrixFromJson(j, "A", n, n, source);
  model.B = MatrixFromJson(j, "B", n, m, source);
  model.C = MatrixFromJson(j, "C", p, n, source);
  model.D = MatrixFromJson(j, "D", p, m, source);
  ReadLinearModelMetadata(j, model, source);
  ValidateLinearModel(model, source);
  return model;
}

std::string DumpModelJson(const json& j) {
  // Indented like dump(2), but each matrix row on one line, as printed.
  std::string out = "{";
  bool first = true;
  for (const auto& [key, value] : j.items()) {
    out += first ? "\n  " : ",\n  ";
    first = false;
    out += json(key).dump() + ": ";
    const bool matrix = key.size() == 1 && value.is_array() && !value.empty();
    if (!matrix) {
      std::string v = value.dump(2);
      for (size_t k = v.find('\n'); k != std::string::npos; k = v.find('\n', k + 3)) v.replace(k, 1, "\n  ");
      out += v;
      continue;
    }
    out += "[";
    for (size_t i = 0; i < value.size(); ++i) out += (i ? ",\n    " : "\n    ") + value[i].dump();
    out += "\n  ]";
  }
  return out + "\n}\n";
}

void WriteJson(const LinearModel& model, const fs::path& file) {
  ValidateLinearModel(model, file.string());
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot create file");
  out << DumpModelJson(LinearModelToJson(model));
  if (!out) throw std::runtime_error(file.string() + ": write failed");
}

json ReadJsonFile(const fs::path& file) {
  const std::string source = file.string();
  std::error_code ec;
  if (!fs::exists(file, ec)) ThrowFileError(source, "no such file");
  if (fs::is_directory(file, ec)) ThrowFileError(source, "is a folder, not a JSON file");
  std::ifstream in(file);
  if (!in) ThrowFileError(source, "cannot open file");
  json result;
  PathTrackingSax sax(result);
  try {
    json::sax_parse(in, &sax);
  } catch (const json::parse_error& e) {
    ThrowFileError(source, "invalid JSON: " + WithoutExceptionId(e.what()));
  } catch (const json::out_of_range& e) {
    // nlohmann throws "number overflow parsing '1e400'" (id 406) mid-parse.
    throw InputError(InputLocation{source, std::nullopt, sax.Path()}, WithoutExceptionId(e.what()) +
                                                                          " (beyond the range of a double)");
  }
  return result;
}

LinearModel ReadJson(const fs::path& file) { return LinearModelFromJson(ReadJsonFile(file), file.string()); }

}  // namespace lvlin
