// The telemetry dictionary: every point a parasim server streams, with its name, unit, type,
// limits where they are known and enumerations by name (docs/dictionary.md).
//
// Generated, not written by hand: the fields, their types and descriptions come from the text of
// idl/parasim.idl (embedded at build time, parsed here), the units from the IDL's unit suffixes,
// and what depends on a mission (the parachutes' names, the altitude range) from the mission
// files. Pure C++: no DDS, no network; the gateway serves the result and can export it to a file.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace parasim::gateway {

/// One field of an IDL struct, as written in the IDL.
struct IdlField {
  std::string type;  // "double", "string<64>", "ParachuteStatus", "sequence<ParachuteState, 8>"
  std::string name;
  std::string comment;  // the field's trailing comment (and its continuation lines), trimmed
  bool key = false;     // @key
};

struct IdlEnumerator {
  std::string name;  // as on the wire ("SET" for the escaped "_SET")
  std::string comment;
};

/// What ParseIdl found: structs and enums by name, in the order of the file.
struct IdlModule {
  std::map<std::string, std::vector<IdlField>> structs;
  std::map<std::string, std::vector<IdlEnumerator>> enums;
};

/// Parses the subset of OMG IDL that idl/parasim.idl uses (modules, enums, @final structs,
/// @key, comments). INVALID_ARGUMENT naming the line for anything else inside a struct or enum.
StatusOr<IdlModule> ParseIdl(std::string_view text);

/// The IDL text compiled into the program (idl/parasim.idl of the build's source tree).
std::string_view EmbeddedIdl();

/// A mission as far as the dictionary needs it.
struct MissionFacts {
  std::string name;                     // the mission's `name:` ("ARD")
  std::string file;                     // the mission file's stem ("ard")
  std::vector<std::string> parachutes;  // in the mission's order
  std::optional<double> initial_altitude_m;
  std::optional<double> ground_altitude_m;
};

/// Reads `name`, `parachutes[].name`, `initial_state.altitude_m` and
/// `integrator.ground_altitude_m` of a mission file. INVALID_ARGUMENT naming the file otherwise.
StatusOr<MissionFacts> ReadMissionFacts(const std::string& path);
/// Every `*.yaml` of `dir` that is a mission (has `parachutes` or `vehicle`), sorted by name;
/// files that are not missions (calibrations) are skipped.
StatusOr<std::vector<MissionFacts>> ReadMissionsDir(const std::string& dir);

struct Range {
  std::optional<double> min;
  std::optional<double> max;
  std::string basis;  // why this range: "definition" (a quaternion component), or the mission
};

/// One telemetry point of a stream.
struct Point {
  std::string key;          // "altitude_m", "drogue.riser_force_N", "status"
  std::string name;         // "Altitude", "drogue riser force"
  std::string stream;       // "state", "events", "info"
  std::string unit;         // "m", "m/s", "N", "" for none
  std::string type;         // "float64", "int16", "uint32", "uint64", "int64", "string", "enum"
  std::string enumeration;  // for "enum": the IDL enum's name
  std::string description;  // the IDL comment
  std::string parachute;    // for a parachute's point: its name
  std::vector<std::string> missions;  // for a parachute's point: the missions that have it
  std::optional<Range> range;
};

struct Dictionary {
  std::vector<Point> points;
  std::map<std::string, std::vector<IdlEnumerator>> enumerations;  // the IDL's, by enum name
  std::vector<MissionFacts> missions;

  /// Index into points by key, or nullptr.
  const Point* Find(std::string_view key) const;
};

/// Builds the dictionary from the IDL and the missions: the State fields (but the keys and the
/// parachute sequence), one point per ParachuteState field (but its name) for every parachute
/// name of the missions, the Event fields under "events" and the SessionInfo fields under
/// "info". INVALID_ARGUMENT if the IDL lacks a struct the dictionary needs.
StatusOr<Dictionary> BuildDictionary(const IdlModule& idl,
                                     const std::vector<MissionFacts>& missions);

/// The unit of a field by its suffix (the IDL's convention): "m_s" -> "m/s"; "" without one.
std::string UnitOfField(std::string_view field);

/// The dictionary as JSON (docs/dictionary.md), one document, indented if `indent` >= 0.
std::string DictionaryJson(const Dictionary& dictionary, int indent = -1);

}  // namespace parasim::gateway
