#include "app/dispersion.h"

#include <toml++/toml.h>

#include <optional>
#include <sstream>

#include "lib/closest_names.h"
#include "lib/format_number.h"
#include "lib/table.h"
#include "lib/toml_reader.h"

namespace lvlin {
namespace {

// ---- Reading the [[montecarlo.dispersion]] entries -------------------------

// The nominal number at `key` of the case text, if it is one (for the
// default mean of a `set` Gaussian).
std::optional<double> NominalNumber(const toml::table& root, const std::string& key);

Distribution ReadDistribution(const TomlTable& t, DispersionApply apply, std::optional<double> nominal,
                              Sampling sampling) {
  const std::string kind = t.Choice("distribution", {"uniform", "gaussian", "grid", "circle"}, "gaussian");
  if (kind == "uniform") return Uniform{t.Number("min"), t.Number("max"), sampling};
  if (kind == "grid") return LinearGrid{t.Number("min"), t.Number("max"), t.Integer("count")};
  if (kind == "circle") {
    const std::string axis = t.Choice("axis", {"cos", "sin"}, "cos");
    return CircleGrid{t.Number("radius"), t.Integer("count"),
                      axis == "cos" ? CircleGrid::Axis::kCosine : CircleGrid::Axis::kSine};
  }
  const double neutral = apply == DispersionApply::kScale ? 1.0 : 0.0;
  const double default_mean = apply == DispersionApply::kSet ? nominal.value_or(0.0) : neutral;
  Gaussian g;
  g.mean = t.Number("mean", default_mean);
  g.sigma = t.Number("sigma");
  g.sampling = sampling;
  if (t.Has("truncate")) {
    const std::vector<double> b = t.NumberArray("truncate");
    if (b.size() != 2) throw t.Error("truncate", "must be [lo, hi], got " + std::to_string(b.size()) + " numbers");
    g.lo = b[0];
    g.hi = b[1];
  }
  return g;
}

}  // namespace

std::string DispersionApplyName(DispersionApply apply) {
  switch (apply) {
    case DispersionApply::kOffset: return "offset";
    case DispersionApply::kScale: return "scale";
    case DispersionApply::kSet: break;
  }
  return "set";
}

// ---- The dispersed case text --------------------------------------------------

namespace {

struct KeySegment {
  std::string name;
  std::optional<std::size_t> index;  ///< "nozzles[2]"
};

std::vector<KeySegment> SplitKey(const std::string& key, const InputLocation& where) {
  std::vector<KeySegment> out;
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) {
    KeySegment seg;
    const std::size_t bracket = part.find('[');
    seg.name = part.substr(0, bracket);
    if (bracket != std::string::npos) {
      const std::size_t close = part.find(']', bracket);
      const std::string digits = part.substr(bracket + 1, close == std::string::npos ? 0 : close - bracket - 1);
      if (close != part.size() - 1 || digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos)
        throw InputError(where, "'" + key + "' is not a dotted key (name or name[index] between dots)");
      seg.index = std::stoul(digits);
    }
    if (seg.name.empty()) throw InputError(where, "'" + key + "' is not a dotted key (an empty name)");
    out.push_back(seg);
  }
  if (out.empty()) throw InputError(where, "is empty");
  return out;
}

std::string KindOf(const toml::node& n) {
  if (n.is_string()) return "a string";
  if (n.is_boolean()) return "a boolean";
  if (n.is_table()) return "a table";
  if (n.is_array()) return "an array that is not a column of numbers";
  return "not a number";
}

// The table holding the last segment; tables on the way are created when
// `create` (a `set` of a key the case leaves at its default).
toml::table* ParentTable(toml::table& root, const std::vector<KeySegment>& segs, bool create,
                         const std::string& key, const InputLocation& where) {
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < segs.size(); ++i) {
    toml::node* n = t->get(segs[i].name);
    if (!n && create && !segs[i].index) n = &t->insert_or_assign(segs[i].name, toml::table{}).first->second;
    if (!n) throw InputError(where, "'" + key + "': the case has no [" + segs[i].name + "] here");
    if (segs[i].index) {
      toml::array* a = n->as_array();
      if (!a || *segs[i].index >= a->size() || !a->get(*segs[i].index)->is_table())
        throw InputError(where, "'" + key + "': the case has no " + segs[i].name + "[" +
                                    std::to_string(*segs[i].index) + "] table");
      n = a->get(*segs[i].index);
    }
    t = n->as_table();
    if (!t) throw InputError(where, "'" + key + "': " + segs[i].name + " is " + KindOf(*n));
  }
  return t;
}

double Applied(double nominal, DispersionApply apply, double value) {
  switch (apply) {
    case DispersionApply::kOffset: return nominal + value;
    case DispersionApply::kScale: return nominal * value;
    case DispersionApply::kSet: break;
  }
  return value;
}

