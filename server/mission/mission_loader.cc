// Mission file loading: YAML text -> validated mission::Mission. The schema and every check are
// documented for users in docs/mission-format.md. The first problem found throws an InputError
// "file:line: field.path: what was found; what is allowed". yaml-cpp is used only through
// non-throwing calls (type tests, convert<T>::decode, const lookups), so no yaml-cpp exception
// escapes from a well-formed document; a last catch converts any that would.
#include "mission/mission_loader.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "common/error.h"
#include "common/fingerprint.h"
#include "common/identifier.h"
#include "common/text_file.h"
#include "mission/mission_parameters.h"
#include "mission/table_io.h"
#include "physics/quaternion.h"
#include "physics/sm2_state.h"

namespace parasim::mission {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kFractionSumTolerance = 1e-9;

std::string FormatNumber(double v) {
  std::ostringstream out;
  out << std::setprecision(12) << v;
  return out.str();
}

std::string Quote(const std::string& s) { return "`" + s + "`"; }

/// For a YAML syntax error at 1-based `line`: a hint when that line holds a tab, which YAML
/// allows in few places (yaml-cpp's own message does not say so).
std::string TabHint(const std::string& text, int line) {
  if (line <= 0) return "";
  std::size_t start = 0;
  for (int l = 1; l < line && start != std::string::npos; ++l) {
    start = text.find('\n', start);
    if (start != std::string::npos) ++start;
  }
  if (start == std::string::npos) return "";
  const std::size_t end = text.find('\n', start);
  const std::size_t tab = text.find('\t', start);
  if (tab == std::string::npos || (end != std::string::npos && tab > end)) return "";
  return "; the line holds a tab character (column " + std::to_string(tab - start + 1) +
         "): YAML separates and indents with spaces";
}

/// Counts the documents of a YAML text with yaml-cpp's parser, building no nodes. yaml-cpp 0.7
/// (Debian 12's) cannot be asked to load them all: on a document that starts with a token no value
/// starts with (a lone ","), its parser reports an empty document without consuming the token,
/// and LoadAll asks again for ever, allocating a node each time (jbeder/yaml-cpp#1040, fixed in
/// later releases). A document that starts where the one before it started is that case.
class DocumentCounter : public YAML::EventHandler {
 public:
  YAML::Mark previous_start;  ///< where the document before the latest one started
  YAML::Mark start;           ///< where the latest document started
  YAML::Mark root;            ///< where the latest document's content starts

