#include "lib/modal_toml.h"

#include <sstream>

#include "lib/errors.h"

namespace lvlin {
namespace {

struct Ctx {
  std::string file;
  std::filesystem::path base_dir;
};

std::optional<int> LineOf(const toml::node& node) {
  const auto line = node.source().begin.line;
  if (line == 0) return std::nullopt;
  return static_cast<int>(line);
}

InputError ErrorAt(const Ctx& ctx, const toml::node* node, const std::string& key, const std::string& msg) {
  return InputError({ctx.file, node ? LineOf(*node) : std::nullopt, key}, msg);
}

double GetNumber(const Ctx& ctx, const toml::node& node, const std::string& key) {
  if (auto v = node.value<double>()) return *v;  // integers convert too
  throw ErrorAt(ctx, &node, key, "must be a number");
}

std::string GetString(const Ctx& ctx, const toml::node& node, const std::string& key) {
  if (auto v = node.value<std::string>()) return *v;
  throw ErrorAt(ctx, &node, key, "must be a string");
}

int GetInt(const Ctx& ctx, const toml::node& node, const std::string& key) {
  if (node.is_integer()) return static_cast<int>(node.as_integer()->get());
  throw ErrorAt(ctx, &node, key, "must be an integer");
}

std::vector<std::string> GetStringList(const Ctx& ctx, const toml::node& node, const std::string& key) {
  const toml::array* arr = node.as_array();
  if (!arr) throw ErrorAt(ctx, &node, key, "must be an array of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < arr->size(); ++i)
    out.push_back(GetString(ctx, *arr->get(i), key + "[" + std::to_string(i) + "]"));
  return out;
}

void CheckKeys(const Ctx& ctx, const toml::table& table, const std::string& prefix,
               std::initializer_list<std::string_view> known) {
  for (const auto& [k, v] : table) {
    bool ok = false;
    for (auto name : known) ok = ok || k.str() == name;
    if (!ok) {
      std::string list;
      for (auto name : known) list += (list.empty() ? "" : ", ") + std::string(name);
      throw ErrorAt(ctx, &v, prefix + std::string(k.str()), "unknown key (expected one of: " + list + ")");
    }
  }
}

PunchPlaneAxes ParseAxes(const Ctx& ctx, const toml::node& node, const std::string& key, PunchPlaneAxes axes) {
  const toml::table* t = node.as_table();
  if (!t) throw ErrorAt(ctx, &node, key, "must be a table { displacement = \"T3\", slope = \"-R2\" }");
  CheckKeys(ctx, *t, key + ".", {"displacement", "slope"});
  for (const char* which : {"displacement", "slope"}) {
    if (const toml::node* n = t->get(which)) {
      const std::string text = GetString(ctx, *n, key + "." + which);
      const auto c = ParseSignedComponent(text);
      if (!c)
        throw ErrorAt(ctx, n, key + "." + which,
                      "must be a Nastran component T1..T3 or R1..R3 with an optional sign, got '" + text + "'");
      (std::string_view(which) == "displacement" ? axes.displacement : axes.slope) = *c;
    }
  }
  return axes;
}

std::vector<PunchModeSelection> ParseSelection(const Ctx& ctx, const toml::node& node, const std::string& key) {
  const toml::array* arr = node.as_array();
  if (!arr) throw ErrorAt(ctx, &node, key, "must be an array of tables { mode = 7, name = ..., plane = ... }");
  std::vector<PunchModeSelection> out;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    const toml::table* t = arr->get(i)->as_table();
    if (!t) throw ErrorAt(ctx, arr->get(i), k, "must be a table { mode = 7, name = ..., plane = ... }");
    CheckKeys(ctx, *t, k + ".", {"mode", "name", "plane", "damping_ratio", "generalized_mass_kg"});
    PunchModeSelection sel;
    const toml::node* mode = t->get("mode");
    if (!mode) throw ErrorAt(ctx, arr->get(i), k + ".mode", "missing (the Nastran MODE number)");
    sel.mode = GetInt(ctx, *mode, k + ".mode");
    if (const toml::node* n = t->get("name")) sel.name = GetString(ctx, *n, k + ".name");
    if (const toml::node* n = t->get("plane")) {
      const std::string p = GetString(ctx, *n, k + ".plane");
      if (p == "pitch") {
        sel.plane = BendingPlane::kPitch;
      } else if (p == "yaw") {
        sel.plane = BendingPlane::kYaw;
      } else {
        throw ErrorAt(ctx, n, k + ".plane", "must be pitch or yaw, got '" + p + "'");
      }
    }
    if (const toml::node* n = t->get("damping_ratio")) {
      sel.damping_ratio = GetNumber(ctx, *n, k + ".damping_ratio");
      if (*sel.damping_ratio < 0) throw ErrorAt(ctx, n, k + ".damping_ratio", "must be non-negative");
    }
    if (const toml::node* n = t->get("generalized_mass_kg")) {
      sel.generalized_mass_kg = GetNumber(ctx, *n, k + ".generalized_mass_kg");
      if (!(sel.generalized_mass_kg > 0)) throw ErrorAt(ctx, n, k + ".generalized_mass_kg", "must be positive");
    }
    out.push_back(sel);
  }
  return out;
}

PunchMapping ParsePunchMapping(const Ctx& ctx, const toml::table& t) {
  const std::string p = "modes.punch.";
  CheckKeys(ctx, t, p, {"grids", "pitch", "yaw", "damping_ratio", "mode_count", "modes"});
  PunchMapping m;
  if (const toml::node* g = t.get("grids")) {
    const toml::table* gt = g->as_table();
    if (!gt) throw ErrorAt(ctx, g, p + "grids", "must be a table { station = grid id }");
    for (const auto& [station, id] : *gt) {
      const int grid = GetInt(ctx, id, p + "grids." + std::string(station.str()));
      if (grid <= 0) throw ErrorAt(ctx, &id, p + "grids." + std::string(station.str()), "grid id must be positive");
      m.station_grids.emplace_back(std::string(station.str()), grid);
    }
  }
  if (const toml::node* n = t.get("pitch")) m.pitch = ParseAxes(ctx, *n, p + "pitch", m.pitch);
  if (const toml::node* n = t.get("yaw")) m.yaw = ParseAxes(ctx, *n, p + "yaw", m.yaw);
  if (const toml::node* n = t.get("damping_ratio")) {
    m.damping_ratio = GetNumber(ctx, *n, p + "damping_ratio");
    if (m.damping_ratio < 0) throw ErrorAt(ctx, n, p + "damping_ratio", "must be non-negative");
  }
  if (const toml::node* n = t.get("mode_count")) {
    m.expected_mode_count = GetInt(ctx, *n, p + "mode_count");
    if (*m.expected_mode_count <= 0) throw ErrorAt(ctx, n, p + "mode_count", "must be positive");
  }
  if (const toml::node* n = t.get("modes")) m.modes = ParseSelection(ctx, *n, p + "modes");
  return m;
}

}  // namespace

ModalData ParseModalSection(const toml::table& modes, const std::filesystem::path& toml_file) {
  Ctx ctx{toml_file.string(), toml_file.parent_path()};
  CheckKeys(ctx, modes, "modes.", {"stations", "load_stations", "punch", "condition"});
  ModalData data;
  const toml::node* st = modes.get("stations");
  if (!st) throw ErrorAt(ctx, &modes, "modes.stations", "missing (the stations the mode shapes are given at)");
  data.stations = GetStringList(ctx, *st, "modes.stations");
  if (data.stations.empty()) throw ErrorAt(ctx, st, "modes.stations", "names no station");
  if (const toml::node* ls = modes.get("load_stations"))
    data.load_stations = GetStringList(ctx, *ls, "modes.load_stations");

  std::optional<PunchMapping> shared;
  const toml::node* punch_node = modes.get("punch");
  if (punch_node) {
    if (!punch_node->as_table()) throw ErrorAt(ctx, punch_node, "modes.punch", "must be a table");
    shared = ParsePunchMapping(ctx, *punch_node->as_table());
  }

  const toml::node* cn = modes.get("condition");
  if (!cn) throw ErrorAt(ctx, &modes, "modes.condition", "missing (give [[modes.condition]] entries)");
  const toml::array* conds = cn->as_array();
  if (!conds || conds->empty())
    throw ErrorAt(ctx, cn, "modes.condition", "must be a non-empty array of tables [[modes.condition]]");
  for (std::size_t i = 0; i < conds->size(); ++i) {
    const std::string k = "modes.condition[" + std::to_string(i) + "]";
    const toml::table* c = conds->get(i)->as_table();
    if (!c) throw ErrorAt(ctx, conds->get(i), k, "must be a table");
    CheckKeys(ctx, *c, k + ".", {"flight_time_s", "csv", "punch", "punch_modes"});
    const toml::node* tn = c->get("flight_time_s");
    if (!tn) throw ErrorAt(ctx, conds->get(i), k + ".flight_time_s", "missing");
    const double t = GetNumber(ctx, *tn, k + ".flight_time_s");
    const toml::node* csv = c->get("csv");
    const toml::node* pch = c->get("punch");
    if ((csv != nullptr) == (pch != nullptr))
      throw ErrorAt(ctx, conds->get(i), k, "give exactly one of csv and punch");
    if (csv) {
      if (c->get("punch_modes")) throw ErrorAt(ctx, c->get("punch_modes"), k + ".punch_modes", "only with punch");
      const std::filesystem::path file = ctx.base_dir / GetString(ctx, *csv, k + ".csv");
      data.conditions.push_back(ReadModalCsv(file, t, data.stations, data.load_stations));
    } else {
      if (!shared) throw ErrorAt(ctx, pch, k + ".punch", "needs the grid mapping [modes.punch]");
      if (!data.load_stations.empty())
        throw ErrorAt(ctx, pch, k + ".punch",
                      "modes.load_stations need modal bending-moment data, which a punch eigenvector "
                      "file does not hold; use the CSV form for this condition");
      PunchMapping mapping = *shared;
      if (const toml::node* sel = c->get("punch_modes")) mapping.modes = ParseSelection(ctx, *sel, k + ".punch_modes");
      const std::filesystem::path file = ctx.base_dir / GetString(ctx, *pch, k + ".punch");
      data.conditions.push_back(ReadModalPunch(file, t, data.stations, mapping));
    }
  }
  ValidateModalData(data, ctx.file);
  return data;
}

ModalData LoadModalData(const std::filesystem::path& toml_file) {
  toml::table root;
  try {
    root = toml::parse_file(toml_file.string());
  } catch (const toml::parse_error& e) {
    const auto line = e.source().begin.line;
    throw InputError({toml_file.string(), line ? std::optional<int>(static_cast<int>(line)) : std::nullopt, ""},
                     std::string(e.description()));
  }
  const toml::node* modes = root.get("modes");
  if (!modes || !modes->as_table())
    throw InputError({toml_file.string(), std::nullopt, "modes"}, "missing [modes] table");
  return ParseModalSection(*modes->as_table(), toml_file);
}

}  // namespace lvlin