// Writes the CSV columns of `table` inline (arrays named like the columns)
// and drops its csv key, so one column can change.
void InlineCsv(toml::table& table, const std::filesystem::path& case_dir) {
  const std::string rel = table.get("csv")->value_or(std::string());
  const std::filesystem::path file = std::filesystem::path(rel).is_absolute() ? std::filesystem::path(rel) : case_dir / rel;
  const CsvData csv = ReadCsv(file, rel);
  for (std::size_t c = 0; c < csv.header.size(); ++c) {
    toml::array column;
    for (double v : csv.columns[c]) column.push_back(v);
    table.insert_or_assign(csv.header[c], std::move(column));
  }
  table.erase("csv");
}

// The key of a [[montecarlo.dispersion]] table a distribution's problem is
// about ("sigma must be >= 0" -> sigma; the truncation bounds -> truncate),
// so the message points at its line; "distribution" when none matches.
std::string KeyOfProblem(const TomlTable& t, const std::string& problem) {
  if (problem.empty()) return "distribution";
  const std::string first = problem.substr(0, problem.find(' '));
  const std::string key = first == "lo" || first == "hi" || first == "truncation" ? "truncate" : first;
  return t.Has(key) ? key : "distribution";
}

// "; did you mean 'nozzle.stiffness_Nm_rad'?" for a dispersed key absent from
// its table when a key of that table is within a third of its length.
std::string MisspeltKeyHint(const toml::table& parent, const std::string& leaf, const std::string& dotted) {
  std::vector<std::string> keys;
  for (auto&& [k, v] : parent)
    if (v.is_number() || v.is_array()) keys.emplace_back(k.str());
  const std::vector<std::string> near = ClosestNames(leaf, keys, 1);
  if (near.empty() || EditDistance(leaf, near.front()) > std::max<int>(2, static_cast<int>(leaf.size()) / 3))
    return {};
  return "; did you mean '" + dotted.substr(0, dotted.size() - leaf.size()) + near.front() + "'?";
}

// A mode's frequency or damping ratio, `modes.<mode>.freq_hz` or
// `modes.<mode>.damping_ratio`: given per flight condition (CSV, punch or
// inline), so it is dispersed through [modes.adjust.<mode>]
// (lib/modal_toml.h): scales multiply, offsets (Hz, or damping ratio) add.
struct ModeKey {
  std::string mode;
  bool frequency = true;
};

std::optional<ModeKey> AsModeKey(const std::vector<KeySegment>& segs) {
  if (segs.size() != 3 || segs[0].name != "modes" || segs[0].index || segs[1].index || segs[2].index)
    return std::nullopt;
  if (segs[2].name != "freq_hz" && segs[2].name != "damping_ratio") return std::nullopt;
  return ModeKey{segs[1].name, segs[2].name == "freq_hz"};
}

toml::table& SubTable(toml::table& parent, const std::string& name) {
  if (toml::table* t = parent.get_as<toml::table>(name)) return *t;
  return *parent.insert_or_assign(name, toml::table{}).first->second.as_table();
}

void ApplyToMode(toml::table& root, const DispersionSpec& d, const ModeKey& m, double value) {
  if (d.apply == DispersionApply::kSet)
    throw InputError(d.where, "'" + d.key + "': a mode's " + (m.frequency ? "frequency" : "damping ratio") +
                                  " is given per flight condition; it takes apply = \"scale\" or \"offset\"");
  toml::table* modes = root.get_as<toml::table>("modes");
  if (!modes) throw InputError(d.where, "'" + d.key + "': the case has no [modes] (a rigid vehicle)");
  toml::table& entry = SubTable(SubTable(*modes, "adjust"), m.mode);
  const bool scale = d.apply == DispersionApply::kScale;
  const std::string key = m.frequency ? (scale ? "freq_scale" : "freq_offset_hz") : (scale ? "damping_scale" : "damping_offset");
  const double now = entry.get(key) ? entry.get(key)->value_or(scale ? 1.0 : 0.0) : (scale ? 1.0 : 0.0);
  entry.insert_or_assign(key, Applied(now, d.apply, value));
}