  void OnDocumentStart(const YAML::Mark& mark) override {
    previous_start = start;
    start = mark;
    root = YAML::Mark::null_mark();
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { Node(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { Node(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string&) override {
    Node(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    Node(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    Node(mark);
  }
  void OnMapEnd() override {}

 private:
  void Node(const YAML::Mark& mark) {
    if (root.is_null()) root = mark;
  }
};

/// "`a`, `b`, `c`" (or "(none)").
std::string JoinQuoted(const std::vector<std::string>& items) {
  if (items.empty()) return "(none)";
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ", ") + Quote(item);
  return out;
}

/// Levenshtein distance, for "did you mean" suggestions.
std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

/// " did you mean `x`?" when an allowed word is within edit distance 2 of `word`, else "".
std::string Suggestion(const std::string& word, const std::vector<std::string>& allowed) {
  const std::string* best = nullptr;
  std::size_t best_distance = 3;
  for (const std::string& candidate : allowed) {
    const std::size_t d = EditDistance(word, candidate);
    if (d < best_distance) {
      best_distance = d;
      best = &candidate;
    }
  }
  return best ? " did you mean " + Quote(*best) + "?" : "";
}

/// What a node holds, for "expected ..., got ..." messages.
std::string DescribeNode(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "an empty value";
    case YAML::NodeType::Scalar:
      return node.Tag() == "!" ? "the quoted string \"" + node.Scalar() + "\""
                               : Quote(node.Scalar());
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

/// A plain (unquoted, untagged) scalar: the only kind read as a number or a bool.
bool IsPlainScalar(const YAML::Node& node) { return node.IsScalar() && node.Tag() == "?"; }

int LineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 0 : mark.line + 1;
}

std::string Child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

/// Allowed values of a number: an interval, each end open or closed, possibly unbounded.
struct Range {
  double lo = -kInf;
  bool lo_open = true;
  double hi = kInf;
  bool hi_open = true;

  static Range Any() { return {}; }
  static Range Positive() { return {0, true, kInf, true}; }
  static Range NonNegative() { return {0, false, kInf, true}; }
  static Range OpenClosed(double a, double b) { return {a, true, b, false}; }
  static Range Closed(double a, double b) { return {a, false, b, false}; }

  bool Contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string Describe() const {
    if (hi == kInf) return std::string(lo_open ? "> " : ">= ") + FormatNumber(lo);
    if (lo == -kInf) return std::string(hi_open ? "< " : "<= ") + FormatNumber(hi);
    return "in " + std::string(lo_open ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) +
           (hi_open ? ")" : "]");
  }
};

/// One node of the document with its field path and the line to report for it.
struct Field {
  const YAML::Node node;  ///< const: assigning to a YAML::Node writes through into the document
  std::string path;
  int line = 0;
};

/// The field at `key` of a map already read through a MapView (so the key is present).
Field KeyField(const Field& map, const std::string& key) {
  const YAML::Node node = map.node[key];
  return {node, Child(map.path, key), LineOf(node)};
}

class MapView;

/// Where an action's parachute reference sits in the file (for checks over the whole timeline).
struct ActionSource {
  std::optional<Field> parachute;  ///< the field naming the parachute (none for mass changes)
  std::optional<Field> count;      ///< bridle_cut.count, when given
};

/// An event with the places of its name and references in the file.
struct ParsedEvent {
  Event event;
  Field name;
  std::optional<Field> after;
  std::vector<ActionSource> actions;  ///< parallel to event.actions
};

/// Reads one document into a Mission; knows the origin and base folder for messages and paths.
class Loader {
 public:
  Loader(std::string origin, std::string base_dir, FileAccess access)
      : origin_(std::move(origin)), base_dir_(std::move(base_dir)), access_(std::move(access)) {
    for (const std::string& folder : access_.allowed_folders) {
      std::error_code ec;
      const fs::path lexical = fs::absolute(folder, ec).lexically_normal();
      allowed_lexical_.push_back(lexical);
      const fs::path canonical = fs::weakly_canonical(lexical, ec);
      allowed_canonical_.push_back(ec ? lexical : canonical);
    }
  }

  Mission Load(const YAML::Node& root) const;

  [[noreturn]] void Fail(int line, const std::string& path, const std::string& what) const {
    throw InputError(FormatInputError(origin_, line, path, what));
  }
  [[noreturn]] void Fail(const Field& f, const std::string& what) const {
    Fail(f.line, f.path, what);
  }
  [[noreturn]] void WrongType(const Field& f, const std::string& expected) const {
    Fail(f, "expected " + expected + ", got " + DescribeNode(f.node));
  }

  // Typed reads of one field; each fails with the field's path and line.
  double Number(const Field& f, const Range& range = Range::Any()) const;
  int Integer(const Field& f, int min) const;
  std::string String(const Field& f) const;
  std::string Name(const Field& f) const;  ///< non-empty string
  bool Bool(const Field& f) const;
  Eigen::Vector3d Vector3(const Field& f) const;
  std::vector<Field> List(const Field& f) const;
  /// Index of f's string value in `choices`.
  std::size_t Choice(const Field& f, const std::vector<std::string>& choices) const;
  std::string ResolvePath(const Field& f) const;  ///< a file path relative to base_dir
  /// load(resolved) for the table file named by f; its errors say which field named it.
  template <typename LoadFn>
  auto LoadTable(const Field& f, const std::string& resolved, LoadFn load) const;
  MapView Map(const Field& f, std::vector<std::string> allowed) const;
  /// The bytes of every table read so far, in order (Mission::fingerprint).
  const Fingerprint& tables_fingerprint() const { return tables_fingerprint_; }

 private:
  Environment ParseEnvironment(const MapView& root) const;
  std::shared_ptr<const physics::Atmosphere> ParseAtmosphere(const MapView& env,
                                                             Environment& out) const;
  physics::WindProfile ParseWind(const Field& f) const;
  Vehicle ParseVehicle(const MapView& root) const;
  Eigen::Matrix3d ParseInertia(const Field& f) const;
  Aerodynamics ParseAerodynamics(const MapView& vehicle) const;
  Parachute ParseParachute(const Field& f) const;
  std::vector<ReefingStage> ParseStages(const Field& f) const;
  Suspension ParseSuspension(const Field& f) const;
  Sm2Parachute ParseSm2Parachute(const Field& f, const Parachute& chute) const;
  Sm2Settings ParseSm2Settings(const MapView& root, const Mission& mission) const;
  ParsedEvent ParseEvent(const Field& f) const;
  Trigger ParseTrigger(const Field& f) const;
  Action ParseAction(const Field& f, std::vector<ActionSource>& sources) const;
  MassChange ParseMassChange(const Field& f) const;
  InitialState ParseInitialState(const MapView& state) const;
  Integrator ParseIntegrator(const MapView& root) const;
  /// A name that is also one key-expression level (sensors and pyro channels are streams).
  std::string Identifier(const Field& f, const std::string& what) const;
  Sensor ParseSensor(const Field& f) const;
  sensors::TriadErrors ParseTriad(const Field* f, const std::string& unit,
                                  const std::string& rate_unit) const;
  PyroChannel ParsePyro(const Field& f, const std::vector<Parachute>& parachutes) const;

  /// `names[i]` was read from `fields[i]`, item i of the list at `list_path`: no two equal.
  void CheckUnique(const std::string& what, const std::vector<std::string>& names,
                   const std::vector<Field>& fields, const std::string& list_path) const;
  void CheckEventReferences(const std::vector<ParsedEvent>& events,
                            const std::vector<Parachute>& parachutes) const;

  /// Fails unless `resolved` may be read under access_ (see FileAccess).
  void CheckAccess(const Field& f, const std::string& text, const fs::path& resolved) const;

  std::string origin_;
  std::string base_dir_;
  FileAccess access_;
  std::vector<fs::path> allowed_lexical_;    ///< absolute, lexically normal
  std::vector<fs::path> allowed_canonical_;  ///< the same with symbolic links resolved
  mutable Fingerprint tables_fingerprint_;   ///< LoadTable adds every table it reads
};

/// A YAML map checked on construction: every key a distinct, allowed, plain name. Lookups of
/// absent required keys fail at the map's line.
class MapView {
 public:
  MapView(const Loader& loader, const Field& self, std::vector<std::string> allowed)
      : loader_(&loader), self_(self), allowed_(std::move(allowed)) {
    if (!self.node.IsMap()) loader.WrongType(self, "a map");
    for (const auto& kv : self.node) {
      if (!kv.first.IsScalar()) {
        loader.Fail(LineOf(kv.first), self.path,
                    "keys must be names, got " + DescribeNode(kv.first));
      }
      const std::string key = kv.first.Scalar();
      const Field field{kv.second, Child(self.path, key),
                        // A null value's mark points at the next token: report the key's line.
                        kv.second.IsNull() ? LineOf(kv.first) : LineOf(kv.second)};
      if (std::find(allowed_.begin(), allowed_.end(), key) == allowed_.end()) {
        loader.Fail(LineOf(kv.first), field.path,
                    "unknown key " + Quote(key) + ";" + Suggestion(key, allowed_) +
                        " allowed keys here: " + JoinQuoted(allowed_));
      }
      for (const auto& [seen, seen_field] : entries_) {
        if (seen == key) {
          loader.Fail(LineOf(kv.first), field.path,
                      "duplicate key " + Quote(key) + " (first given at line " +
                          std::to_string(seen_field.line) + ")");
        }
      }
      entries_.emplace_back(key, field);
    }
  }

  std::string Path(const std::string& key) const { return Child(self_.path, key); }

  const Field* Find(const std::string& key) const {
    for (const auto& [name, field] : entries_) {
      if (name == key) return &field;
    }
    return nullptr;
  }
  bool Has(const std::string& key) const { return Find(key) != nullptr; }
  const Field& Require(const std::string& key) const {
    const Field* f = Find(key);
    if (!f) loader_->Fail(self_.line, Path(key), "missing required field " + Quote(key));
    return *f;
  }
  /// Fails at `key` when it is present: it does not fit with the rest of the map.
  void Forbid(const std::string& key, const std::string& reason) const {
    if (const Field* f = Find(key)) loader_->Fail(*f, Quote(key) + " is not allowed " + reason);
  }
  /// Exactly one of `keys` is present: returns it.
  std::string ExactlyOne(const std::vector<std::string>& keys) const {
    std::vector<std::string> present;
    for (const std::string& key : keys) {
      if (Has(key)) present.push_back(key);
    }
    if (present.size() == 1) return present.front();
    std::string choices;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      choices += (i == 0 ? "" : i + 1 == keys.size() ? " and " : ", ") + Quote(keys[i]);
    }
    if (present.empty()) loader_->Fail(self_, "give exactly one of " + choices + ", found none");
    std::string found;
    for (std::size_t i = 0; i < present.size(); ++i) {
      found += (i == 0 ? "" : i + 1 == present.size() ? " and " : ", ") + Quote(present[i]);
    }
    loader_->Fail(*Find(present[1]), "give exactly one of " + choices + ", found " + found);
  }

  double Number(const std::string& key, const Range& range = Range::Any()) const {
    return loader_->Number(Require(key), range);
  }
  double NumberOr(const std::string& key, double fallback, const Range& range) const {
    const Field* f = Find(key);
    return f ? loader_->Number(*f, range) : fallback;
  }
  std::optional<double> OptionalNumber(const std::string& key, const Range& range) const {
    const Field* f = Find(key);
    if (!f) return std::nullopt;
    return loader_->Number(*f, range);
  }
  int IntegerOr(const std::string& key, int fallback, int min) const {
    const Field* f = Find(key);
    return f ? loader_->Integer(*f, min) : fallback;
  }
  bool BoolOr(const std::string& key, bool fallback) const {
    const Field* f = Find(key);
    return f ? loader_->Bool(*f) : fallback;
  }
  Eigen::Vector3d Vector3(const std::string& key) const { return loader_->Vector3(Require(key)); }
  Eigen::Vector3d Vector3Or(const std::string& key, const Eigen::Vector3d& fallback) const {
    const Field* f = Find(key);
    return f ? loader_->Vector3(*f) : fallback;
  }
  /// The items of an optional list (none when absent).
  std::vector<Field> ListOrEmpty(const std::string& key) const {
    const Field* f = Find(key);
    return f ? loader_->List(*f) : std::vector<Field>{};
  }
  MapView Map(const std::string& key, std::vector<std::string> allowed) const {
    return MapView(*loader_, Require(key), std::move(allowed));
  }
  std::optional<MapView> OptionalMap(const std::string& key,
                                     std::vector<std::string> allowed) const {
    const Field* f = Find(key);
    if (!f) return std::nullopt;
    return MapView(*loader_, *f, std::move(allowed));
  }

 private:
  const Loader* loader_;
  Field self_;
  std::vector<std::string> allowed_;
  std::vector<std::pair<std::string, Field>> entries_;
};

// ---- Typed reads ---------------------------------------------------------------------------

double Loader::Number(const Field& f, const Range& range) const {
  if (!IsPlainScalar(f.node)) WrongType(f, "a number");
  double value = 0;
  if (!YAML::convert<double>::decode(f.node, value)) {
    // yaml-cpp rejects a literal beyond the double range: say so rather than "not a number".
    const std::string& text = f.node.Scalar();
    char* end = nullptr;
    errno = 0;
    std::strtod(text.c_str(), &end);
    if (errno == ERANGE && end == text.c_str() + text.size()) {
      Fail(f, "must be a finite number, got " + text + " (beyond the range of a double)");
    }
    WrongType(f, "a number");
  }
  if (!std::isfinite(value)) Fail(f, "must be a finite number, got " + f.node.Scalar());
  if (!range.Contains(value)) Fail(f, "must be " + range.Describe() + ", got " + f.node.Scalar());
  return value;
}

int Loader::Integer(const Field& f, int min) const {
  int value = 0;
  if (!IsPlainScalar(f.node) || !YAML::convert<int>::decode(f.node, value)) {
    WrongType(f, "an integer");
  }
  if (value < min)
    Fail(f, "must be an integer >= " + std::to_string(min) + ", got " + f.node.Scalar());
  return value;
}

std::string Loader::String(const Field& f) const {
  if (!f.node.IsScalar()) WrongType(f, "a string");
  return f.node.Scalar();
}

std::string Loader::Name(const Field& f) const {
  std::string name = String(f);
  if (name.empty()) Fail(f, "must be a non-empty name, got an empty string");
  return name;
}

bool Loader::Bool(const Field& f) const {
  bool value = false;
  if (!IsPlainScalar(f.node) || !YAML::convert<bool>::decode(f.node, value)) {
    WrongType(f, "a bool (true or false)");
  }
  return value;
}

std::vector<Field> Loader::List(const Field& f) const {
  if (!f.node.IsSequence()) WrongType(f, "a list");
  std::vector<Field> items;
  items.reserve(f.node.size());
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    const YAML::Node item = f.node[i];
    items.push_back({item, Index(f.path, i), item.IsNull() ? f.line : LineOf(item)});
  }
  return items;
}

Eigen::Vector3d Loader::Vector3(const Field& f) const {
  if (!f.node.IsSequence()) WrongType(f, "a list of 3 numbers [x, y, z]");
  if (f.node.size() != 3) {
    Fail(f,
         "expected a list of 3 numbers [x, y, z], got a list of " + std::to_string(f.node.size()));
  }
  const std::vector<Field> items = List(f);
  return {Number(items[0]), Number(items[1]), Number(items[2])};
}

std::size_t Loader::Choice(const Field& f, const std::vector<std::string>& choices) const {
  const std::string value = String(f);
  const auto it = std::find(choices.begin(), choices.end(), value);
  if (it == choices.end()) {
    Fail(f, "unknown value " + Quote(value) + ";" + Suggestion(value, choices) +
                " allowed: " + JoinQuoted(choices));
  }
  return static_cast<std::size_t>(it - choices.begin());
}

namespace {

// True if `path` is `folder` or lies below it; both absolute and lexically normal.
bool IsUnder(const fs::path& path, const fs::path& folder) {
  const fs::path relative = path.lexically_relative(folder);
  return !relative.empty() && *relative.begin() != ".." && relative.is_relative();
}

}  // namespace

void Loader::CheckAccess(const Field& f, const std::string& text, const fs::path& resolved) const {
  if (access_.allowed_folders.empty()) return;
  const auto any_under = [](const fs::path& p, const std::vector<fs::path>& folders) {
    return std::any_of(folders.begin(), folders.end(),
                       [&](const fs::path& folder) { return IsUnder(p, folder); });
  };
  bool inside = any_under(resolved, allowed_lexical_);
  if (inside) {
    // Symbolic links inside the folders must not lead out of them. `resolved` has no "..", so
    // resolving touches only the allowed folder and what its own links point to.
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(resolved, ec);
    inside = !ec && any_under(canonical, allowed_canonical_);
  }
  if (inside) return;
  // One message whatever lies at that path: nothing about the file is told.
  std::string allowed;
  for (const std::string& folder : access_.allowed_folders) {
    allowed += (allowed.empty() ? "" : ", ") + folder;
  }
  Fail(f, "table path " + Quote(Excerpt(text, 200)) +
              " is outside the folders this server reads missions from; allowed: files under " +
              allowed);
}

std::string Loader::ResolvePath(const Field& f) const {
  const std::string text = Name(f);
  const fs::path path(text);
  fs::path resolved = (path.is_absolute() || base_dir_.empty() ? path : fs::path(base_dir_) / path)
                          .lexically_normal();
  std::error_code ec;
  if (!access_.allowed_folders.empty()) {
    // Absolute and without "..": the path checked is the path opened.
    resolved = fs::absolute(resolved, ec).lexically_normal();
    CheckAccess(f, text, resolved);
  }
  if (!fs::exists(resolved, ec)) {
    Fail(f, "file " + Quote(text) + " not found (looked for " + resolved.string() +
                ", relative to the mission file's folder)");
  }
  if (const std::string kind = DescribeSpecialFile(resolved.string()); !kind.empty()) {
    const std::string shown =
        resolved.string() == text ? Quote(text) : Quote(text) + " (" + resolved.string() + ")";
    Fail(f, shown + " is " + kind + "; a table must be a regular CSV file");
  }
  return resolved.string();
}

template <typename LoadFn>
auto Loader::LoadTable(const Field& f, const std::string& resolved, LoadFn load) const {
  try {
    auto table = load(resolved);
    tables_fingerprint_.AddPart(ReadRegularTextFile(resolved, kMaxTableFileBytes, "table"));
    return table;
  } catch (const InputError& e) {
    // The table's own message (its file, line and column) first; then which field of the
    // mission named it, and where the path led when that is outside the mission's folder.
    std::string where =
        "; the table is " + f.path + " at " + origin_ + ":" + std::to_string(f.line);
    if (!base_dir_.empty()) {
      const fs::path relative =
          fs::path(resolved).lexically_relative(fs::path(base_dir_).lexically_normal());
      if (relative.empty() || *relative.begin() == "..") {
        where += ", " + Quote(f.node.Scalar()) + ", outside the mission's folder";
      }
    }
    throw InputError(std::string(e.what()) + where);
  }
}

MapView Loader::Map(const Field& f, std::vector<std::string> allowed) const {
  return MapView(*this, f, std::move(allowed));
}

// ---- Sections ------------------------------------------------------------------------------

Mission Loader::Load(const YAML::Node& root_node) const {
  const MapView root = Map({root_node, "", LineOf(root_node)},
                           {"name", "environment", "vehicle", "parachutes", "events",
                            "initial_state", "integrator", "sm2", "sensors", "pyros"});
  Mission mission;
  mission.name = Name(root.Require("name"));
  mission.source_path = origin_;
  mission.environment = ParseEnvironment(root);
  mission.vehicle = ParseVehicle(root);

  std::vector<std::string> chute_names;
  std::vector<Field> chute_name_fields;
  for (const Field& item : root.ListOrEmpty("parachutes")) {
    mission.parachutes.push_back(ParseParachute(item));
    chute_names.push_back(mission.parachutes.back().name);
    chute_name_fields.push_back(KeyField(item, "name"));
  }
  CheckUnique("parachute", chute_names, chute_name_fields, "parachutes");

  std::vector<ParsedEvent> events;
  for (const Field& item : root.ListOrEmpty("events")) events.push_back(ParseEvent(item));
  CheckEventReferences(events, mission.parachutes);
  for (ParsedEvent& e : events) mission.events.push_back(std::move(e.event));

  const MapView state = root.Map(
      "initial_state", {"altitude_m", "north_m", "east_m", "latitude_deg", "longitude_deg",
                        "airspeed_m_s", "flight_path_angle_deg", "heading_deg", "attitude_deg",
                        "angle_of_attack_deg", "body_rates_rad_s", "trim", "fix_flight_path"});
  mission.initial = ParseInitialState(state);
  if (mission.environment.earth.model == EarthModel::kFlat) {
    const std::string reason = "over a flat Earth (give north_m, east_m)";
    state.Forbid("latitude_deg", reason);
    state.Forbid("longitude_deg", reason);
  } else {
    const std::string reason = "over a round Earth (give latitude_deg, longitude_deg)";
    state.Forbid("north_m", reason);
    state.Forbid("east_m", reason);
    state.Forbid("trim", "over a round Earth (the trim is a flat-Earth one)");
    mission.initial.latitude_deg = state.NumberOr("latitude_deg", 0, Range::Closed(-90, 90));
    mission.initial.longitude_deg = state.NumberOr("longitude_deg", 0, Range::Closed(-180, 180));
  }
  mission.integrator = ParseIntegrator(root);
  mission.sm2 = ParseSm2Settings(root, mission);
  {
    std::vector<std::string> names;
    std::vector<Field> name_fields;
    for (const Field& item : root.ListOrEmpty("sensors")) {
      mission.sensors.push_back(ParseSensor(item));
      names.push_back(mission.sensors.back().name);
      name_fields.push_back(KeyField(item, "name"));
    }
    CheckUnique("sensor", names, name_fields, "sensors");
    names.clear();
    name_fields.clear();
    for (const Field& item : root.ListOrEmpty("pyros")) {
      mission.pyros.push_back(ParsePyro(item, mission.parachutes));
      names.push_back(mission.pyros.back().name);
      name_fields.push_back(KeyField(item, "name"));
    }
    CheckUnique("pyro channel", names, name_fields, "pyros");
  }
  // The start and the ground inside the atmosphere model's range (beyond it the air would be
  // held at the end value: a run through made-up air).
  const Environment& env = mission.environment;
  const auto check_in_atmosphere = [&](const Field* f, const std::string& path, double value) {
    if (value >= env.atmosphere_min_altitude_m && value <= env.atmosphere_max_altitude_m) return;
    const std::string model =
        env.atmosphere_model == AtmosphereModel::kTable
            ? "the atmosphere table " + env.atmosphere_table_path
            : (env.atmosphere_model == AtmosphereModel::kCubicFit ? "the cubic_fit atmosphere"
                                                                  : "the us1976 atmosphere");
    const std::string what =
        "must be inside " + model + "'s range [" + FormatNumber(env.atmosphere_min_altitude_m) +
        ", " + FormatNumber(env.atmosphere_max_altitude_m) + "] m, got " + FormatNumber(value);
    if (f) Fail(*f, what);
    Fail(root.Find("integrator") ? root.Find("integrator")->line : 0, path, what);
  };
  check_in_atmosphere(&state.Require("altitude_m"), "initial_state.altitude_m",
                      mission.initial.altitude_m);
  std::optional<Field> ground;  // the field, when the file gives it
  if (const Field* integrator = root.Find("integrator");
      integrator && integrator->node.IsMap() && integrator->node["ground_altitude_m"]) {
    ground.emplace(KeyField(*integrator, "ground_altitude_m"));
  }
  check_in_atmosphere(ground ? &*ground : nullptr, "integrator.ground_altitude_m",
                      mission.integrator.ground_altitude_m);
  if (mission.initial.altitude_m <= mission.integrator.ground_altitude_m) {
    Fail(state.Require("altitude_m"), "must be above integrator.ground_altitude_m (" +
                                          FormatNumber(mission.integrator.ground_altitude_m) +
                                          " m), got " + FormatNumber(mission.initial.altitude_m));
  }
  return mission;
}

Environment Loader::ParseEnvironment(const MapView& root) const {
  Environment env;
  const std::optional<MapView> m =
      root.OptionalMap("environment", {"atmosphere", "gravity", "wind", "earth"});
  if (!m) {
    env.atmosphere = physics::MakeUsStandard1976();
    return env;
  }
  env.atmosphere = ParseAtmosphere(*m, env);
  if (const std::optional<MapView> e =
          m->OptionalMap("earth", {"model", "rotating", "j2", "radius_m"})) {
    EarthSettings& earth = env.earth;
    if (const Field* model = e->Find("model")) {
      constexpr EarthModel kModels[] = {EarthModel::kFlat, EarthModel::kSphere, EarthModel::kWgs84};
      earth.model = kModels[Choice(*model, {"flat", "sphere", "wgs84"})];
    }
    if (earth.model == EarthModel::kFlat) {
      const std::string reason = "with earth model 'flat' (a round Earth's setting)";
      e->Forbid("rotating", reason);
      e->Forbid("j2", reason);
      e->Forbid("radius_m", reason);
    } else {
      earth.rotating = e->BoolOr("rotating", true);
      // J2 belongs to the ellipsoid; a sphere's gravity is the point mass's unless asked.
      earth.j2 = e->BoolOr("j2", earth.model == EarthModel::kWgs84);
      if (earth.model == EarthModel::kWgs84) {
        e->Forbid("radius_m", "with earth model 'wgs84' (its axes are fixed)");
      }
      earth.radius_m = e->NumberOr("radius_m", earth.radius_m, Range::Positive());
      // Gravity comes from the round Earth (GM / r^2, J2): the flat Earth's map would be ignored.
      m->Forbid("gravity", "with a round Earth (its gravity is GM / r^2 with J2 if asked)");
    }
  }
  if (const std::optional<MapView> g =
          m->OptionalMap("gravity", {"model", "g0_m_s2", "earth_radius_m"})) {
    if (const Field* model = g->Find("model")) {
      env.gravity_model = Choice(*model, {"constant", "inverse_square"}) == 0
                              ? GravityModel::kConstant
                              : GravityModel::kInverseSquare;
    }
    env.gravity_m_s2 = g->NumberOr("g0_m_s2", env.gravity_m_s2, Range::Positive());
    env.earth_radius_m = g->NumberOr("earth_radius_m", env.earth_radius_m, Range::Positive());
  }
  if (const Field* wind = m->Find("wind")) env.wind = ParseWind(*wind);
  return env;
}

std::shared_ptr<const physics::Atmosphere> Loader::ParseAtmosphere(const MapView& env,
                                                                   Environment& out) const {
  const std::optional<MapView> m = env.OptionalMap("atmosphere", {"model", "table"});
  if (!m) return physics::MakeUsStandard1976();
  if (const Field* model = m->Find("model")) {
    constexpr AtmosphereModel kModels[] = {AtmosphereModel::kUsStandard1976,
                                           AtmosphereModel::kCubicFit, AtmosphereModel::kTable};
    out.atmosphere_model = kModels[Choice(*model, {"us1976", "cubic_fit", "table"})];
  }
  if (out.atmosphere_model != AtmosphereModel::kTable) {
    m->Forbid("table", "unless model is `table`");
    if (out.atmosphere_model == AtmosphereModel::kCubicFit) {
      out.atmosphere_max_altitude_m = 20000;  // Guglieri's fits cover 0-20 km
      return physics::MakeCubicFitAtmosphere();
    }
    return physics::MakeUsStandard1976();
  }
  out.atmosphere_table_path = ResolvePath(m->Require("table"));
  std::vector<physics::AtmosphereSample> rows =
      LoadTable(m->Require("table"), out.atmosphere_table_path, LoadAtmosphereCsv);
  out.atmosphere_min_altitude_m = rows.front().altitude_m;
  out.atmosphere_max_altitude_m = rows.back().altitude_m;
  return physics::MakeTabulatedAtmosphere(std::move(rows));
}

physics::WindProfile Loader::ParseWind(const Field& f) const {
  std::vector<physics::WindSample> samples;
  for (const Field& item : List(f)) {
    const MapView m = Map(item, {"altitude_m", "north_m_s", "east_m_s"});
    physics::WindSample s;
    s.altitude_m = m.Number("altitude_m");
    if (!samples.empty() && s.altitude_m <= samples.back().altitude_m) {
      Fail(m.Require("altitude_m"), "wind altitudes must increase strictly, got " +
                                        FormatNumber(s.altitude_m) + " after " +
                                        FormatNumber(samples.back().altitude_m));
    }
    s.north_m_s = m.NumberOr("north_m_s", 0, Range::Any());
    s.east_m_s = m.NumberOr("east_m_s", 0, Range::Any());
    samples.push_back(s);
  }
  return physics::WindProfile(std::move(samples));
}

Eigen::Matrix3d Loader::ParseInertia(const Field& f) const {
  const MapView m = Map(f, {"Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"});
  const double ixx = m.Number("Ixx", Range::Positive());
  const double iyy = m.Number("Iyy", Range::Positive());
  const double izz = m.Number("Izz", Range::Positive());
  const double ixy = m.NumberOr("Ixy", 0, Range::Any());
  const double ixz = m.NumberOr("Ixz", 0, Range::Any());
  const double iyz = m.NumberOr("Iyz", 0, Range::Any());
  Eigen::Matrix3d inertia;
  inertia << ixx, -ixy, -ixz, -ixy, iyy, -iyz, -ixz, -iyz, izz;
  const Eigen::Vector3d principal =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia, Eigen::EigenvaluesOnly)
          .eigenvalues();  // ascending
  const double smallest = principal[0];
  if (!(smallest > 0)) {
    Fail(f,
         "the inertia tensor [Ixx -Ixy -Ixz; -Ixy Iyy -Iyz; -Ixz -Iyz Izz] must be positive "
         "definite, got a smallest principal moment of " +
             FormatNumber(smallest) + " kg m^2 (the products of inertia are too large)");
  }
  // A rigid body's principal moments obey the triangle inequality I1 + I2 >= I3 (each is an
  // integral of r^2 - x_i^2 over the mass; equality for a flat plate): the largest may not exceed
  // the sum of the other two. Relative slack 1e-9 for the round-off of a plate's given moments.
  if (principal[0] + principal[1] < principal[2] * (1 - 1e-9)) {
    Fail(f, "the principal moments of inertia " + FormatNumber(principal[0]) + ", " +
                FormatNumber(principal[1]) + " and " + FormatNumber(principal[2]) +
                " kg m^2 break the triangle inequality: the largest must be at most the sum of "
                "the other two (" +
                FormatNumber(principal[0] + principal[1]) +
                " kg m^2); no rigid body has such an inertia");
  }
  return inertia;
}

Vehicle Loader::ParseVehicle(const MapView& root) const {
  const MapView m = root.Map("vehicle", {"name", "mass", "mass_ramps", "aerodynamics"});
  Vehicle vehicle;
  if (const Field* name = m.Find("name")) vehicle.name = String(*name);

  const MapView mass = m.Map("mass", {"mass_kg", "inertia_kg_m2", "cg_m"});
  vehicle.mass.mass_kg = mass.Number("mass_kg", Range::Positive());
  vehicle.mass.inertia_kg_m2 = ParseInertia(mass.Require("inertia_kg_m2"));
  vehicle.mass.cg_B_m = mass.Vector3("cg_m");

  for (const Field& item : m.ListOrEmpty("mass_ramps")) {
    const MapView r = Map(item, {"start_altitude_m", "end_altitude_m", "delta_mass_kg"});
    AltitudeMassRamp ramp;
    ramp.start_altitude_m = r.Number("start_altitude_m");
    ramp.end_altitude_m = r.Number("end_altitude_m");
    ramp.delta_mass_kg = r.Number("delta_mass_kg");
    if (!(ramp.start_altitude_m > ramp.end_altitude_m)) {
      Fail(r.Require("end_altitude_m"),
           "must be below start_altitude_m (a ramp runs while descending), got start " +
               FormatNumber(ramp.start_altitude_m) + " m and end " +
               FormatNumber(ramp.end_altitude_m) + " m");
    }
    vehicle.mass_ramps.push_back(ramp);
  }
  vehicle.aero = ParseAerodynamics(m);
  return vehicle;
}

Aerodynamics Loader::ParseAerodynamics(const MapView& vehicle) const {
  const MapView m =
      vehicle.Map("aerodynamics",
                  {"reference_diameter_m", "reference_cg_m", "reference_area_m2", "span_m",
                   "chord_m", "rate_normalisation", "table", "table_2d", "coefficients", "scale"});
  Aerodynamics aero;
  aero.reference_diameter_m = m.Number("reference_diameter_m", Range::Positive());
  aero.reference_cg_B_m = m.Vector3("reference_cg_m");
  aero.reference_area_m2 = m.NumberOr("reference_area_m2", 0, Range::Positive());
  aero.span_m = m.NumberOr("span_m", 0, Range::Positive());
  aero.chord_m = m.NumberOr("chord_m", 0, Range::Positive());
  if (const Field* norm = m.Find("rate_normalisation")) {
    aero.half_length_rates = Choice(*norm, {"diameter", "half_length"}) == 1;
  }
  const std::string source = m.ExactlyOne({"table", "table_2d", "coefficients"});
  if (source == "table") {
    aero.table_path = ResolvePath(m.Require("table"));
    aero.table = LoadTable(m.Require("table"), aero.table_path, LoadAeroTableCsv);
  } else if (source == "table_2d") {
    aero.table_path = ResolvePath(m.Require("table_2d"));
    aero.table_2d = std::make_shared<const physics::AeroTable2D>(
        LoadTable(m.Require("table_2d"), aero.table_path, LoadAeroTable2DCsv));
  } else {
    const MapView c = m.Map("coefficients", {"CX", "CZ", "CM", "CXq", "CZq", "CMq", "Clp", "CD",
                                             "Cnr", "CYbeta", "Clbeta", "Cnbeta"});
    aero.cd = c.NumberOr("CD", 0, Range::Any());
    aero.cnr = c.OptionalNumber("Cnr", Range::Any());
    aero.cy_beta = c.NumberOr("CYbeta", 0, Range::Any());
    aero.cl_beta = c.NumberOr("Clbeta", 0, Range::Any());
    aero.cn_beta = c.NumberOr("Cnbeta", 0, Range::Any());
    physics::LongitudinalCoefficients k;
    k.cx = c.NumberOr("CX", 0, Range::Any());
    k.cz = c.NumberOr("CZ", 0, Range::Any());
    k.cm = c.NumberOr("CM", 0, Range::Any());
    k.cxq = c.NumberOr("CXq", 0, Range::Any());
    k.czq = c.NumberOr("CZq", 0, Range::Any());
    k.cmq = c.NumberOr("CMq", 0, Range::Any());
    k.clp = c.NumberOr("Clp", 0, Range::Any());
    aero.table = physics::AeroTable::Constant(k);
  }
  // Factors on the coefficients (1 if not given): what a dispersion campaign varies
  // (docs/campaign.md) without editing the table's file.
  if (const std::optional<MapView> s =
          m.OptionalMap("scale", {"CX", "CZ", "CM", "CXq", "CZq", "CMq", "Clp"})) {
    if (source == "table_2d")
      m.Forbid("scale", "with `table_2d` (scale the 1-D `table` or `coefficients`)");
    physics::LongitudinalCoefficients f;
    f.cx = s->NumberOr("CX", 1, Range::NonNegative());
    f.cz = s->NumberOr("CZ", 1, Range::NonNegative());
    f.cm = s->NumberOr("CM", 1, Range::NonNegative());
    f.cxq = s->NumberOr("CXq", 1, Range::NonNegative());
    f.czq = s->NumberOr("CZq", 1, Range::NonNegative());
    f.cmq = s->NumberOr("CMq", 1, Range::NonNegative());
    f.clp = s->NumberOr("Clp", 1, Range::NonNegative());
    aero.table = aero.table.Scaled(f);
  }
  return aero;
}

Parachute Loader::ParseParachute(const Field& f) const {
  const MapView m = Map(f, {"name", "canopy_count", "nominal_diameter_m", "drag_area_m2",
                            "drag_coefficient", "cluster_efficiency", "wake_efficiency", "porosity",
                            "inflated_radius_m", "inflated_height_m", "mass_kg", "added_mass",
                            "deployment_velocity_deficit_m_s", "stages", "suspension", "sm2"});
  const Range efficiency = Range::OpenClosed(0, 1);
  Parachute p;
  p.name = Name(m.Require("name"));
  p.canopy_count = m.IntegerOr("canopy_count", 1, 1);
  p.nominal_diameter_m = m.Number("nominal_diameter_m", Range::Positive());
  if (m.ExactlyOne({"drag_area_m2", "drag_coefficient"}) == "drag_area_m2") {
    p.drag_area_m2 = m.Number("drag_area_m2", Range::Positive());
  } else {
    const double cd = m.Number("drag_coefficient", Range::Positive());
    p.drag_area_m2 = cd * kPi * p.nominal_diameter_m * p.nominal_diameter_m / 4;
  }
  p.cluster_efficiency = m.NumberOr("cluster_efficiency", 1, efficiency);
  p.wake_efficiency = m.NumberOr("wake_efficiency", 1, efficiency);
  p.porosity = m.Number("porosity", Range::Closed(0, 0.5));
  p.inflated_radius_m = m.Number("inflated_radius_m", Range::Positive());
  p.inflated_height_m = m.Number("inflated_height_m", Range::Positive());
  p.mass_kg = m.Number("mass_kg", Range::Positive());
  if (const std::optional<MapView> a =
          m.OptionalMap("added_mass", {"follows_inflation", "keep_rate_term"})) {
    p.added_mass_follows_inflation = a->BoolOr("follows_inflation", false);
    p.keep_added_mass_rate = a->BoolOr("keep_rate_term", true);
  }
  p.deployment_velocity_deficit_m_s =
      m.NumberOr("deployment_velocity_deficit_m_s", 0, Range::NonNegative());
  p.stages = ParseStages(m.Require("stages"));
  p.suspension = ParseSuspension(m.Require("suspension"));
  if (const Field* sm2 = m.Find("sm2")) p.sm2 = ParseSm2Parachute(*sm2, p);
  return p;
}

Sm2Parachute Loader::ParseSm2Parachute(const Field& f, const Parachute& chute) const {
  const MapView m =
      Map(f, {"aero_table", "lines_length_m", "bridle_length_m", "bridle_attachments_m",
              "bridle_length_offsets_m", "normal_added_mass_ratio", "rotational_added_inertia_m2",
              "inertia_kg_m2", "trim_offset_deg", "spin_damping_coefficient", "torsion"});
  Sm2Parachute s;
  s.given = true;
  if (const Field* table = m.Find("aero_table")) {
    s.aero_table_path = ResolvePath(*table);
    s.aero = LoadTable(*table, s.aero_table_path, LoadCanopyAeroTableCsv);
  }
  const Suspension& sus = chute.suspension;
  s.lines_length_m =
      m.NumberOr("lines_length_m", 0.5 * sus.unstretched_length_m, Range::Positive());
  s.bridle_length_m =
      m.NumberOr("bridle_length_m", 0.1 * sus.unstretched_length_m, Range::Positive());
  const std::size_t n = static_cast<std::size_t>(sus.bridle_count);
  if (n > static_cast<std::size_t>(physics::kMaxBridles)) {
    Fail(f, "SM2 takes at most " + std::to_string(physics::kMaxBridles) +
                " bridles per parachute, suspension.bridle_count is " + std::to_string(n));
  }
  if (const Field* list = m.Find("bridle_attachments_m")) {
    const std::vector<Field> items = List(*list);
    if (items.size() != n) {
      Fail(*list, "needs one attachment point per bridle (suspension.bridle_count = " +
                      std::to_string(n) + "), got " + std::to_string(items.size()));
    }
    for (const Field& item : items) s.bridle_attachments_B_m.push_back(Vector3(item));
  } else {
    s.bridle_attachments_B_m.assign(n, sus.attachment_B_m);
  }
  if (const Field* list = m.Find("bridle_length_offsets_m")) {
    const std::vector<Field> items = List(*list);
    if (items.size() != n) {
      Fail(*list, "needs one offset per bridle (suspension.bridle_count = " + std::to_string(n) +
                      "), got " + std::to_string(items.size()));
    }
    for (const Field& item : items) {
      s.bridle_length_offsets_m.push_back(
          Number(item, Range::Closed(-0.5 * s.bridle_length_m, 0.5 * s.bridle_length_m)));
    }
  } else {
    s.bridle_length_offsets_m.assign(n, 0.0);
  }
  if (s.lines_length_m + s.bridle_length_m >= sus.unstretched_length_m) {
    Fail(f, "lines_length_m + bridle_length_m (" + FormatNumber(s.lines_length_m) + " + " +
                FormatNumber(s.bridle_length_m) +
                " m) must be shorter than suspension.unstretched_length_m (" +
                FormatNumber(sus.unstretched_length_m) + " m): the riser takes the rest");
  }
  s.normal_added_mass_ratio = m.OptionalNumber("normal_added_mass_ratio", Range::NonNegative());
  s.rotational_added_inertia_m2 =
      m.OptionalNumber("rotational_added_inertia_m2", Range::NonNegative());
  if (const std::optional<MapView> inertia =
          m.OptionalMap("inertia_kg_m2", {"axial", "transverse"})) {
    s.inertia_kg_m2 = Eigen::Vector2d(inertia->Number("axial", Range::Positive()),
                                      inertia->Number("transverse", Range::Positive()));
  }
  s.trim_offset_deg = m.NumberOr("trim_offset_deg", 0, Range::Closed(-45, 45));
  s.spin_damping_coefficient = m.NumberOr("spin_damping_coefficient", 0, Range::Closed(-1, 0));
  if (const std::optional<MapView> t =
          m.OptionalMap("torsion", {"stiffness_N_m_rad", "riser_width_m", "damping_N_m_s_rad"})) {
    s.torsional_stiffness_N_m_rad = t->NumberOr("stiffness_N_m_rad", 0, Range::NonNegative());
    s.riser_width_m = t->NumberOr("riser_width_m", 0, Range::NonNegative());
    s.torsional_damping_N_m_s_rad = t->NumberOr("damping_N_m_s_rad", 0, Range::NonNegative());
  }
  return s;
}

Sm2Settings Loader::ParseSm2Settings(const MapView& root, const Mission& mission) const {
  Sm2Settings out;
  const std::optional<MapView> m = root.OptionalMap("sm2", {"turbulence", "calibration"});
  if (!m) return out;
  // SM2's own calibration: parameter names (mission_parameters.h) to the values SM2 runs with.
  // Each is checked by setting it, in order, on a copy of the mission.
  if (const Field* c = m->Find("calibration")) {
    if (!c->node.IsMap()) WrongType(*c, "a map of parameter names to values");
    Mission check = mission;
    for (const auto& kv : c->node) {
      if (!kv.first.IsScalar()) WrongType(*c, "a map of parameter names to values");
      const std::string key = kv.first.Scalar();
      const Field field{kv.second, Child(c->path, key), LineOf(kv.second)};
      const double value = Number(field);
      if (Status s = SetParameter(&check, key, value); !s.ok()) {
        Fail(field, s.message() + " (allowed names: " + kParameterNames + ")");
      }
      out.calibration.emplace_back(key, value);
    }
  }
  const std::optional<MapView> t =
      m->OptionalMap("turbulence", {"seed", "wind_at_20ft_m_s", "exceedance",
                                    "high_altitude_sigma_m_s", "intensity_scale", "spacing_m"});
  if (!t) return out;
  physics::DrydenParameters d;
  d.seed = static_cast<std::uint64_t>(t->IntegerOr("seed", 1, 0));
  d.wind_at_20ft_m_s = t->NumberOr("wind_at_20ft_m_s", d.wind_at_20ft_m_s, Range::NonNegative());
  if (const Field* e = t->Find("exceedance")) {
    const std::size_t k = Choice(*e, {"light", "moderate", "severe"});
    d.exceedance = k == 0   ? physics::kLightTurbulence
                   : k == 1 ? physics::kModerateTurbulence
                            : physics::kSevereTurbulence;
  }
  d.high_altitude_sigma_m_s = t->OptionalNumber("high_altitude_sigma_m_s", Range::NonNegative());
  d.intensity_scale = t->NumberOr("intensity_scale", 1, Range::NonNegative());
  out.turbulence_spacing_m = t->NumberOr("spacing_m", 1.0, Range::Closed(0.01, 100));
  out.turbulence = d;
  return out;
}

std::vector<ReefingStage> Loader::ParseStages(const Field& f) const {
  const std::vector<Field> items = List(f);
  if (items.empty()) Fail(f, "needs at least one reefing stage, got an empty list");
  std::vector<ReefingStage> stages;
  double sum = 0;
  std::string terms;
  for (const Field& item : items) {
    const MapView m = Map(item, {"fraction", "fill_time_s", "exponent"});
    ReefingStage stage;
    stage.fraction = m.Number("fraction", Range::OpenClosed(0, 1));
    stage.fill_time_s = m.OptionalNumber("fill_time_s", Range::Positive());
    stage.exponent = m.NumberOr("exponent", 2, Range::Positive());
    sum += stage.fraction;
    terms += (terms.empty() ? "" : " + ") + m.Require("fraction").node.Scalar();
    stages.push_back(stage);
  }
  if (std::abs(sum - 1) > kFractionSumTolerance) {
    Fail(f, "stage fractions must sum to 1 (within 1e-9), got " + FormatNumber(sum) + " (" + terms +
                ")");
  }
  return stages;
}

Suspension Loader::ParseSuspension(const Field& f) const {
  const MapView m = Map(
      f, {"unstretched_length_m", "riser_stiffness_N_m", "bridle_stiffness_N_m", "bridle_count",
          "damping_ratio", "damping_N_s_m", "attachment_m", "stretch_measured_at", "direction"});
  Suspension s;
  s.unstretched_length_m = m.Number("unstretched_length_m", Range::Positive());
  s.riser_stiffness_N_m = m.Number("riser_stiffness_N_m", Range::Positive());
  s.bridle_stiffness_N_m = m.Number("bridle_stiffness_N_m", Range::Positive());
  s.bridle_count = Integer(m.Require("bridle_count"), 1);
  if (m.ExactlyOne({"damping_ratio", "damping_N_s_m"}) == "damping_ratio") {
    s.damping_ratio = m.Number("damping_ratio", Range::NonNegative());
  } else {
    s.damping_N_s_m = m.Number("damping_N_s_m", Range::NonNegative());
  }
  s.attachment_B_m = m.Vector3("attachment_m");
  if (const Field* at = m.Find("stretch_measured_at")) {
    s.stretch_measured_at_cg = Choice(*at, {"attachment_point", "cg"}) == 1;
  }
  if (const Field* direction = m.Find("direction")) {
    s.riser_along_flight_path = Choice(*direction, {"trailing", "flight_path"}) == 1;
  }
  return s;
}

ParsedEvent Loader::ParseEvent(const Field& f) const {
  const MapView m = Map(f, {"name", "at", "actions"});
  Event event;
  event.name = Name(m.Require("name"));
  event.trigger = ParseTrigger(m.Require("at"));
  std::vector<ActionSource> sources;
  for (const Field& item : m.ListOrEmpty("actions")) {
    event.actions.push_back(ParseAction(item, sources));
  }
  std::optional<Field> after;
  if (event.trigger.kind == TriggerKind::kAfterEvent)
    after.emplace(KeyField(m.Require("at"), "after"));
  return {std::move(event), m.Require("name"), std::move(after), std::move(sources)};
}

Trigger Loader::ParseTrigger(const Field& f) const {
  const MapView m = Map(f, {"time_s", "altitude_m", "after", "delay_s"});
  Trigger t;
  const std::string kind = m.ExactlyOne({"time_s", "altitude_m", "after"});
  if (kind == "after") {
    t.kind = TriggerKind::kAfterEvent;
    t.after_event = Name(m.Require("after"));
    t.delay_s = m.NumberOr("delay_s", 0, Range::NonNegative());
    return t;
  }
  m.Forbid("delay_s", "without `after`");
  if (kind == "time_s") {
    t.kind = TriggerKind::kTime;
    t.time_s = m.Number("time_s", Range::NonNegative());
  } else {
    t.kind = TriggerKind::kAltitude;
    t.altitude_m = m.Number("altitude_m");
  }
  return t;
}

Action Loader::ParseAction(const Field& f, std::vector<ActionSource>& sources) const {
  const std::vector<std::string> kinds = {"mass", "snatch", "disreef", "release", "bridle_cut"};
  const MapView m = Map(f, kinds);
  const std::string kind = m.ExactlyOne(kinds);
  const Field& value = m.Require(kind);
  Action a;
  ActionSource& source = sources.emplace_back();
  if (kind == "mass") {
    a.kind = ActionKind::kMassChange;
    a.mass_change = ParseMassChange(value);
  } else if (kind == "bridle_cut") {
    a.kind = ActionKind::kBridleCut;
    const MapView cut = Map(value, {"parachute", "count"});
    a.parachute = Name(cut.Require("parachute"));
    a.count = cut.IntegerOr("count", 1, 1);
    source.parachute.emplace(cut.Require("parachute"));
    if (const Field* count = cut.Find("count")) source.count.emplace(*count);
  } else {
    a.kind = kind == "snatch"    ? ActionKind::kSnatch
             : kind == "disreef" ? ActionKind::kDisreef
                                 : ActionKind::kRelease;
    a.parachute = Name(value);
    source.parachute.emplace(value);
  }
  return a;
}

std::string Loader::Identifier(const Field& f, const std::string& what) const {
  const std::string name = Name(f);
  if (Status s = ValidateIdentifier(name, what); !s.ok()) Fail(f, s.message());
  return name;
}

sensors::TriadErrors Loader::ParseTriad(const Field* f, const std::string& unit,
                                        const std::string& rate_unit) const {
  sensors::TriadErrors e;
  if (!f) return e;
  const MapView m =
      Map(*f, {"bias_" + unit, "scale_factor", "misalignment_rad", "noise_" + unit + "_per_rt_hz",
               "bias_walk_" + rate_unit + "_per_rt_hz", "range_" + unit, "resolution_" + unit});
  e.bias = m.Vector3Or("bias_" + unit, Eigen::Vector3d::Zero());
  e.scale_factor = m.Vector3Or("scale_factor", Eigen::Vector3d::Zero());
  e.misalignment_rad = m.Vector3Or("misalignment_rad", Eigen::Vector3d::Zero());
  for (int i = 0; i < 3; ++i) {
    if (!(std::abs(e.scale_factor[i]) < 0.5)) {
      Fail(m.Require("scale_factor"),
           "scale-factor errors must lie in (-0.5, 0.5), got " + FormatNumber(e.scale_factor[i]));
    }
    if (!(std::abs(e.misalignment_rad[i]) <= 0.1)) {
      Fail(m.Require("misalignment_rad"), "misalignments are small angles, at most 0.1 rad, got " +
                                              FormatNumber(e.misalignment_rad[i]));
    }
  }
  e.noise_density = m.NumberOr("noise_" + unit + "_per_rt_hz", 0, Range::NonNegative());
  e.bias_random_walk = m.NumberOr("bias_walk_" + rate_unit + "_per_rt_hz", 0, Range::NonNegative());
  e.range = m.NumberOr("range_" + unit, 0, Range::Positive());
  e.resolution = m.NumberOr("resolution_" + unit, 0, Range::Positive());
  return e;
}

Sensor Loader::ParseSensor(const Field& f) const {
  const MapView probe(*this, f,
                      {"name", "type", "rate_hz", "seed", "position_m", "orientation_deg",
                       "accelerometer", "gyroscope", "time_constant_s", "bias_Pa", "noise_Pa",
                       "resolution_Pa", "latency_s", "position_noise_m", "velocity_noise_m_s"});
  Sensor s;
  s.name = Identifier(probe.Require("name"), "sensor name");
  const std::vector<std::string> types = {"imu", "barometer", "gnss"};
  const std::size_t type = Choice(probe.Require("type"), types);
  s.kind = static_cast<SensorKind>(type);
  // Each type has its own keys: a key of another type is an error, not silently ignored.
  std::vector<std::string> common = {"name", "type", "rate_hz", "seed"};
  std::vector<std::string> own;
  if (s.kind == SensorKind::kImu) {
    own = {"position_m", "orientation_deg", "accelerometer", "gyroscope"};
  } else if (s.kind == SensorKind::kBarometer) {
    own = {"time_constant_s", "bias_Pa", "noise_Pa", "resolution_Pa"};
  } else {
    own = {"latency_s", "position_noise_m", "velocity_noise_m_s"};
  }
  common.insert(common.end(), own.begin(), own.end());
  const MapView m = Map(f, common);
  s.rate_hz = m.Number("rate_hz", Range::OpenClosed(0, 1000));
  const std::uint64_t seed = m.Has("seed")
                                 ? static_cast<std::uint64_t>(Integer(m.Require("seed"), 0))
                                 : sensors::SeedFromName(s.name);
  switch (s.kind) {
    case SensorKind::kImu: {
      s.imu.rate_hz = s.rate_hz;
      s.imu.seed = seed;
      s.imu.position_B_m = m.Vector3Or("position_m", Eigen::Vector3d::Zero());
      const Eigen::Vector3d deg = m.Vector3Or("orientation_deg", Eigen::Vector3d::Zero());
      constexpr double kDegToRad = 3.14159265358979323846 / 180;
      // The sensor axes from the body axes as the attitude is from NED: 3-2-1 angles.
      s.imu.C_SB = physics::EarthToBody(
          physics::QuaternionFromEuler(deg[0] * kDegToRad, deg[1] * kDegToRad, deg[2] * kDegToRad));
      s.imu.accelerometer = ParseTriad(m.Find("accelerometer"), "m_s2", "m_s3");
      s.imu.gyroscope = ParseTriad(m.Find("gyroscope"), "rad_s", "rad_s2");
      break;
    }
    case SensorKind::kBarometer:
      s.barometer.rate_hz = s.rate_hz;
      s.barometer.seed = seed;
      s.barometer.time_constant_s = m.NumberOr("time_constant_s", 0, Range::NonNegative());
      s.barometer.bias_Pa = m.NumberOr("bias_Pa", 0, Range::Any());
      s.barometer.noise_Pa = m.NumberOr("noise_Pa", 0, Range::NonNegative());
      s.barometer.resolution_Pa = m.NumberOr("resolution_Pa", 0, Range::Positive());
      break;
    case SensorKind::kGnss:
      s.gnss.rate_hz = s.rate_hz;
      s.gnss.seed = seed;
      s.gnss.latency_s = m.NumberOr("latency_s", 0, Range::Closed(0, 2));
      s.gnss.position_noise_m = m.Vector3Or("position_noise_m", Eigen::Vector3d::Zero());
      for (int i = 0; i < 3; ++i) {
        if (!(s.gnss.position_noise_m[i] >= 0)) {
          Fail(m.Require("position_noise_m"),
               "noise sigmas must be >= 0, got " + FormatNumber(s.gnss.position_noise_m[i]));
        }
      }
      s.gnss.velocity_noise_m_s = m.NumberOr("velocity_noise_m_s", 0, Range::NonNegative());
      break;
  }
  return s;
}

PyroChannel Loader::ParsePyro(const Field& f, const std::vector<Parachute>& parachutes) const {
  const MapView m = Map(f, {"name", "delay_s", "actions"});
  PyroChannel c;
  c.name = Identifier(m.Require("name"), "pyro channel name");
  c.delay_s = m.NumberOr("delay_s", 0, Range::Closed(0, 600));
  std::vector<ActionSource> sources;
  const std::vector<Field> items = List(m.Require("actions"));
  if (items.empty()) Fail(m.Require("actions"), "a pyro channel needs at least one action");
  std::vector<std::string> chute_names;
  for (const Parachute& p : parachutes) chute_names.push_back(p.name);
  for (const Field& item : items) {
    c.actions.push_back(ParseAction(item, sources));
    if (c.actions.back().kind == ActionKind::kMassChange) {
      Fail(item,
           "a pyro channel acts on parachutes (snatch, disreef, release, bridle_cut); "
           "put a mass change in the timeline");
    }
    const std::string& name = c.actions.back().parachute;
    if (std::find(chute_names.begin(), chute_names.end(), name) == chute_names.end()) {
      Fail(*sources.back().parachute, "unknown parachute " + Quote(name) + ";" +
                                          Suggestion(name, chute_names) +
                                          " known parachutes: " + JoinQuoted(chute_names));
    }
  }
  return c;
}

MassChange Loader::ParseMassChange(const Field& f) const {
  const MapView m = Map(f, {"mass_kg", "inertia_kg_m2", "cg_m"});
  if (!m.Has("mass_kg") && !m.Has("inertia_kg_m2") && !m.Has("cg_m")) {
    Fail(f, "give at least one of `mass_kg`, `inertia_kg_m2` and `cg_m`, found none");
  }
  MassChange c;
  c.mass_kg = m.OptionalNumber("mass_kg", Range::Positive());
  if (const Field* inertia = m.Find("inertia_kg_m2")) c.inertia_kg_m2 = ParseInertia(*inertia);
  if (m.Has("cg_m")) c.cg_B_m = m.Vector3("cg_m");
  return c;
}

void Loader::CheckUnique(const std::string& what, const std::vector<std::string>& names,
                         const std::vector<Field>& fields, const std::string& list_path) const {
  std::map<std::string, std::size_t> first;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto [it, inserted] = first.emplace(names[i], i);
    if (!inserted) {
      Fail(fields[i], "duplicate " + what + " name " + Quote(names[i]) + " (also " +
                          Index(list_path, it->second) + ", line " +
                          std::to_string(fields[it->second].line) + ")");
    }
  }
}

void Loader::CheckEventReferences(const std::vector<ParsedEvent>& events,
                                  const std::vector<Parachute>& parachutes) const {
  std::vector<std::string> names;
  std::vector<Field> name_fields;
  for (const ParsedEvent& e : events) {
    names.push_back(e.event.name);
    name_fields.push_back(e.name);
  }
  CheckUnique("event", names, name_fields, "events");

  // Each event names at most one predecessor, so a walk from any event either ends at a time or
  // altitude trigger or enters a cycle.
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::vector<std::size_t> next(events.size(), kNone);
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (!events[i].after) continue;
    const std::string& after = events[i].event.trigger.after_event;
    const auto it = std::find(names.begin(), names.end(), after);
    if (it == names.end()) {
      Fail(*events[i].after, "unknown event " + Quote(after) + ";" + Suggestion(after, names) +
                                 " known events: " + JoinQuoted(names));
    }
    next[i] = static_cast<std::size_t>(it - names.begin());
  }
  for (std::size_t start = 0; start < events.size(); ++start) {
    std::vector<std::size_t> walk;
    std::size_t i = start;
    while (i != kNone && std::find(walk.begin(), walk.end(), i) == walk.end()) {
      walk.push_back(i);
      i = next[i];
    }
    if (i == start) {  // back at the start: `start` is the first event of a cycle
      std::string chain;
      for (std::size_t k : walk) chain += names[k] + " -> ";
      Fail(*events[start].after, "the `after` chain loops: " + chain + names[start] +
                                     "; a chain must end at an event triggered by time_s or "
                                     "altitude_m");
    }
  }

