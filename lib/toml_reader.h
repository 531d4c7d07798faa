#pragma once
// Reading TOML case files with errors that name file, line and key.
//
// A thin layer over toml++ (Debian's compiled flavour). Every accessor takes
// a key of the current table and returns a checked C++ value or throws
// InputError at the key's source line, e.g.
//     cases/liftoff.toml:42: mass.mass_kg: must be positive, got -3
//     cases/liftoff.toml:40: mass.mass_kg: missing required key
//     cases/liftoff.toml:40: mass.Jyy_kg_m2: missing required key; is 'Jyy' on line 44 meant to be 'Jyy_kg_m2'?
//     cases/liftoff.toml:43: mass.inertia_kg_m2: expected an array of numbers, got a string
// Conventions of the case schema (README, "Case file schema"):
//   * values in SI; the unit is in the key name (`mass_kg`, `thrust_N`,
//     `station_m`); degrees and Hz only where a `_deg` / `_hz` suffix says so;
//   * integers are accepted where a number is expected; nan and inf are not;
//   * every key the reader looks up, present or not, becomes "known"; after
//     reading, TomlDocument::RejectUnknownKeys() reports the first key of the
//     file (in line order) nobody looked up, with the closest known key of
//     the same table:
//       cases/liftoff.toml:12: nozzle.stifness_Nm_rad: unknown key; did you mean 'stiffness_Nm_rad'?
//   * a missing required key names the key of its table nobody has looked
//     up yet that is most like it (the same name without its unit suffix
//     first), as above;
//   * tables and arrays nest at most 100 levels (counting the components of
//     dotted keys): deeper text is refused before toml++, which recurses,
//     sees it ("cases/x.toml:3: nesting deeper than 100 levels").
//
// TomlTable is a cheap view (pointer + path); it shares the document's
// bookkeeping, so the document must outlive its tables.

#include <Eigen/Dense>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lib/errors.h"

namespace toml {
inline namespace v3 {
class table;
class node;
}  // namespace v3
}  // namespace toml

namespace lvlin {

/// Value checks applied by the number accessors.
enum class NumberRule {
  kFinite,       ///< any finite number
  kPositive,     ///< > 0      ("must be positive, got ...")
  kNonNegative,  ///< >= 0     ("must be non-negative, got ...")
  kUnitInterval  ///< in [0,1] ("must be in [0, 1], got ...")
};

class TomlDocument;

class TomlTable {
 public:
  /// Dotted path of this table ("" for the root, "analysis.bode[0]" for an
  /// element of an array of tables).
  const std::string& path() const { return path_; }
  /// Dotted path of a key of this table.
  std::string KeyPath(std::string_view key) const;
  /// Location of this table (its header line).
  InputLocation Where() const;
  /// Location of a key's value (the table's line when the key is absent).
  InputLocation Where(std::string_view key) const;
  /// Location of element `index` of the array at `key`.
  InputLocation WhereElement(std::string_view key, size_t index) const;
  /// An InputError at `key` (or at the table when `key` is empty).
  InputError Error(std::string_view key, const std::string& message) const;

  /// Whether the key is present (marks it known).
  bool Has(std::string_view key) const;
  /// Marks a key known without reading it.
  void MarkKnown(std::string_view key) const;
  /// Marks a key known and leaves what is below it unchecked: a section
  /// another reader owns and checks (the campaign sections, for readers of
  /// the vehicle alone).
  void SkipSection(std::string_view key) const;
  /// Keys present in this table, in file order (marks none known).
  std::vector<std::string> Keys() const;

  double Number(std::string_view key, NumberRule rule = NumberRule::kFinite) const;
  double Number(std::string_view key, double default_value, NumberRule rule = NumberRule::kFinite) const;
  /// An integer (a float is a type error).
  long long Integer(std::string_view key) const;
  long long Integer(std::string_view key, long long default_value) const;
  bool Bool(std::string_view key) const;
  bool Bool(std::string_view key, bool default_value) const;
  std::string String(std::string_view key) const;
  std::string String(std::string_view key, const std::string& default_value) const;
  /// A string that must be one of `choices` ("must be one of a, b, c, got 'x'").
  std::string Choice(std::string_view key, const std::vector<std::string>& choices,
                     const std::string& default_value) const;

