#include "gateway/dictionary.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace parasim::gateway {
namespace {

std::string Trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

// Splits "code // comment" into its two parts; `column` is where "//" starts (npos if none).
void SplitComment(std::string_view line, std::string* code, std::string* comment,
                  std::size_t* column) {
  *column = line.find("//");
  if (*column == std::string_view::npos) {
    *code = Trim(line);
    comment->clear();
    return;
  }
  *code = Trim(line.substr(0, *column));
  *comment = Trim(line.substr(*column + 2));
}

Status LineError(int line, const std::string& what) {
  return InvalidArgumentError("idl line " + std::to_string(line) + ": " + what);
}

std::string Humanize(std::string_view key) {
  // "drogue.riser_force_N" -> "drogue riser force"; "altitude_m" -> "Altitude".
  std::string unit = UnitOfField(key);
  std::string base(key);
  if (!unit.empty()) {
    static const std::pair<const char*, const char*> kSuffixes[] = {
        {"_deg_s", "deg/s"}, {"_m_s", "m/s"}, {"_m2", "m²"}, {"_ns", "ns"}, {"_hz", "Hz"},
        {"_deg", "deg"},     {"_m", "m"},     {"_s", "s"},   {"_N", "N"},   {"_g", "g"}};
    for (const auto& [suffix, u] : kSuffixes) {
      const std::string s(suffix);
      if (base.size() > s.size() && base.compare(base.size() - s.size(), s.size(), s) == 0) {
        base.resize(base.size() - s.size());
        break;
      }
    }
  }
  std::replace(base.begin(), base.end(), '_', ' ');
  std::replace(base.begin(), base.end(), '.', ' ');
  if (key.find('.') == std::string_view::npos && !base.empty()) {
    base[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(base[0])));
  }
  return base;
}

std::string WireType(const std::string& idl_type, const IdlModule& idl) {
  if (idl_type == "double") return "float64";
  if (idl_type == "float") return "float32";
  if (idl_type == "short" || idl_type == "int16") return "int16";
  if (idl_type == "uint16" || idl_type == "unsigned short") return "uint16";
  if (idl_type == "uint32" || idl_type == "unsigned long") return "uint32";
  if (idl_type == "int32" || idl_type == "long") return "int32";
  if (idl_type == "uint64" || idl_type == "unsigned long long") return "uint64";
  if (idl_type == "int64" || idl_type == "long long") return "int64";
  if (idl_type == "boolean") return "bool";
  if (idl_type.rfind("string", 0) == 0) return "string";
  if (idl.enums.count(idl_type) != 0) return "enum";
  return "";
}

// Ranges that follow from a field's definition, not from a mission.
std::optional<Range> DefinitionRange(std::string_view field) {
  auto r = [](double lo, double hi, const char* basis) {
    return std::optional<Range>(Range{lo, hi, basis});
  };
  if (field == "e0" || field == "e1" || field == "e2" || field == "e3") {
    return r(-1, 1, "definition: a component of a unit quaternion");
  }
  if (field == "roll_deg" || field == "yaw_deg" || field == "canopy_roll_deg" ||
      field == "canopy_yaw_deg") {
    return r(-180, 180, "definition: 3-2-1 Euler angle");
  }
  if (field == "pitch_deg" || field == "canopy_pitch_deg") {
    return r(-90, 90, "definition: 3-2-1 Euler angle");
  }
  if (field == "flight_path_deg") return r(-90, 90, "definition: angle above the horizontal");
  if (field == "canopy_alpha_deg") return r(0, 180, "definition: total angle of attack");
  if (field == "airspeed_m_s" || field == "drag_area_m2" || field == "drag_N" ||
      field == "riser_force_N" || field == "bridle_force_N" || field == "load_factor_g") {
    return Range{0, std::nullopt, "definition: a magnitude"};
  }
  return std::nullopt;
}

Point MakePoint(const IdlField& f, const IdlModule& idl, std::string stream, std::string key) {
  Point p;
  p.key = std::move(key);
  p.name = Humanize(p.key);
  p.stream = std::move(stream);
  p.unit = UnitOfField(f.name);
  p.type = WireType(f.type, idl);
  if (p.type == "enum") p.enumeration = f.type;
  p.description = f.comment;
  p.range = DefinitionRange(f.name);
  return p;
}

const std::vector<IdlField>* StructOf(const IdlModule& idl, const std::string& name) {
  auto it = idl.structs.find(name);
  return it == idl.structs.end() ? nullptr : &it->second;
}

}  // namespace

std::string UnitOfField(std::string_view field) {
  static const std::pair<const char*, const char*> kSuffixes[] = {
      {"_deg_s", "deg/s"}, {"_m_s", "m/s"}, {"_m2", "m²"}, {"_ns", "ns"}, {"_hz", "Hz"},
      {"_deg", "deg"},     {"_m", "m"},     {"_s", "s"},   {"_N", "N"},   {"_g", "g"}};
  for (const auto& [suffix, unit] : kSuffixes) {
    const std::string_view s(suffix);
    if (field.size() > s.size() && field.substr(field.size() - s.size()) == s) return unit;
  }
  return "";
}

