#include "lib/toml_reader.h"

#include "lib/closest_names.h"
#include "lib/format_number.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>
#include <toml++/toml.h>

namespace lvlin {

struct TomlTable::State {
  std::string file;                  // display name
  std::filesystem::path base_dir;    // folder of the file
  toml::table root;
  // Known keys: parent path -> child keys looked up (present or not).
  std::map<std::string, std::set<std::string>> known;
  // Paths of sections another reader owns: not checked for unknown keys.
  std::set<std::string> skipped;
};

namespace {

std::string Num(double v) { return FormatNumber(v); }

std::string Join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string TypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

std::optional<int> LineOf(const toml::node& n) {
  const auto line = n.source().begin.line;
  if (line == 0) return std::nullopt;
  return static_cast<int>(line);
}

void CheckRule(double v, NumberRule rule, const InputLocation& at) {
  if (!std::isfinite(v)) throw InputError(at, "must be finite, got " + Num(v));
  switch (rule) {
    case NumberRule::kFinite: break;
    case NumberRule::kPositive:
      if (!(v > 0)) throw InputError(at, "must be positive, got " + Num(v));
      break;
    case NumberRule::kNonNegative:
      if (!(v >= 0)) throw InputError(at, "must be non-negative, got " + Num(v));
      break;
    case NumberRule::kUnitInterval:
      if (!(v >= 0 && v <= 1)) throw InputError(at, "must be in [0, 1], got " + Num(v));
      break;
  }
}

// Deepest nesting of tables and arrays TomlDocument::Parse accepts. toml++
// parses nested values and dotted keys recursively, and a file of thousands
// of '[', '{' or "a.a.a..." overflows the stack; no case file comes near.
constexpr int kMaxNesting = 100;

// The line where the file nests deeper than kMaxNesting, or nullopt. Counts
// the open '[' and '{' outside strings and comments, plus the components of
// dotted keys and of the [table] header they sit under (`[a.b]` then
// `c.d = {e = 1}` is 5 levels). Unbalanced text is left to the parser.
std::optional<int> TooDeeplyNested(std::string_view text) {
  struct Open {
    char bracket;
    int levels;  // 1, plus the dots of the key whose value it opens
  };
  std::vector<Open> open;  // unclosed '[' / '{' (a header's brackets too)
  int line = 1;
  int depth = 0;           // sum of open[].levels
  bool in_key = true;      // reading a key (or a [table] header)
  bool in_header = false;
  int key_dots = 0;        // dots of the key being read
  int value_dots = 0;      // dots of the key whose value is being read
  int header_depth = 0;    // levels of the last [table] header
  const size_t n = text.size();
  for (size_t i = 0; i < n;) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
      if (open.empty()) in_key = true, key_dots = value_dots = 0;
      continue;
    }
    if (c == '#') {
      while (i < n && text[i] != '\n') ++i;
      continue;
    }
    if (c == '"' || c == '\'') {
      const std::string_view delim = c == '"' ? std::string_view("\"\"\"") : std::string_view("'''");
      if (text.substr(i, 3) == delim) {  // multi-line string
        for (i += 3; i < n;) {
          if (text.substr(i, 3) == delim) {
            i += 3;
            break;
          }
          if (c == '"' && text[i] == '\\' && i + 1 < n) ++i;  // an escape: skip the next character
          if (text[i] == '\n') ++line;
          ++i;
        }
      } else {  // ends at the quote or, unterminated, at the end of the line
        for (++i; i < n && text[i] != c && text[i] != '\n'; ++i)
          if (c == '"' && text[i] == '\\' && i + 1 < n && text[i + 1] != '\n') ++i;
        if (i < n && text[i] == c) ++i;
      }
      continue;
    }
    ++i;
    if (c == '[' || c == '{') {
      if (c == '[' && in_key && (open.empty() || (in_header && open.size() == 1))) {
        in_header = true;  // "[" or "[[" of a table header
        open.push_back({c, 1});
        depth += 1;
      } else {
        open.push_back({c, 1 + value_dots});
        depth += 1 + value_dots;
        in_key = c == '{';  // an inline table starts with a key, an array with a value
        key_dots = value_dots = 0;
      }
    } else if (c == ']' || c == '}') {
      if (!open.empty()) depth -= open.back().levels, open.pop_back();
      if (in_header && open.empty()) {
        in_header = false;
        header_depth = key_dots + 1;
      }
      in_key = false;
      key_dots = value_dots = 0;
    } else if (c == '=') {
      in_key = false;
      value_dots = key_dots;
      key_dots = 0;
    } else if (c == ',') {
      in_key = !open.empty() && open.back().bracket == '{';
      key_dots = value_dots = 0;
    } else if (c == '.' && in_key) {
      ++key_dots;
    } else {
      continue;
    }
    if (depth + key_dots + (in_header ? 0 : header_depth) > kMaxNesting) return line;
  }
  return std::nullopt;
}

