#include "campaign/campaign.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "campaign/random.h"
#include "common/error.h"
#include "common/text_file.h"
#include "mission/table_io.h"

namespace parasim::campaign {
namespace {

constexpr std::size_t kMaxCampaignFileBytes = std::size_t{1} << 20;
constexpr int kMaxRuns = 10'000'000;

int LineOf(const YAML::Node& node) { return node.Mark().is_null() ? 0 : node.Mark().line + 1; }

[[noreturn]] void Fail(const std::string& file, int line, const std::string& field,
                       const std::string& what) {
  throw InputError(FormatInputError(file, line, field, what));
}
[[noreturn]] void Fail(const std::string& file, const YAML::Node& node, const std::string& field,
                       const std::string& what) {
  Fail(file, LineOf(node), field, what);
}

std::string Key(const std::string& file, const YAML::Node& key, const std::string& parent) {
  if (key.IsScalar()) return key.Scalar();
  Fail(file, key, parent, "keys must be names");
}

double Number(const std::string& file, const YAML::Node& node, const std::string& field) {
  double value = 0;
  try {
    if (!node.IsScalar()) Fail(file, node, field, "expected a number");
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    Fail(file, node, field, "expected a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(value)) Fail(file, node, field, "must be finite");
  return value;
}

std::string Text(const std::string& file, const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) Fail(file, node, field, "expected a string");
  return node.Scalar();
}

// The keys of a map, each checked against the allowed ones.
void CheckKeys(const std::string& file, const YAML::Node& map, const std::string& field,
               const std::vector<std::string>& allowed) {
  if (!map.IsMap()) Fail(file, map, field, "expected a map");
  for (const auto& kv : map) {
    const std::string k = Key(file, kv.first, field);
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      Fail(file, kv.first, field.empty() ? k : field + "." + k, "unknown key; allowed: " + list);
    }
  }
}

Target TargetOf(const std::string& path) {
  if (path == "wind.scale") return Target::kWindScale;
  if (path == "wind.rotation_deg") return Target::kWindRotation;
  if (path == "wind.profile") return Target::kWindProfile;
  return Target::kField;
}

// A path of the campaign file, relative to its folder; inside access's folders if restricted.
std::string ResolveFile(const std::string& file, const YAML::Node& node, const std::string& field,
                        const std::string& text, const std::string& base_dir,
                        const mission::FileAccess& access) {
  if (access.allowed_folders.empty()) {
    const std::filesystem::path p(text);
    return p.is_absolute() ? p.string() : (std::filesystem::path(base_dir) / p).string();
  }
  try {
    return mission::ResolveAllowedPath(text, base_dir, access);
  } catch (const InputError& e) {
    Fail(file, node, field, e.what());
  }
}

Dispersion ParseDispersion(const std::string& file, const YAML::Node& node,
                           const std::string& field, const std::string& base_dir,
                           const mission::FileAccess& access) {
  static const std::vector<std::string> kKinds = {"normal", "uniform", "triangular", "choice",
                                                  "seed"};
  CheckKeys(file, node, field, {"path", "normal", "uniform", "triangular", "choice", "seed"});
  Dispersion d;
  d.line = LineOf(node);
  if (!node["path"]) Fail(file, node, field + ".path", "missing (the mission field to disperse)");
  d.path = Text(file, node["path"], field + ".path");
  d.target = TargetOf(d.path);
  if (d.target == Target::kField && d.path.rfind("wind.", 0) == 0) {
    Fail(file, node["path"], field + ".path",
         "'" + d.path +
             "': the wind profile is dispersed as wind.scale, wind.rotation_deg or wind.profile "
             "(its rows as environment.wind[i]....)");
  }
  int kinds = 0;
  for (std::size_t k = 0; k < kKinds.size(); ++k) {
    const YAML::Node spec = node[kKinds[k]];
    if (!spec) continue;
    ++kinds;
    const std::string f = field + "." + kKinds[k];
    d.kind = static_cast<DistributionKind>(k);
    switch (d.kind) {
      case DistributionKind::kNormal:
        CheckKeys(file, spec, f, {"sigma", "truncate_sigma", "relative"});
        if (!spec["sigma"]) Fail(file, spec, f + ".sigma", "missing");
        d.sigma = Number(file, spec["sigma"], f + ".sigma");
        if (!(d.sigma >= 0)) Fail(file, spec["sigma"], f + ".sigma", "must be >= 0");
        if (spec["truncate_sigma"]) {
          d.truncate_sigma = Number(file, spec["truncate_sigma"], f + ".truncate_sigma");
          if (!(d.truncate_sigma >= 0.5)) {
            Fail(file, spec["truncate_sigma"], f + ".truncate_sigma",
                 "must be >= 0.5 (0.5 to 6: how many sigma a draw may lie from the nominal)");
          }
        }
        break;
      case DistributionKind::kUniform:
      case DistributionKind::kTriangular: {
        const bool tri = d.kind == DistributionKind::kTriangular;
        if (tri) {
          CheckKeys(file, spec, f, {"min", "mode", "max", "relative"});
        } else {
          CheckKeys(file, spec, f, {"min", "max", "relative"});
        }
        for (const char* bound : {"min", "max"}) {
          if (!spec[bound]) Fail(file, spec, f + "." + bound, "missing");
        }
        d.min = Number(file, spec["min"], f + ".min");
        d.max = Number(file, spec["max"], f + ".max");
        d.mode = tri && spec["mode"] ? Number(file, spec["mode"], f + ".mode") : 0.0;
        if (!(d.min < d.max)) Fail(file, spec, f, "needs min < max");
        if (tri && !(d.mode >= d.min && d.mode <= d.max)) {
          Fail(file, spec["mode"] ? spec["mode"] : spec, f + ".mode", "must lie in [min, max]");
        }
        break;
      }
      case DistributionKind::kSeed:
        if (!spec.IsMap() || spec.size() != 0) Fail(file, spec, f, "expected {} (no settings)");
        break;
      case DistributionKind::kChoice: {
        CheckKeys(file, spec, f, {"values", "names", "files", "weights"});
        // One list of what may be picked: numbers, names (a text field) or wind profile files.
        const char* list = d.target == Target::kWindProfile ? "files"
                           : spec["names"]                  ? "names"
                                                            : "values";
        for (const char* other : {"values", "names", "files"}) {
          if (std::string(other) != list && spec[other]) {
            Fail(file, spec[other], f + "." + other,
                 d.target == Target::kWindProfile
                     ? std::string("wind.profile picks one of its files: give files only")
                 : std::string(other) == "files"
                     ? "only wind.profile picks files"
                     : "give values (numbers) or names (text), not both");
          }
        }
        const YAML::Node values = spec[list];
        if (!values || !values.IsSequence() || values.size() == 0) {
          Fail(file, values ? values : spec, f + "." + list,
               std::string("expected a non-empty list of ") +
                   (std::string(list) == "files"   ? "wind profile files (CSV)"
                    : std::string(list) == "names" ? "names"
                                                   : "numbers"));
        }
        for (std::size_t i = 0; i < values.size(); ++i) {
          const std::string fi = f + "." + list + "[" + std::to_string(i) + "]";
          if (std::string(list) == "values") {
            d.choices.push_back(Number(file, values[i], fi));
          } else if (std::string(list) == "names") {
            d.names.push_back(Text(file, values[i], fi));
          } else {
            d.files.push_back(
                ResolveFile(file, values[i], fi, Text(file, values[i], fi), base_dir, access));
            try {
              d.profiles.push_back(mission::LoadWindProfileCsv(d.files.back()));
            } catch (const InputError& e) {
              Fail(file, values[i], fi, e.what());
            }
          }
        }
        if (const YAML::Node weights = spec["weights"]) {
          if (!weights.IsSequence() || weights.size() != values.size()) {
            Fail(file, weights, f + ".weights", "expected one weight per value");
          }
          for (std::size_t i = 0; i < weights.size(); ++i) {
            const double w = Number(file, weights[i], f + ".weights[" + std::to_string(i) + "]");
            if (!(w > 0)) Fail(file, weights[i], f + ".weights", "weights must be > 0");
            d.weights.push_back(w);
          }
        }
        break;
      }
    }
    if (d.kind != DistributionKind::kChoice && d.kind != DistributionKind::kSeed &&
        spec["relative"]) {
      const YAML::Node r = spec["relative"];
      try {
        d.relative = r.as<bool>();
      } catch (const YAML::Exception&) {
        Fail(file, r, f + ".relative", "expected true or false");
      }
    }
  }
  if (kinds != 1) {
    Fail(file, node, field,
         "give exactly one distribution: normal, uniform, triangular, choice or seed (found " +
             std::to_string(kinds) + ")");
  }
  if (d.target == Target::kWindProfile && d.kind != DistributionKind::kChoice) {
    Fail(file, node, field, "wind.profile picks a file: choice: {files: [a.csv, b.csv, ...]}");
  }
  if (d.target != Target::kField && d.kind == DistributionKind::kSeed) {
    Fail(file, node, field, "'" + d.path + "' is not a seed");
  }
  if (d.target == Target::kWindRotation && d.relative) {
    Fail(file, node, field,
         "wind.rotation_deg: relative to a nominal of 0 deg is always 0; give degrees");
  }
  return d;
}

// The index of a list element a path level names: `[i]`, or the element whose name is `level`.
YAML::Node Child(const YAML::Node& node, const std::string& level) {
  if (node.IsMap()) return node[level];
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      const YAML::Node element = node[i];
      if (element.IsMap() && element["name"] && element["name"].IsScalar() &&
          element["name"].Scalar() == level) {
        return element;
      }
    }
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

}  // namespace

Campaign ParseCampaign(const std::string& text, const std::string& origin,
                       const std::string& base_dir, const mission::FileAccess& access) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    Fail(origin, e.mark.line + 1, "", e.msg);
  }
  if (!root.IsMap()) Fail(origin, root, "", "expected a map with mission, runs, seed, dispersions");
  CheckKeys(origin, root, "", {"mission", "runs", "seed", "model", "dispersions", "correlations"});
  Campaign c;
  c.file = origin;
  if (!root["mission"]) Fail(origin, root, "mission", "missing (the base mission file)");
  c.mission_path = ResolveFile(origin, root["mission"], "mission",
                               Text(origin, root["mission"], "mission"), base_dir, access);
  if (!root["runs"]) Fail(origin, root, "runs", "missing (the number of runs)");
  const double runs = Number(origin, root["runs"], "runs");
  if (!(runs >= 1 && runs <= kMaxRuns) || runs != std::floor(runs)) {
    Fail(origin, root["runs"], "runs", "must be an integer from 1 to " + std::to_string(kMaxRuns));
  }
  c.runs = static_cast<int>(runs);
  if (!root["seed"]) Fail(origin, root, "seed", "missing (the master seed, an integer)");
  try {
    c.seed = root["seed"].as<std::uint64_t>();
  } catch (const YAML::Exception&) {
    Fail(origin, root["seed"], "seed", "must be an integer from 0 to 18446744073709551615");
  }
  if (root["model"]) {
    c.model = Text(origin, root["model"], "model");
    if (c.model != "sm1" && c.model != "sm2") {
      Fail(origin, root["model"], "model", "unknown model '" + c.model + "'; allowed: sm1, sm2");
    }
  }
  const YAML::Node dispersions = root["dispersions"];
  if (!dispersions || !dispersions.IsSequence() || dispersions.size() == 0) {
    Fail(origin, dispersions ? dispersions : root, "dispersions", "expected a non-empty list");
  }
  std::map<std::string, std::size_t> by_path;
  for (std::size_t i = 0; i < dispersions.size(); ++i) {
    Dispersion d = ParseDispersion(origin, dispersions[i], "dispersions[" + std::to_string(i) + "]",
                                   base_dir, access);
    if (!by_path.emplace(d.path, i).second) {
      Fail(origin, dispersions[i], "dispersions[" + std::to_string(i) + "].path",
           "'" + d.path + "' is dispersed twice");
    }
    c.dispersions.push_back(std::move(d));
  }
  if (const YAML::Node correlations = root["correlations"]) {
    if (!correlations.IsSequence()) Fail(origin, correlations, "correlations", "expected a list");
    std::map<std::string, int> used;
    for (std::size_t i = 0; i < correlations.size(); ++i) {
      const std::string f = "correlations[" + std::to_string(i) + "]";
      const YAML::Node n = correlations[i];
      CheckKeys(origin, n, f, {"between", "rho"});
      const YAML::Node between = n["between"];
      if (!between || !between.IsSequence() || between.size() != 2) {
        Fail(origin, between ? between : n, f + ".between", "expected two dispersed paths");
      }
      Correlation corr;
      corr.first = Text(origin, between[0], f + ".between[0]");
      corr.second = Text(origin, between[1], f + ".between[1]");
      if (!n["rho"]) Fail(origin, n, f + ".rho", "missing");
      corr.rho = Number(origin, n["rho"], f + ".rho");
      if (!(corr.rho > -1 && corr.rho < 1))
        Fail(origin, n["rho"], f + ".rho", "must lie in (-1, 1)");
      for (const std::string* p : {&corr.first, &corr.second}) {
        const auto it = by_path.find(*p);
        if (it == by_path.end()) {
          Fail(origin, between, f + ".between", "'" + *p + "' is not among the dispersions");
        }
        const Dispersion& d = c.dispersions[it->second];
        if (d.kind != DistributionKind::kNormal || d.truncate_sigma > 0) {
          Fail(origin, between, f + ".between",
               "'" + *p + "': only untruncated normal dispersions can be correlated");
        }
        if (++used[*p] > 1) {
          Fail(origin, between, f + ".between", "'" + *p + "' is in more than one correlation");
        }
      }
      if (corr.first == corr.second) Fail(origin, between, f + ".between", "two different paths");
      c.correlations.push_back(corr);
    }
  }
  return c;
}