void ApplyOne(toml::table& root, const DispersionSpec& d, double value, const std::filesystem::path& case_dir) {
  const std::vector<KeySegment> segs = SplitKey(d.key, d.where);
  if (const std::optional<ModeKey> mode = AsModeKey(segs)) return ApplyToMode(root, d, *mode, value);
  if (segs.back().index) throw InputError(d.where, "'" + d.key + "': the last name takes no [index]");
  toml::table* parent = ParentTable(root, segs, d.apply == DispersionApply::kSet, d.key, d.where);
  const std::string& leaf = segs.back().name;
  if (!parent->get(leaf) && parent->get("csv")) InlineCsv(*parent, case_dir);
  toml::node* n = parent->get(leaf);
  if (!n) {
    if (d.apply != DispersionApply::kSet)
      if (const std::string hint = MisspeltKeyHint(*parent, leaf, d.key); !hint.empty())
        throw InputError(d.where, "'" + d.key + "' is not in the case file" + hint);
    if (d.apply != DispersionApply::kSet)
      throw InputError(d.where, "'" + d.key + "' is not in the case file (it takes lvlin's default); only apply = "
                                "\"set\" can disperse it");
    parent->insert_or_assign(leaf, value);
    return;
  }
  if (n->is_number()) {
    parent->insert_or_assign(leaf, Applied(n->value_or(0.0), d.apply, value));
    return;
  }
  toml::array* column = n->as_array();
  if (column && !column->empty() &&
      std::all_of(column->begin(), column->end(), [](const toml::node& e) { return e.is_number(); })) {
    if (d.apply == DispersionApply::kSet)
      throw InputError(d.where, "'" + d.key + "' is a table column; it takes apply = \"offset\" or \"scale\"");
    toml::array changed;
    for (const toml::node& e : *column) changed.push_back(Applied(e.value_or(0.0), d.apply, value));
    parent->insert_or_assign(leaf, std::move(changed));
    return;
  }
  throw InputError(d.where, "'" + d.key + "' is " + KindOf(*n) + "; only numbers and table columns can be dispersed");
}

// Every relative file reference (csv, punch) made absolute, recursively.
void AbsolutePaths(toml::table& t, const std::filesystem::path& case_dir) {
  for (auto&& [key, node] : t) {
    if ((key.str() == "csv" || key.str() == "punch") && node.is_string()) {
      const std::filesystem::path p(node.value_or(std::string()));
      if (p.is_relative()) node.as_string()->get() = (case_dir / p).lexically_normal().string();
    } else if (toml::table* sub = node.as_table()) {
      AbsolutePaths(*sub, case_dir);
    } else if (toml::array* a = node.as_array()) {
      for (toml::node& e : *a)
        if (toml::table* et = e.as_table()) AbsolutePaths(*et, case_dir);
    }
  }
}

toml::table ParseCase(const std::string& text, const std::string& name) {
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw InputError({name, static_cast<int>(e.source().begin.line), {}}, std::string(e.description()));
  }
}

std::optional<double> NominalNumber(const toml::table& root, const std::string& key) {
  toml::table copy = root;
  try {
    const std::vector<KeySegment> segs = SplitKey(key, {});
    toml::table* parent = ParentTable(copy, segs, false, key, {});
    if (const toml::node* n = parent->get(segs.back().name); n && n->is_number()) return n->value_or(0.0);
  } catch (const InputError&) {
  }
  return std::nullopt;
}

}  // namespace

std::vector<DispersionSpec> ReadDispersions(const TomlTable& montecarlo, Sampling sampling,
                                            const std::string& case_text) {
  const toml::table root = ParseCase(case_text, "case");
  std::vector<DispersionSpec> out;
  for (const TomlTable& t : montecarlo.TableArray("dispersion")) {
    DispersionSpec d;
    d.key = t.String("key");
    d.where = t.Where("key");
    const std::string apply = t.Choice("apply", {"set", "offset", "scale"}, "set");
    d.apply = apply == "offset" ? DispersionApply::kOffset
              : apply == "scale" ? DispersionApply::kScale
                                 : DispersionApply::kSet;
    d.distribution = ReadDistribution(t, d.apply, NominalNumber(root, d.key), sampling);
    RequireValid(d.distribution, t.Where(KeyOfProblem(t, Validate(d.distribution))));
    out.push_back(std::move(d));
  }
  return out;
}

std::string DispersedCaseText(const std::string& case_text, const std::string& case_name,
                              const std::filesystem::path& case_dir, const std::vector<DispersionSpec>& dispersions,
                              const std::vector<double>& values) {
  toml::table root = ParseCase(case_text, case_name);
  const std::filesystem::path dir = case_dir.empty() ? std::filesystem::current_path() : std::filesystem::absolute(case_dir);
  for (std::size_t k = 0; k < dispersions.size(); ++k) ApplyOne(root, dispersions[k], values.at(k), dir);
  AbsolutePaths(root, dir);
  // A sample is one vehicle, not a campaign; its [sweep] stays, so that
  // `lvlin sweep` of the sample's case gives the sample's own sweep.
  root.erase("montecarlo");
  std::ostringstream os;
  os << root << "\n";
  return os.str();
}

std::string CaseKeyOf(const DispersionSpec& d) {
  try {
    if (const std::optional<ModeKey> m = AsModeKey(SplitKey(d.key, d.where))) return "modes.adjust." + m->mode;
  } catch (const InputError&) {
  }
  return d.key;
}

std::vector<double> DrawSample(const std::vector<DispersionSpec>& dispersions, std::uint64_t seed,
                               std::uint64_t sample, std::uint64_t sample_count) {
  std::vector<double> v;
  v.reserve(dispersions.size());
  for (std::size_t k = 0; k < dispersions.size(); ++k)
    v.push_back(Draw(dispersions[k].distribution, seed, sample, k, sample_count));
  return v;
}

}  // namespace lvlin