  // Parachute actions, counted over the whole timeline (whatever order the events fire in).
  struct Usage {
    int snatches = 0, disreefs = 0, releases = 0, bridles_cut = 0;
    std::optional<Field> needs_snatch;  ///< the first disreef, release or cut
  };
  std::vector<std::string> chute_names;
  for (const Parachute& p : parachutes) chute_names.push_back(p.name);
  std::vector<Usage> usage(parachutes.size());
  for (const ParsedEvent& e : events) {
    for (std::size_t k = 0; k < e.event.actions.size(); ++k) {
      const Action& a = e.event.actions[k];
      if (!e.actions[k].parachute) continue;  // a mass change
      const Field& at = *e.actions[k].parachute;
      const auto it = std::find(chute_names.begin(), chute_names.end(), a.parachute);
      if (it == chute_names.end()) {
        Fail(at, "unknown parachute " + Quote(a.parachute) + ";" +
                     Suggestion(a.parachute, chute_names) +
                     " known parachutes: " + JoinQuoted(chute_names));
      }
      const Parachute& p = parachutes[static_cast<std::size_t>(it - chute_names.begin())];
      Usage& u = usage[static_cast<std::size_t>(it - chute_names.begin())];
      if (a.kind != ActionKind::kSnatch && !u.needs_snatch) u.needs_snatch.emplace(at);
      const int stages = static_cast<int>(p.stages.size());
      if (a.kind == ActionKind::kSnatch && ++u.snatches > 1) {
        Fail(at, "parachute " + Quote(p.name) +
                     " is snatched a second time; a parachute deploys "
                     "once");
      }
      if (a.kind == ActionKind::kDisreef && ++u.disreefs > stages - 1) {
        Fail(at, "parachute " + Quote(p.name) + " has " + std::to_string(stages) +
                     " reefing stage(s), so at most " + std::to_string(stages - 1) +
                     " disreef(s) over the mission; this is disreef number " +
                     std::to_string(u.disreefs) + ": no stage is left to start");
      }
      if (a.kind == ActionKind::kRelease && ++u.releases > 1) {
        Fail(at, "parachute " + Quote(p.name) + " is released a second time");
      }
      if (a.kind == ActionKind::kBridleCut &&
          (u.bridles_cut += a.count) > p.suspension.bridle_count) {
        Fail(e.actions[k].count ? *e.actions[k].count : at,
             "cuts " + std::to_string(u.bridles_cut) + " bridle(s) of " + Quote(p.name) +
                 " over the mission (this action " + std::to_string(a.count) +
                 "), but it has bridle_count " + std::to_string(p.suspension.bridle_count));
      }
    }
  }
  for (std::size_t c = 0; c < parachutes.size(); ++c) {
    if (usage[c].snatches == 0 && usage[c].needs_snatch) {
      Fail(*usage[c].needs_snatch, "parachute " + Quote(parachutes[c].name) +
                                       " is never snatched (no `snatch: " + parachutes[c].name +
                                       "` action), so it cannot be disreefed, released or cut");
    }
  }
}

InitialState Loader::ParseInitialState(const MapView& m) const {
  InitialState s;
  const Range angle = Range::Closed(-90, 90);
  s.trim = m.BoolOr("trim", false);
  s.altitude_m = m.Number("altitude_m");
  s.north_m = m.NumberOr("north_m", 0, Range::Any());
  s.east_m = m.NumberOr("east_m", 0, Range::Any());
  s.heading_deg = m.NumberOr("heading_deg", 0, Range::Any());
  s.body_rates_rad_s = m.Vector3Or("body_rates_rad_s", Eigen::Vector3d::Zero());
  if (s.trim) {
    const std::string reason = "with trim: true (the trim computes the attitude)";
    m.Forbid("attitude_deg", reason);
    m.Forbid("angle_of_attack_deg", reason);
    s.trim_fix_flight_path = m.BoolOr("fix_flight_path", false);
    s.airspeed_m_s = m.NumberOr("airspeed_m_s", 0, Range::Positive());
    s.flight_path_angle_deg = s.trim_fix_flight_path
                                  ? m.Number("flight_path_angle_deg", angle)
                                  : m.NumberOr("flight_path_angle_deg", -90, angle);
    return s;
  }
  m.Forbid("fix_flight_path", "without trim: true");
  // At rest is allowed (a dropped body); the flight-path angle then only orients nothing.
  s.airspeed_m_s = m.Number("airspeed_m_s", Range::NonNegative());
  s.flight_path_angle_deg = m.Number("flight_path_angle_deg", angle);
  if (m.ExactlyOne({"attitude_deg", "angle_of_attack_deg"}) == "attitude_deg") {
    const MapView a = m.Map("attitude_deg", {"roll", "pitch", "yaw"});
    s.euler_deg = {a.Number("roll"), a.Number("pitch"), a.Number("yaw")};
  } else {
    // Wings level in the vertical plane of the velocity: theta = gamma + alpha, psi = heading.
    const double alpha_deg = m.Number("angle_of_attack_deg");
    s.euler_deg = {0, s.flight_path_angle_deg + alpha_deg, s.heading_deg};
  }
  return s;
}

Integrator Loader::ParseIntegrator(const MapView& root) const {
  Integrator in;
  const std::optional<MapView> m = root.OptionalMap(
      "integrator", {"relative_tolerance", "absolute_tolerance", "output_interval_s", "max_time_s",
                     "max_step_s", "restart_step_s", "ground_altitude_m"});
  if (!m) return in;
  // Below ~100 ulp IDA cannot meet the tolerance (its steps collapse); above a few per cent the
  // error control no longer means anything.
  const Range tolerance = Range::Closed(kMinTolerance, kMaxTolerance);
  in.relative_tolerance = m->NumberOr("relative_tolerance", in.relative_tolerance, tolerance);
  in.absolute_tolerance = m->NumberOr("absolute_tolerance", in.absolute_tolerance, tolerance);
  in.output_interval_s = m->NumberOr("output_interval_s", in.output_interval_s, Range::Positive());
  in.max_time_s = m->NumberOr("max_time_s", in.max_time_s, Range::Positive());
  in.max_step_s = m->NumberOr("max_step_s", in.max_step_s, Range::NonNegative());
  in.restart_step_s = m->NumberOr("restart_step_s", in.restart_step_s, Range::NonNegative());
  in.ground_altitude_m = m->NumberOr("ground_altitude_m", in.ground_altitude_m, Range::Any());
  // A bounded run: at most kMaxOutputSamples samples and as many steps of max_step_s.
  const double samples = in.max_time_s / in.output_interval_s;
  if (!(samples <= kMaxOutputSamples)) {
    const Field& f =
        m->Has("output_interval_s") ? *m->Find("output_interval_s") : *m->Find("max_time_s");
    Fail(f, "max_time_s / output_interval_s = " + FormatNumber(in.max_time_s) + " / " +
                FormatNumber(in.output_interval_s) + " = " + FormatNumber(samples) +
                " output samples; at most " + FormatNumber(kMaxOutputSamples) +
                " are allowed (give a larger output_interval_s or a smaller max_time_s)");
  }
  if (in.max_step_s > 0 && !(in.max_time_s / in.max_step_s <= kMaxOutputSamples)) {
    Fail(*m->Find("max_step_s"),
         "must be 0 (no limit) or at least max_time_s / " + FormatNumber(kMaxOutputSamples) +
             " = " + FormatNumber(in.max_time_s / kMaxOutputSamples) +
             " s (a run of at most that many steps), got " + FormatNumber(in.max_step_s));
  }
  // A first step longer than a sample interval (or than the largest step) is no first step.
  const bool step_bound = in.max_step_s > 0 && in.max_step_s < in.output_interval_s;
  const double restart_limit_s = step_bound ? in.max_step_s : in.output_interval_s;
  if (in.restart_step_s > restart_limit_s) {
    Fail(*m->Find("restart_step_s"), std::string("must be 0 (IDA's own estimate) or at most ") +
                                         (step_bound ? "max_step_s" : "output_interval_s") + " = " +
                                         FormatNumber(restart_limit_s) + " s, got " +
                                         FormatNumber(in.restart_step_s));
  }
  return in;
}

}  // namespace