Campaign LoadCampaign(const std::string& path) {
  const std::string text = ReadRegularTextFile(path, kMaxCampaignFileBytes, "campaign file");
  return ParseCampaign(text, path, std::filesystem::path(path).parent_path().string());
}

std::vector<double> SampleRun(const Campaign& campaign, std::uint64_t index) {
  RandomStream random(RunSeed(campaign.seed, index));
  std::vector<double> out(campaign.dispersions.size(), 0.0);
  for (std::size_t i = 0; i < campaign.dispersions.size(); ++i) {
    const Dispersion& d = campaign.dispersions[i];
    switch (d.kind) {
      case DistributionKind::kNormal: {
        double z = random.Normal();
        // Truncated by redrawing: the tail mass beyond 0.5 sigma is 62 %, so at most a few
        // draws on average.
        while (d.truncate_sigma > 0 && std::abs(z) > d.truncate_sigma) z = random.Normal();
        out[i] = z;  // standard; scaled by sigma after the correlations
        break;
      }
      case DistributionKind::kUniform:
        out[i] = d.min + (d.max - d.min) * random.Uniform();
        break;
      case DistributionKind::kTriangular: {
        // Inverse CDF of the triangular distribution on [a, b] with mode c.
        const double u = random.Uniform(), a = d.min, b = d.max, m = d.mode;
        const double split = (m - a) / (b - a);
        out[i] = u < split ? a + std::sqrt(u * (b - a) * (m - a))
                           : b - std::sqrt((1 - u) * (b - a) * (b - m));
        break;
      }
      case DistributionKind::kSeed:
        out[i] = static_cast<double>(random.Next() >> 33);  // 31 bits: any int seed field
        break;
      case DistributionKind::kChoice: {
        const std::size_t n = std::max({d.choices.size(), d.names.size(), d.files.size()});
        double total = 0;
        for (std::size_t k = 0; k < n; ++k) total += d.weights.empty() ? 1.0 : d.weights[k];
        double u = random.Uniform() * total;
        std::size_t pick = n - 1;
        for (std::size_t k = 0; k < n; ++k) {
          u -= d.weights.empty() ? 1.0 : d.weights[k];
          if (u < 0) {
            pick = k;
            break;
          }
        }
        out[i] = d.choices.empty() ? static_cast<double>(pick) : d.choices[pick];
        break;
      }
    }
  }
  // Correlated pairs of standard normals: z2 <- rho z1 + sqrt(1 - rho^2) z2.
  for (const Correlation& corr : campaign.correlations) {
    std::size_t a = 0, b = 0;
    for (std::size_t i = 0; i < campaign.dispersions.size(); ++i) {
      if (campaign.dispersions[i].path == corr.first) a = i;
      if (campaign.dispersions[i].path == corr.second) b = i;
    }
    out[b] = corr.rho * out[a] + std::sqrt(1 - corr.rho * corr.rho) * out[b];
  }
  for (std::size_t i = 0; i < campaign.dispersions.size(); ++i) {
    if (campaign.dispersions[i].kind == DistributionKind::kNormal) {
      out[i] *= campaign.dispersions[i].sigma;
    }
  }
  return out;
}