// A number node as double; nullopt when the node is not numeric.
std::optional<double> AsNumber(const toml::node& n) {
  if (auto f = n.as_floating_point()) return f->get();
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

}  // namespace

// ----------------------------------------------------------------- TomlTable

TomlTable::TomlTable(std::shared_ptr<State> state, const toml::table* table, std::string path)
    : state_(std::move(state)), table_(table), path_(std::move(path)) {}

std::string TomlTable::KeyPath(std::string_view key) const { return Join(path_, key); }

InputLocation TomlTable::Where() const {
  // The root table has no line of its own.
  return {state_->file, path_.empty() ? std::nullopt : LineOf(*table_), path_};
}

InputLocation TomlTable::At(const toml::node& node, std::string_view key) const {
  InputLocation at{state_->file, LineOf(node), KeyPath(key)};
  if (!at.line) at.line = Where().line;
  return at;
}

InputLocation TomlTable::Where(std::string_view key) const {
  if (const toml::node* n = table_->get(key)) return At(*n, key);
  return {state_->file, Where().line, KeyPath(key)};
}

InputLocation TomlTable::WhereElement(std::string_view key, size_t index) const {
  InputLocation at = Where(key);
  if (const toml::node* n = table_->get(key))
    if (const auto* arr = n->as_array(); arr && index < arr->size())
      if (auto line = LineOf(*arr->get(index))) at.line = line;
  return at;
}

InputError TomlTable::Error(std::string_view key, const std::string& message) const {
  return InputError(key.empty() ? Where() : Where(key), message);
}

void TomlTable::MarkKnown(std::string_view key) const { state_->known[path_].insert(std::string(key)); }

void TomlTable::SkipSection(std::string_view key) const {
  MarkKnown(key);
  state_->skipped.insert(KeyPath(key));
}

bool TomlTable::Has(std::string_view key) const { return Get(key) != nullptr; }

std::vector<std::string> TomlTable::Keys() const {
  std::vector<std::pair<int, std::string>> keys;
  for (auto&& [k, v] : *table_) keys.emplace_back(LineOf(v).value_or(0), std::string(k.str()));
  std::stable_sort(keys.begin(), keys.end());
  std::vector<std::string> out;
  for (auto& [_, k] : keys) out.push_back(std::move(k));
  return out;
}

const toml::node* TomlTable::Get(std::string_view key) const {
  MarkKnown(key);
  return table_->get(key);
}