Mission LoadMissionFromString(const std::string& yaml_text, const std::string& origin,
                              const std::string& base_dir, const FileAccess& access) {
  // Two faults yaml-cpp reports only vaguely (or not at all), found before it parses.
  if (const TextFault nul = FindNulByte(yaml_text); nul.line > 0) {
    throw InputError(FormatInputError(
        origin, nul.line, "",
        "a NUL byte at column " + std::to_string(nul.column) +
            ": a mission file is YAML text (UTF-8); is this a binary or a corrupted file?"));
  }
  if (const TextFault tab = FindIndentationTab(yaml_text); tab.line > 0) {
    throw InputError(FormatInputError(
        origin, tab.line, "",
        "a tab character in the indentation (column " + std::to_string(tab.column) +
            "): YAML indents with spaces only; replace the tab by spaces"));
  }
  const auto syntax_error = [&](const YAML::Mark& mark, const std::string& what) {
    const int line = mark.is_null() ? 0 : mark.line + 1;
    const std::string column =
        mark.is_null() ? "" : " (column " + std::to_string(mark.column + 1) + ")";
    return InputError(FormatInputError(
        origin, line, "", "YAML syntax error: " + what + column + TabHint(yaml_text, line)));
  };
  YAML::Node root;
  try {
    // The documents are counted first, without yaml-cpp's LoadAll (see DocumentCounter).
    std::istringstream stream(yaml_text);
    YAML::Parser parser(stream);
    DocumentCounter counter;
    int documents = 0;
    YAML::Mark second_root;
    while (parser.HandleNextDocument(counter)) {
      if (documents > 0 && counter.start.pos == counter.previous_start.pos) {
        const std::size_t at = static_cast<std::size_t>(std::max(0, counter.start.pos));
        throw syntax_error(counter.start, "unexpected " + Quote(Excerpt(yaml_text.substr(at, 1))) +
                                              ": no value starts with it");
      }
      if (++documents == 2) second_root = counter.root;
    }
    if (documents == 0) {
      throw InputError(FormatInputError(origin, 0, "", "the mission file is empty"));
    }
    if (documents > 1) {
      throw InputError(FormatInputError(
          origin, second_root.is_null() ? 0 : second_root.line + 1, "",
          "a mission file holds one YAML document, found " + std::to_string(documents)));
    }
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw syntax_error(e.mark, e.msg);
  }
  return LoadMissionFromNode(root, yaml_text, origin, base_dir, access);
}