namespace {

// The scalar a path names (FindNumber's walk, without the check that it is a number).
YAML::Node FindScalar(YAML::Node mission, const std::string& path, const std::string& file,
                      int line) {
  YAML::Node node = mission;
  std::string walked;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    std::string level =
        path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    start = dot == std::string::npos ? path.size() + 1 : dot + 1;
    // `key[i]` or `key[i][j]`: the key, then the indices.
    std::vector<std::size_t> indices;
    const std::size_t bracket = level.find('[');
    if (bracket != std::string::npos) {
      std::string rest = level.substr(bracket);
      level = level.substr(0, bracket);
      while (!rest.empty()) {
        const std::size_t close = rest.find(']');
        if (rest[0] != '[' || close == std::string::npos || close == 1) {
          Fail(file, line, "path", "'" + path + "': expected [index] after '" + level + "'");
        }
        const std::string digits = rest.substr(1, close - 1);
        if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 6) {
          Fail(file, line, "path", "'" + path + "': index '" + digits + "' is not a number");
        }
        indices.push_back(static_cast<std::size_t>(std::stoul(digits)));
        rest = rest.substr(close + 1);
      }
    }
    if (level.empty()) Fail(file, line, "path", "'" + path + "': an empty level");
    YAML::Node next = Child(node, level);
    walked += (walked.empty() ? "" : ".") + level;
    if (!next.IsDefined()) {
      Fail(file, line, "path",
           "'" + path + "': the mission has no '" + walked + "'" +
               (node.IsSequence() ? " (a list: give an index [i] or an element's name)" : ""));
    }
    for (std::size_t index : indices) {
      if (!next.IsSequence() || index >= next.size()) {
        Fail(file, line, "path",
             "'" + path + "': '" + walked + "' has no element [" + std::to_string(index) + "]" +
                 (next.IsSequence() ? " (it has " + std::to_string(next.size()) + ")" : ""));
      }
      next.reset(next[index]);  // rebinds: `=` would overwrite the node it refers to
      walked += "[" + std::to_string(index) + "]";
    }
    node.reset(next);  // rebinds (yaml-cpp's `=` assigns through the reference)
  }
  if (!node.IsScalar()) {
    Fail(file, line, "path", "'" + path + "' is not a number in the mission (a map or a list)");
  }
  return node;
}