const toml::node& TomlTable::Require(std::string_view key) const {
  if (const toml::node* n = Get(key)) return *n;
  // A misspelt required key is reported as missing: point at the key of this
  // table nobody has looked up (a valid key read before this one is no
  // misspelling) most like it. Best, the key without its unit suffix ('Jyy'
  // for 'Jyy_kg_m2'); then the key in other letter case; then
  // the closest within the unknown-key threshold (ties: the first line). A
  // valid key read after this one can still be the one named.
  const std::set<std::string>& known = state_->known[path_];
  const int threshold = std::max<int>(2, static_cast<int>(key.size()) / 3);
  auto lower = [](std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
  };
  std::string hint;
  std::tuple<int, int, int> best{3, 0, 0};  // (tier, distance, line); tier 3: no candidate
  for (auto&& [k, v] : *table_) {
    const std::string_view name = k.str();
    if (known.count(std::string(name))) continue;
    const int gap = static_cast<int>(name.size() > key.size() ? name.size() - key.size() : key.size() - name.size());
    int tier = 2, d = gap;
    if (!name.empty() && name.size() + 1 < key.size() && key.substr(0, name.size()) == name &&
        key[name.size()] == '_') {
      tier = 0;  // the unit suffix left out
    } else if (gap == 0 && lower(name) == lower(key)) {
      tier = 1;
    } else if (gap > threshold || (d = EditDistance(name, key)) > threshold) {
      continue;  // (the length gap bounds the distance from below)
    }
    const int line = k.source().begin.line ? static_cast<int>(k.source().begin.line) : LineOf(v).value_or(0);
    const std::tuple<int, int, int> rank{tier, d, line};
    if (rank < best) {
      best = rank;
      hint = "; is '" + std::string(name) + "' on line " + std::to_string(line) +
             " meant to be '" + std::string(key) + "'?";
    }
  }
  if (hint.empty()) hint = MisspeltTableHint();
  throw InputError({state_->file, Where().line, KeyPath(key)}, "missing required key" + hint);
}

std::string TomlTable::MisspeltTableHint() const {
  // A table that holds only what a misspelt header left behind ("[gnc.yaww]"
  // written for "[gnc.yaw]" while "[[gnc.yaw.filter]]" is still spelt right)
  // is missing its keys because they went to the sibling: name the unknown
  // sibling table of the parent closest to this table's name.
  const size_t dot = path_.rfind('.');
  if (path_.empty() || path_.back() == ']' || dot == std::string::npos) return {};
  const std::string parent_path = path_.substr(0, dot);
  const std::string name = path_.substr(dot + 1);
  const toml::table* parent = state_->root.at_path(parent_path).as_table();
  if (!parent) return {};
  const std::set<std::string>& known = state_->known[parent_path];
  const int threshold = std::max<int>(1, static_cast<int>(name.size()) / 3);
  std::string hint;
  int best = threshold + 1;
  for (auto&& [k, v] : *parent) {
    const std::string_view sibling = k.str();
    if (!v.is_table() || sibling == name || known.count(std::string(sibling))) continue;
    const int d = EditDistance(sibling, name);
    if (d < best) {
      best = d;
      hint = "; is '[" + Join(parent_path, sibling) + "]' on line " +
             std::to_string(LineOf(v).value_or(0)) + " meant to be '[" + path_ + "]'?";
    }
  }
  return hint;
}

double TomlTable::Number(std::string_view key, NumberRule rule) const {
  const toml::node& n = Require(key);
  const auto v = AsNumber(n);
  if (!v) throw InputError(At(n, key), "expected a number, got " + TypeName(n));
  CheckRule(*v, rule, At(n, key));
  return *v;
}

double TomlTable::Number(std::string_view key, double default_value, NumberRule rule) const {
  if (!Get(key)) return default_value;
  return Number(key, rule);
}

long long TomlTable::Integer(std::string_view key) const {
  const toml::node& n = Require(key);
  if (auto i = n.as_integer()) return i->get();
  throw InputError(At(n, key), "expected an integer, got " + TypeName(n));
}

long long TomlTable::Integer(std::string_view key, long long default_value) const {
  if (!Get(key)) return default_value;
  return Integer(key);
}

bool TomlTable::Bool(std::string_view key) const {
  const toml::node& n = Require(key);
  if (auto b = n.as_boolean()) return b->get();
  throw InputError(At(n, key), "expected true or false, got " + TypeName(n));
}

bool TomlTable::Bool(std::string_view key, bool default_value) const {
  if (!Get(key)) return default_value;
  return Bool(key);
}