Mission LoadMissionFromNode(const YAML::Node& root, const std::string& identity,
                            const std::string& origin, const std::string& base_dir,
                            const FileAccess& access) {
  try {
    const Loader loader(origin, base_dir, access);
    Mission mission = loader.Load(root);
    mission.fingerprint =
        Fingerprint().AddPart(identity).AddPart(loader.tables_fingerprint().Text()).Text();
    return mission;
  } catch (const YAML::Exception& e) {  // not expected: every read above is non-throwing
    throw InputError(FormatInputError(origin, e.mark.is_null() ? 0 : e.mark.line + 1, "",
                                      std::string("unexpected YAML error: ") + e.what()));
  }
}

std::string ResolveAllowedPath(const std::string& path, const std::string& base_dir,
                               const FileAccess& access) {
  const fs::path given(path);
  fs::path resolved = (given.is_absolute() || base_dir.empty() ? given : fs::path(base_dir) / given)
                          .lexically_normal();
  if (access.allowed_folders.empty()) return resolved.string();
  std::error_code ec;
  resolved = fs::absolute(resolved, ec).lexically_normal();
  bool inside = false;
  for (const std::string& folder : access.allowed_folders) {
    const fs::path lexical = fs::absolute(folder, ec).lexically_normal();
    inside = inside || IsUnder(resolved, lexical);
  }
  if (inside) {
    // Symbolic links inside the folders must not lead out of them (Loader::CheckAccess).
    const fs::path canonical = fs::weakly_canonical(resolved, ec);
    inside = false;
    for (const std::string& folder : access.allowed_folders) {
      std::error_code folder_ec;
      const fs::path lexical = fs::absolute(folder, folder_ec).lexically_normal();
      const fs::path canonical_folder = fs::weakly_canonical(lexical, folder_ec);
      inside = inside || (!ec && IsUnder(canonical, folder_ec ? lexical : canonical_folder));
    }
  }
  if (inside) return resolved.string();
  // One message whatever lies at that path: nothing about the file is told.
  std::string allowed;
  for (const std::string& folder : access.allowed_folders) {
    allowed += (allowed.empty() ? "" : ", ") + folder;
  }
  throw InputError("'" + path.substr(0, 200) +
                   "' is outside the folders this server reads missions from; allowed: files "
                   "under " +
                   allowed);
}

Mission LoadMission(const std::string& path) {
  const std::string text = ReadRegularTextFile(path, kMaxMissionFileBytes, "mission file");
  return LoadMissionFromString(text, path, fs::path(path).parent_path().string());
}

}  // namespace parasim::mission