// The steady wind's rows of a mission document, created empty if absent.
YAML::Node WindRows(YAML::Node doc) {
  YAML::Node environment = doc["environment"];
  if (!environment.IsMap()) {
    doc["environment"] = YAML::Node(YAML::NodeType::Map);
    environment.reset(doc["environment"]);
  }
  return environment["wind"];
}

bool HasWind(const YAML::Node& mission) {
  if (!mission.IsMap()) return false;
  const YAML::Node environment = mission["environment"];
  if (!environment.IsDefined() || !environment.IsMap()) return false;
  const YAML::Node wind = environment["wind"];
  return wind.IsDefined() && wind.IsSequence() && wind.size() > 0;
}

// One row's component, 0 if the row leaves it out (the mission loader's default).
double Component(const YAML::Node& row, const char* key, const std::string& file, int line) {
  const YAML::Node v = row[key];
  if (!v) return 0.0;
  try {
    return v.as<double>();
  } catch (const YAML::Exception&) {
    Fail(file, line, "path", std::string("environment.wind: ") + key + " is not a number");
  }
}

// Sets a number as a plain scalar, as a mission file writes it: the mission loader takes only
// plain scalars for numbers (a quoted "2716" is text), and yaml-cpp tags an assigned one "".
void SetPlain(YAML::Node node, double value) {
  node = value;
  node.SetTag("?");
}