std::string TomlTable::String(std::string_view key) const {
  const toml::node& n = Require(key);
  if (auto s = n.as_string()) return s->get();
  throw InputError(At(n, key), "expected a string, got " + TypeName(n));
}

std::string TomlTable::String(std::string_view key, const std::string& default_value) const {
  if (!Get(key)) return default_value;
  return String(key);
}

std::string TomlTable::Choice(std::string_view key, const std::vector<std::string>& choices,
                              const std::string& default_value) const {
  const std::string v = String(key, default_value);
  if (std::find(choices.begin(), choices.end(), v) != choices.end()) return v;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  throw Error(key, "must be one of " + list + ", got '" + v + "'");
}

std::vector<double> TomlTable::NumberArray(std::string_view key, NumberRule rule,
                                           std::vector<int>* lines) const {
  const toml::node& n = Require(key);
  const auto* arr = n.as_array();
  if (!arr) throw InputError(At(n, key), "expected an array of numbers, got " + TypeName(n));
  std::vector<double> out;
  out.reserve(arr->size());
  if (lines) lines->clear();
  for (size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    const InputLocation at = At(e, key);
    const auto v = AsNumber(e);
    if (!v)
      throw InputError(at, "element " + std::to_string(i + 1) + ": expected a number, got " +
                               TypeName(e));
    CheckRule(*v, rule, at);
    out.push_back(*v);
    if (lines) lines->push_back(at.line.value_or(0));
  }
  return out;
}

std::optional<std::vector<double>> TomlTable::OptionalNumberArray(std::string_view key,
                                                                  NumberRule rule,
                                                                  std::vector<int>* lines) const {
  if (!Get(key)) return std::nullopt;
  return NumberArray(key, rule, lines);
}

std::vector<std::string> TomlTable::StringArray(std::string_view key) const {
  const toml::node& n = Require(key);
  const auto* arr = n.as_array();
  if (!arr) throw InputError(At(n, key), "expected an array of strings, got " + TypeName(n));
  std::vector<std::string> out;
  for (size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    const auto* s = e.as_string();
    if (!s)
      throw InputError(At(e, key), "element " + std::to_string(i + 1) + ": expected a string, got " +
                                       TypeName(e));
    out.push_back(s->get());
  }
  return out;
}

std::vector<std::string> TomlTable::StringArray(std::string_view key,
                                                const std::vector<std::string>& default_value) const {
  if (!Get(key)) return default_value;
  return StringArray(key);
}

Eigen::MatrixXd TomlTable::NumberMatrix(std::string_view key, int rows, int cols,
                                        std::vector<int>* lines) const {
  const toml::node& n = Require(key);
  const auto* arr = n.as_array();
  auto shape_error = [&](const toml::node& at_node, const std::string& what) {
    std::string shape = (rows >= 0 ? std::to_string(rows) : std::string("n")) + " x " +
                        (cols >= 0 ? std::to_string(cols) : std::string("m"));
    return InputError(At(at_node, key), "expected a " + shape + " matrix (array of rows), " + what);
  };
  if (!arr) throw shape_error(n, "got " + TypeName(n));
  if (rows >= 0 && static_cast<int>(arr->size()) != rows)
    throw shape_error(n, "got " + std::to_string(arr->size()) + " rows");
  if (arr->empty()) throw shape_error(n, "got an empty array");
  if (lines) lines->clear();
  Eigen::MatrixXd m;
  for (size_t i = 0; i < arr->size(); ++i) {
    const toml::node& row_node = *arr->get(i);
    const auto* row = row_node.as_array();
    if (!row) throw shape_error(row_node, "row " + std::to_string(i + 1) + " is " + TypeName(row_node));
    if (i == 0) {
      if (cols >= 0 && static_cast<int>(row->size()) != cols)
        throw shape_error(row_node, "row 1 has " + std::to_string(row->size()) + " entries");
      m.resize(static_cast<Eigen::Index>(arr->size()), static_cast<Eigen::Index>(row->size()));
    } else if (static_cast<Eigen::Index>(row->size()) != m.cols()) {
      throw shape_error(row_node, "row " + std::to_string(i + 1) + " has " +
                                      std::to_string(row->size()) + " entries, row 1 has " +
                                      std::to_string(m.cols()));
    }
    for (size_t j = 0; j < row->size(); ++j) {
      const toml::node& e = *row->get(j);
      const auto v = AsNumber(e);
      if (!v)
        throw InputError(At(e, key), "row " + std::to_string(i + 1) + ", entry " +
                                         std::to_string(j + 1) + ": expected a number, got " +
                                         TypeName(e));
      CheckRule(*v, NumberRule::kFinite, At(e, key));
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = *v;
    }
    if (lines) lines->push_back(At(row_node, key).line.value_or(0));
  }
  return m;
}