StatusOr<IdlModule> ParseIdl(std::string_view text) {
  IdlModule idl;
  enum class In { kNothing, kStruct, kEnum } in = In::kNothing;
  std::string current;
  std::string block_comment;            // a comment line (or lines) before fields
  std::size_t last_comment_column = 0;  // of the previous line's trailing comment
  std::string* last_comment = nullptr;  // to which a continuation line is appended
  std::istringstream lines{std::string(text)};
  std::string raw;
  int line_no = 0;
  while (std::getline(lines, raw)) {
    ++line_no;
    std::string code, comment;
    std::size_t column = 0;
    SplitComment(raw, &code, &comment, &column);
    if (in == In::kNothing) {
      last_comment = nullptr;
      std::istringstream words(code);
      std::string w;
      while (words >> w) {
        if (w == "struct" || w == "enum") {
          std::string name;
          if (!(words >> name)) return LineError(line_no, "a " + w + " without a name");
          current = name;
          in = w == "struct" ? In::kStruct : In::kEnum;
          if (in == In::kStruct)
            idl.structs[current];
          else
            idl.enums[current];
          block_comment.clear();
          break;
        }
      }
      continue;
    }
    if (code.empty()) {
      if (comment.empty()) {
        block_comment.clear();
        last_comment = nullptr;
      } else if (last_comment != nullptr && column == last_comment_column) {
        *last_comment += " " + comment;  // the previous line's comment goes on
      } else {
        block_comment = block_comment.empty() ? comment : block_comment + " " + comment;
        last_comment = nullptr;
      }
      continue;
    }
    if (code.rfind("};", 0) == 0 || code == "}") {
      in = In::kNothing;
      continue;
    }
    if (in == In::kEnum) {
      std::string name = code;
      if (!name.empty() && name.back() == ',') name.pop_back();
      name = Trim(name);
      if (name.empty() || name.find_first_of(" ;{}") != std::string::npos) {
        return LineError(line_no, "expected an enumerator of " + current + ", got '" + code + "'");
      }
      if (name[0] == '_') name.erase(0, 1);  // IDL escaped identifier
      auto& list = idl.enums[current];
      list.push_back(IdlEnumerator{name, comment});
      last_comment = comment.empty() ? nullptr : &list.back().comment;
      last_comment_column = column;
      continue;
    }
    // A struct member: [@key] type name;
    if (code.back() != ';') {
      return LineError(line_no,
                       "expected a member of " + current + " ending in ';', got '" + code + "'");
    }
    std::string decl = Trim(code.substr(0, code.size() - 1));
    IdlField f;
    if (decl.rfind("@key", 0) == 0) {
      f.key = true;
      decl = Trim(decl.substr(4));
    }
    const std::size_t space = decl.find_last_of(" \t");
    if (space == std::string::npos) return LineError(line_no, "expected 'type name;'");
    f.type = Trim(decl.substr(0, space));
    f.name = Trim(decl.substr(space + 1));
    f.comment = comment.empty() ? block_comment : comment;
    auto& fields = idl.structs[current];
    fields.push_back(std::move(f));
    last_comment = comment.empty() ? nullptr : &fields.back().comment;
    last_comment_column = column;
  }
  if (in != In::kNothing) return InvalidArgumentError("idl: " + current + " is not closed");
  return idl;
}

StatusOr<MissionFacts> ReadMissionFacts(const std::string& path) {
  MissionFacts m;
  m.file = std::filesystem::path(path).stem().string();
  try {
    const YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap()) return InvalidArgumentError(path + ": not a mission (not a map)");
    m.name = root["name"] ? root["name"].as<std::string>() : m.file;
    if (const YAML::Node chutes = root["parachutes"]; chutes && chutes.IsSequence()) {
      for (const YAML::Node& c : chutes) {
        if (c["name"]) m.parachutes.push_back(c["name"].as<std::string>());
      }
    }
    if (const YAML::Node init = root["initial_state"]; init && init["altitude_m"]) {
      m.initial_altitude_m = init["altitude_m"].as<double>();
    }
    if (const YAML::Node integ = root["integrator"]; integ && integ["ground_altitude_m"]) {
      m.ground_altitude_m = integ["ground_altitude_m"].as<double>();
    }
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(path + ": " + e.what());
  }
  return m;
}

StatusOr<std::vector<MissionFacts>> ReadMissionsDir(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".yaml") continue;
    // Calibration and campaign files sit next to the missions: a mission has a vehicle.
    try {
      const YAML::Node root = YAML::LoadFile(entry.path().string());
      if (!root.IsMap() || !root["vehicle"]) continue;
    } catch (const YAML::Exception&) {
      continue;
    }
    files.push_back(entry.path().string());
  }
  if (ec) return InvalidArgumentError("missions folder " + dir + ": " + ec.message());
  std::sort(files.begin(), files.end());
  std::vector<MissionFacts> out;
  for (const std::string& f : files) {
    StatusOr<MissionFacts> m = ReadMissionFacts(f);
    if (!m.ok()) return m.status();
    out.push_back(*m);
  }
  return out;
}