// sin and cos of an angle in degrees, exact at multiples of 90 deg (a quarter turn of a profile
// swaps its components exactly): the angle is reduced to [-45, 45] deg and the quadrant applied.
void SinCosDeg(double angle_deg, double* s, double* c) {
  const double r = std::fmod(angle_deg, 360.0);
  const double quarter = std::nearbyint(r / 90.0);
  const double x = (r - 90.0 * quarter) * M_PI / 180.0;
  const double sx = std::sin(x), cx = std::cos(x);
  switch (((static_cast<int>(quarter) % 4) + 4) % 4) {
    case 0:
      *s = sx, *c = cx;
      break;
    case 1:
      *s = cx, *c = -sx;
      break;
    case 2:
      *s = -sx, *c = -cx;
      break;
    default:
      *s = -cx, *c = sx;
      break;
  }
}

}  // namespace

YAML::Node FindNumber(YAML::Node mission, const std::string& path, const std::string& file,
                      int line) {
  YAML::Node node = FindScalar(mission, path, file, line);
  try {
    (void)node.as<double>();
  } catch (const YAML::Exception&) {
    Fail(file, line, "path",
         "'" + path + "' is not a number in the mission: '" + node.Scalar() + "'");
  }
  return node;
}

void CheckAgainstMission(const Campaign& campaign, const YAML::Node& mission) {
  bool profiles = false;
  for (const Dispersion& d : campaign.dispersions) profiles |= d.target == Target::kWindProfile;
  for (const Dispersion& d : campaign.dispersions) {
    switch (d.target) {
      case Target::kField:
        if (d.names.empty()) {
          FindNumber(mission, d.path, campaign.file, d.line);
        } else {
          const YAML::Node node = FindScalar(mission, d.path, campaign.file, d.line);
          bool number = true;
          try {
            (void)node.as<double>();
          } catch (const YAML::Exception&) {
            number = false;
          }
          if (number) {
            Fail(campaign.file, d.line, "path",
                 "'" + d.path + "' is a number in the mission (" + node.Scalar() +
                     "): pick numbers with choice: {values: [...]}");
          }
        }
        break;
      case Target::kWindScale:
      case Target::kWindRotation:
        if (!profiles && !HasWind(mission)) {
          Fail(campaign.file, d.line, "path",
               "'" + d.path +
                   "': the mission is calm (no environment.wind rows) and no wind.profile is "
                   "picked: there is no wind to scale or turn");
        }
        break;
      case Target::kWindProfile:
        break;
    }
  }
}