  /// An array of numbers; `lines` (if given) receives the line of each element.
  std::vector<double> NumberArray(std::string_view key, NumberRule rule = NumberRule::kFinite,
                                  std::vector<int>* lines = nullptr) const;
  std::optional<std::vector<double>> OptionalNumberArray(std::string_view key,
                                                         NumberRule rule = NumberRule::kFinite,
                                                         std::vector<int>* lines = nullptr) const;
  /// An array of strings (empty array allowed).
  std::vector<std::string> StringArray(std::string_view key) const;
  std::vector<std::string> StringArray(std::string_view key,
                                       const std::vector<std::string>& default_value) const;
  /// An array of equal-length arrays of numbers, as rows of a matrix; `rows`
  /// and `cols` fix the shape when >= 0. `lines` receives the line of each row.
  Eigen::MatrixXd NumberMatrix(std::string_view key, int rows = -1, int cols = -1,
                               std::vector<int>* lines = nullptr) const;

  /// Whether the key holds an array whose first element is an array (a
  /// matrix written as rows); false when absent.
  bool IsArrayOfArrays(std::string_view key) const;

  /// A sub-table; InputError if missing or not a table.
  TomlTable Table(std::string_view key) const;
  std::optional<TomlTable> OptionalTable(std::string_view key) const;
  /// An array of tables (`[[key]]`); empty if absent.
  std::vector<TomlTable> TableArray(std::string_view key) const;

 private:
  friend class TomlDocument;
  struct State;
  TomlTable(std::shared_ptr<State> state, const toml::table* table, std::string path);
  const toml::node* Get(std::string_view key) const;  // marks known; null if absent
  const toml::node& Require(std::string_view key) const;
  std::string MisspeltTableHint() const;  // "; is '[a.bb]' on line N meant to be '[a.b]'?" or ""
  InputLocation At(const toml::node& node, std::string_view key) const;

  std::shared_ptr<State> state_;
  const toml::table* table_;
  std::string path_;
};

class TomlDocument {
 public:
  /// Parses a file; a missing file, a folder ("cases: is a folder, not a
  /// case file"), nesting deeper than 100 levels or a TOML syntax error
  /// throws InputError with the line (and column) toml++ reports.
  /// `display_name` is the file name used in messages (default: the path as
  /// given).
  static TomlDocument Load(const std::filesystem::path& file, const std::string& display_name = {});
  /// Parses text (for tests); relative paths resolve against `base_dir`.
  static TomlDocument Parse(std::string_view text, const std::string& display_name,
                            const std::filesystem::path& base_dir = ".");

  TomlTable root() const;
  /// File name used in messages.
  const std::string& file() const;
  /// A path written in the file, resolved relative to the file's folder.
  std::filesystem::path Resolve(const std::string& path_in_file) const;
  /// Throws InputError for the first key (in line order) never looked up.
  void RejectUnknownKeys() const;

  /// Where a parameter named by its dotted C++ path (e.g.
  /// "piston1.rod_stiffness", as a model's consistency checks name it) is
  /// written: each component matches a key of the current table exactly,
  /// or, for the last one, a key with a unit suffix ("rod_stiffness_N_m").
  /// The deepest element matched wins: the value's line and full TOML key,
  /// else the line of the innermost table reached ("[mass]" for
  /// "mass.inertia" given as a CSV table). nullopt when not even the first
  /// component is a table of the file. Does not mark keys as known.
  std::optional<InputLocation> Locate(std::string_view dotted_parameter) const;

  TomlDocument(TomlDocument&&) noexcept;
  TomlDocument& operator=(TomlDocument&&) noexcept;
  ~TomlDocument();

 private:
  TomlDocument();
  std::shared_ptr<TomlTable::State> state_;
};

/// `error` with the line filled in where it names a parameter of a TOML case
/// file but no line (a model's consistency check knows the parameter, not
/// where it was written): the file is read again and the parameter located
/// (TomlDocument::Locate); the key becomes the TOML key found. Returned
/// unchanged when it has a line, is not about a .toml file, or the file or
/// the parameter cannot be found.
InputError WithCaseFileLine(const InputError& error);

}  // namespace lvlin