bool TomlTable::IsArrayOfArrays(std::string_view key) const {
  const toml::node* n = Get(key);
  const auto* arr = n ? n->as_array() : nullptr;
  return arr && !arr->empty() && arr->get(0)->is_array();
}

TomlTable TomlTable::Table(std::string_view key) const {
  const toml::node& n = Require(key);
  const auto* t = n.as_table();
  if (!t) throw InputError(At(n, key), "expected a table, got " + TypeName(n));
  return TomlTable(state_, t, KeyPath(key));
}

std::optional<TomlTable> TomlTable::OptionalTable(std::string_view key) const {
  if (!Get(key)) return std::nullopt;
  return Table(key);
}

std::vector<TomlTable> TomlTable::TableArray(std::string_view key) const {
  const toml::node* n = Get(key);
  if (!n) return {};
  const auto* arr = n->as_array();
  if (!arr || !arr->is_array_of_tables())
    throw InputError(At(*n, key), "expected an array of tables ([[" + KeyPath(key) + "]]), got " +
                                      TypeName(*n));
  std::vector<TomlTable> out;
  for (size_t i = 0; i < arr->size(); ++i)
    out.push_back(TomlTable(state_, arr->get(i)->as_table(),
                            KeyPath(key) + "[" + std::to_string(i) + "]"));
  return out;
}

// ----------------------------------------------------------------- TomlDocument

TomlDocument::TomlDocument() : state_(std::make_shared<TomlTable::State>()) {}
TomlDocument::TomlDocument(TomlDocument&&) noexcept = default;
TomlDocument& TomlDocument::operator=(TomlDocument&&) noexcept = default;
TomlDocument::~TomlDocument() = default;

TomlDocument TomlDocument::Parse(std::string_view text, const std::string& display_name,
                                 const std::filesystem::path& base_dir) {
  TomlDocument doc;
  doc.state_->file = display_name;
  doc.state_->base_dir = base_dir;
  if (const auto line = TooDeeplyNested(text))
    throw InputError({display_name, *line, ""},
                     "nesting deeper than " + std::to_string(kMaxNesting) + " levels");
  try {
    doc.state_->root = toml::parse(text, display_name);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    InputLocation at{display_name, b.line ? std::optional<int>(static_cast<int>(b.line)) : std::nullopt,
                     ""};
    throw InputError(at, "TOML syntax error (column " + std::to_string(b.column) +
                             "): " + std::string(e.description()));
  }
  return doc;
}

TomlDocument TomlDocument::Load(const std::filesystem::path& file, const std::string& display_name) {
  const std::string name = display_name.empty() ? file.string() : display_name;
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))  // opens, and reads as an empty file
    throw InputError({name, std::nullopt, ""}, "is a folder, not a case file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError({name, std::nullopt, ""}, "cannot open case file");
  std::ostringstream text;
  text << in.rdbuf();
  return Parse(text.str(), name, file.parent_path().empty() ? "." : file.parent_path());
}

TomlTable TomlDocument::root() const { return TomlTable(state_, &state_->root, ""); }

const std::string& TomlDocument::file() const { return state_->file; }

std::filesystem::path TomlDocument::Resolve(const std::string& p) const {
  const std::filesystem::path path(p);
  return path.is_absolute() ? path : state_->base_dir / path;
}