YAML::Node ApplyRun(const Campaign& campaign, const YAML::Node& mission,
                    const std::vector<double>& offsets, std::vector<double>* values) {
  YAML::Node doc = YAML::Clone(mission);
  values->assign(campaign.dispersions.size(), 0.0);
  // The profile picked comes first: the scale and the rotation apply to it.
  for (std::size_t i = 0; i < campaign.dispersions.size(); ++i) {
    const Dispersion& d = campaign.dispersions[i];
    if (d.target != Target::kWindProfile) continue;
    const std::size_t pick = static_cast<std::size_t>(offsets[i]);
    YAML::Node rows(YAML::NodeType::Sequence);
    for (const physics::WindSample& w : d.profiles.at(pick)) {
      YAML::Node row(YAML::NodeType::Map);
      SetPlain(row["altitude_m"], w.altitude_m);
      SetPlain(row["north_m_s"], w.north_m_s);
      SetPlain(row["east_m_s"], w.east_m_s);
      rows.push_back(row);
    }
    WindRows(doc) = rows;
    (*values)[i] = offsets[i];
  }
  for (std::size_t i = 0; i < campaign.dispersions.size(); ++i) {
    const Dispersion& d = campaign.dispersions[i];
    if (d.target == Target::kWindProfile) continue;
    if (d.target == Target::kWindScale || d.target == Target::kWindRotation) {
      const bool scale = d.target == Target::kWindScale;
      const double nominal = scale ? 1.0 : 0.0;
      const double value = d.kind == DistributionKind::kChoice ? offsets[i]
                           : d.relative                        ? nominal * (1 + offsets[i])
                                                               : nominal + offsets[i];
      if (scale && !(value >= 0)) {
        Fail(campaign.file, d.line, "path",
             "wind.scale = " + std::to_string(value) +
                 ": a negative scale reverses the wind (turn it with wind.rotation_deg); narrow "
                 "or truncate the dispersion");
      }
      // Turned from north towards east by theta: (n, e) -> (n cos - e sin, n sin + e cos).
      double c = value, sn = 0.0;
      if (!scale) SinCosDeg(value, &sn, &c);
      YAML::Node rows = WindRows(doc);
      for (std::size_t k = 0; k < rows.size(); ++k) {
        YAML::Node row = rows[k];
        const double n = Component(row, "north_m_s", campaign.file, d.line);
        const double e = Component(row, "east_m_s", campaign.file, d.line);
        SetPlain(row["north_m_s"], c * n - sn * e);
        SetPlain(row["east_m_s"], sn * n + c * e);
      }
      (*values)[i] = value;
      continue;
    }
    if (!d.names.empty()) {
      YAML::Node node = FindScalar(doc, d.path, campaign.file, d.line);
      node = d.names.at(static_cast<std::size_t>(offsets[i]));
      node.SetTag("?");
      (*values)[i] = offsets[i];
      continue;
    }
    YAML::Node node = FindNumber(doc, d.path, campaign.file, d.line);
    const double nominal = node.as<double>();
    double value = offsets[i];
    if (d.kind != DistributionKind::kChoice && d.kind != DistributionKind::kSeed) {
      value = d.relative ? nominal * (1 + offsets[i]) : nominal + offsets[i];
    }
    // A reefing fraction's change comes out of the parachute's last stage (sum stays 1).
    const std::string suffix = "].fraction";
    const std::size_t stages_at = d.path.rfind(".stages[");
    if (stages_at != std::string::npos && d.path.size() > suffix.size() &&
        d.path.compare(d.path.size() - suffix.size(), suffix.size(), suffix) == 0) {
      const std::string list_path = d.path.substr(0, stages_at) + ".stages";
      const auto stage = [&](std::size_t k) {
        return list_path + "[" + std::to_string(k) + "].fraction";
      };
      std::size_t count = 0;
      while (true) {
        try {
          FindNumber(doc, stage(count), campaign.file, d.line);
        } catch (const InputError&) {
          break;
        }
        ++count;
      }
      if (stage(count - 1) == d.path) {
        Fail(
            campaign.file, d.line, "path",
            "'" + d.path + "' is the last stage, which takes 1 minus the others: disperse another");
      }
      YAML::Node last = FindNumber(doc, stage(count - 1), campaign.file, d.line);
      const double rest = last.as<double>() - (value - nominal);
      if (!(rest > 0)) {
        Fail(campaign.file, d.line, "path",
             "'" + d.path + "' = " + std::to_string(value) + " leaves the last stage " +
                 std::to_string(rest) + " (it must stay > 0): narrow the dispersion");
      }
      SetPlain(last, rest);
    }
    SetPlain(node, value);
    (*values)[i] = value;
  }
  return doc;
}

}  // namespace parasim::campaign