const Point* Dictionary::Find(std::string_view key) const {
  for (const Point& p : points) {
    if (p.key == key) return &p;
  }
  return nullptr;
}

StatusOr<Dictionary> BuildDictionary(const IdlModule& idl,
                                     const std::vector<MissionFacts>& missions) {
  const auto* state = StructOf(idl, "State");
  const auto* chute = StructOf(idl, "ParachuteState");
  const auto* event = StructOf(idl, "Event");
  const auto* info = StructOf(idl, "SessionInfo");
  if (state == nullptr || chute == nullptr || event == nullptr || info == nullptr) {
    return InvalidArgumentError(
        "the IDL lacks one of State, ParachuteState, Event, SessionInfo: is it idl/parasim.idl?");
  }
  Dictionary d;
  d.enumerations = idl.enums;
  d.missions = missions;
  for (const IdlField& f : *state) {
    if (f.key || f.type.rfind("sequence", 0) == 0) continue;
    Point p = MakePoint(f, idl, "state", f.name);
    if (f.name == "altitude_m") {
      std::optional<double> lo, hi;
      std::string names;
      for (const MissionFacts& m : missions) {
        if (m.ground_altitude_m)
          lo = lo ? std::min(*lo, *m.ground_altitude_m) : *m.ground_altitude_m;
        if (m.initial_altitude_m) {
          hi = hi ? std::max(*hi, *m.initial_altitude_m) : *m.initial_altitude_m;
        }
        names += (names.empty() ? "" : ", ") + m.name;
      }
      if (lo || hi) p.range = Range{lo, hi, "missions: ground to initial altitude (" + names + ")"};
    }
    d.points.push_back(std::move(p));
  }
  // Parachute points: one set per parachute name, in the order the missions name them.
  std::vector<std::string> names;
  std::map<std::string, std::vector<std::string>> missions_of;
  for (const MissionFacts& m : missions) {
    for (const std::string& c : m.parachutes) {
      if (missions_of[c].empty()) names.push_back(c);
      missions_of[c].push_back(m.name);
    }
  }
  for (const std::string& c : names) {
    for (const IdlField& f : *chute) {
      if (f.name == "name") continue;
      Point p = MakePoint(f, idl, "state", c + "." + f.name);
      p.parachute = c;
      p.missions = missions_of[c];
      d.points.push_back(std::move(p));
    }
  }
  for (const IdlField& f : *event) {
    if (f.key) continue;
    d.points.push_back(MakePoint(f, idl, "events", "events." + f.name));
  }
  for (const IdlField& f : *info) {
    if (f.key) continue;
    d.points.push_back(MakePoint(f, idl, "info", "info." + f.name));
  }
  return d;
}

std::string DictionaryJson(const Dictionary& d, int indent) {
  using nlohmann::ordered_json;
  ordered_json j;
  j["format"] = "parasim-dictionary";
  j["version"] = 1;
  j["source"] = "idl/parasim.idl and the missions below";
  ordered_json missions = ordered_json::array();
  for (const MissionFacts& m : d.missions) {
    ordered_json jm;
    jm["name"] = m.name;
    jm["file"] = m.file;
    jm["parachutes"] = m.parachutes;
    if (m.initial_altitude_m) jm["initial_altitude_m"] = *m.initial_altitude_m;
    if (m.ground_altitude_m) jm["ground_altitude_m"] = *m.ground_altitude_m;
    missions.push_back(jm);
  }
  j["missions"] = missions;
  ordered_json enums = ordered_json::object();
  for (const auto& [name, list] : d.enumerations) {
    ordered_json values = ordered_json::array();
    int value = 0;
    for (const IdlEnumerator& e : list) {
      values.push_back({{"value", value++}, {"name", e.name}, {"description", e.comment}});
    }
    enums[name] = values;
  }
  j["enumerations"] = enums;
  ordered_json points = ordered_json::array();
  for (const Point& p : d.points) {
    ordered_json jp;
    jp["key"] = p.key;
    jp["name"] = p.name;
    jp["stream"] = p.stream;
    jp["type"] = p.type;
    jp["unit"] = p.unit;
    if (!p.enumeration.empty()) jp["enumeration"] = p.enumeration;
    jp["description"] = p.description;
    if (!p.parachute.empty()) {
      jp["parachute"] = p.parachute;
      jp["missions"] = p.missions;
    }
    if (p.range) {
      ordered_json r;
      r["min"] = p.range->min ? ordered_json(*p.range->min) : ordered_json(nullptr);
      r["max"] = p.range->max ? ordered_json(*p.range->max) : ordered_json(nullptr);
      r["basis"] = p.range->basis;
      jp["range"] = r;
    }
    points.push_back(jp);
  }
  j["points"] = points;
  return j.dump(indent);
}

}  // namespace parasim::gateway