std::optional<InputLocation> TomlDocument::Locate(std::string_view dotted) const {
  std::vector<std::string> parts;
  for (size_t start = 0;;) {
    const size_t dot = dotted.find('.', start);
    parts.emplace_back(dotted.substr(start, dot == std::string_view::npos ? dotted.npos : dot - start));
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  const toml::table* table = &state_->root;
  std::string path;
  std::optional<InputLocation> found;
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    const toml::node* node = table->get(part);
    std::string key = part;
    if (!node && i + 1 == parts.size()) {
      // A value key carrying the parameter's unit: the shortest "part_<unit>".
      for (auto&& [k, v] : *table) {
        const std::string name(k.str());
        if (name.rfind(part + "_", 0) == 0 && !v.is_table() && (key == part || name.size() < key.size())) {
          node = &v;
          key = name;
        }
      }
    }
    if (!node) break;
    path = Join(path, key);
    if (const auto line = LineOf(*node)) found = InputLocation{state_->file, line, path};
    if (!node->is_table()) break;
    table = node->as_table();
  }
  return found;
}

InputError WithCaseFileLine(const InputError& error) {
  const InputLocation& at = error.where();
  if (at.line || at.key.empty() || std::filesystem::path(at.file).extension() != ".toml") return error;
  try {
    const TomlDocument doc = TomlDocument::Load(at.file, at.file);
    if (const auto found = doc.Locate(at.key)) return InputError(*found, error.problem());
  } catch (const std::exception&) {
    // The file changed or vanished since: report the error as it was.
  }
  return error;
}

namespace {

// The first key (in line order) of a table tree nobody looked up.
struct FirstUnknown {
  int line = 0;
  bool found = false;
  std::string key, key_path;
  const std::set<std::string>* known_here = nullptr;  // the keys of its table looked up
};

void FindFirstUnknown(const toml::table& table, const std::string& path,
                      const std::map<std::string, std::set<std::string>>& known,
                      const std::set<std::string>& skipped, FirstUnknown& first) {
  const auto it = known.find(path);
  static const std::set<std::string> none;
  const std::set<std::string>& here = it == known.end() ? none : it->second;
  for (auto&& [k, v] : table) {
    const std::string key(k.str());
    if (!here.count(key)) {
      const int line = k.source().begin.line ? static_cast<int>(k.source().begin.line)
                                             : LineOf(v).value_or(0);
      if (!first.found || line < first.line) first = {line, true, key, Join(path, key), &here};
      continue;
    }
    const std::string child = Join(path, key);
    if (skipped.count(child)) continue;
    if (const auto* t = v.as_table()) {
      FindFirstUnknown(*t, child, known, skipped, first);
    } else if (const auto* a = v.as_array(); a && a->is_array_of_tables()) {
      for (size_t i = 0; i < a->size(); ++i)
        FindFirstUnknown(*a->get(i)->as_table(), child + "[" + std::to_string(i) + "]", known, skipped,
                         first);
    }
  }
}

}  // namespace

void TomlDocument::RejectUnknownKeys() const {
  FirstUnknown first;
  FindFirstUnknown(state_->root, "", state_->known, state_->skipped, first);
  if (!first.found) return;
  // The suggestion for that key alone: the closest key of its table looked up.
  const std::set<std::string>& here = *first.known_here;
  std::string best;
  int best_d = 1 << 30;
  for (const auto& cand : here) {
    const int d = EditDistance(first.key, cand);
    if (d < best_d) best_d = d, best = cand;
  }
  std::string msg = "unknown key";
  if (!best.empty() && best_d <= std::max<int>(2, static_cast<int>(first.key.size()) / 3)) {
    msg += "; did you mean '" + best + "'?";
  } else if (!here.empty()) {
    msg += "; known keys here:";
    for (const auto& cand : here) msg += " " + cand;
  }
  throw InputError({state_->file, first.line > 0 ? std::optional<int>(first.line) : std::nullopt,
                    first.key_path},
                   msg);
}

}  // namespace lvlin
