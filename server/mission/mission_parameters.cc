#include "mission/mission_parameters.h"

#include <cstdio>
#include <regex>

#include "common/fingerprint.h"

namespace parasim::mission {

const char* const kParameterNames =
    "initial_state.airspeed_m_s, initial_state.flight_path_angle_deg, "
    "parachutes.NAME.drag_area_m2, parachutes.NAME.stages[I].fraction";

namespace {

// A parameter name resolved against a mission.
struct ParameterRef {
  enum class Kind { kAirspeed, kFlightPath, kDragArea, kStageFraction } kind;
  int parachute = -1;
  int stage = -1;
};

StatusOr<ParameterRef> Resolve(const Mission& mission, const std::string& name) {
  if (name == "initial_state.airspeed_m_s") return ParameterRef{ParameterRef::Kind::kAirspeed};
  if (name == "initial_state.flight_path_angle_deg") {
    return ParameterRef{ParameterRef::Kind::kFlightPath};
  }
  static const std::regex kDragArea(R"(parachutes\.([^.\[\]]+)\.drag_area_m2)");
  static const std::regex kStage(R"(parachutes\.([^.\[\]]+)\.stages\[(\d+)\]\.fraction)");
  std::smatch match;
  const bool drag = std::regex_match(name, match, kDragArea);
  const bool stage = !drag && std::regex_match(name, match, kStage);
  if (!drag && !stage) {
    return InvalidArgumentError("unknown parameter '" + name + "'; allowed: " + kParameterNames);
  }
  ParameterRef ref{drag ? ParameterRef::Kind::kDragArea : ParameterRef::Kind::kStageFraction};
  for (size_t i = 0; i < mission.parachutes.size(); ++i) {
    if (mission.parachutes[i].name == match[1].str()) ref.parachute = static_cast<int>(i);
  }
  if (ref.parachute < 0) return NotFoundError("no parachute named '" + match[1].str() + "'");
  if (stage) {
    const int count =
        static_cast<int>(mission.parachutes[static_cast<size_t>(ref.parachute)].stages.size());
    ref.stage = std::stoi(match[2].str());
    if (ref.stage >= count - 1) {
      return InvalidArgumentError(name + ": stage index must be 0.." + std::to_string(count - 2) +
                                  " (the last stage takes the remainder)");
    }
  }
  return ref;
}

}  // namespace

StatusOr<double> GetParameter(const Mission& mission, const std::string& name) {
  StatusOr<ParameterRef> ref = Resolve(mission, name);
  if (!ref.ok()) return ref.status();
  switch (ref->kind) {
    case ParameterRef::Kind::kAirspeed:
      return mission.initial.airspeed_m_s;
    case ParameterRef::Kind::kFlightPath:
      return mission.initial.flight_path_angle_deg;
    case ParameterRef::Kind::kDragArea:
      return mission.parachutes[static_cast<size_t>(ref->parachute)].drag_area_m2;
    case ParameterRef::Kind::kStageFraction:
      return mission.parachutes[static_cast<size_t>(ref->parachute)]
          .stages[static_cast<size_t>(ref->stage)]
          .fraction;
  }
  return InternalError("unreachable");
}

namespace {

Status SetResolvedParameter(Mission* mission, const ParameterRef& ref, const std::string& name,
                            double value) {
  switch (ref.kind) {
    case ParameterRef::Kind::kAirspeed:
      if (!(value > 0)) return InvalidArgumentError(name + " must stay > 0");
      mission->initial.airspeed_m_s = value;
      return OkStatus();
    case ParameterRef::Kind::kFlightPath:
      mission->initial.flight_path_angle_deg = value;
      return OkStatus();
    case ParameterRef::Kind::kDragArea:
      if (!(value > 0)) return InvalidArgumentError(name + " must stay > 0");
      mission->parachutes[static_cast<size_t>(ref.parachute)].drag_area_m2 = value;
      return OkStatus();
    case ParameterRef::Kind::kStageFraction: {
      auto& stages = mission->parachutes[static_cast<size_t>(ref.parachute)].stages;
      stages[static_cast<size_t>(ref.stage)].fraction = value;
      double others = 0;
      for (size_t k = 0; k + 1 < stages.size(); ++k) others += stages[k].fraction;
      if (!(value > 0) || !(others < 1)) {
        return InvalidArgumentError(name + " = " + std::to_string(value) +
                                    " leaves no positive fraction for the last stage");
      }
      stages.back().fraction = 1 - others;
      return OkStatus();
    }
  }
  return InternalError("unreachable");
}

}  // namespace

Status SetParameter(Mission* mission, const std::string& name, double value) {
  StatusOr<ParameterRef> ref = Resolve(*mission, name);
  if (!ref.ok()) return ref.status();
  if (Status s = SetResolvedParameter(mission, *ref, name, value); !s.ok()) return s;
  // Another mission now: its fingerprint says so (the value exactly, as a hexadecimal float).
  if (!mission->fingerprint.empty()) {
    char text[64];
    std::snprintf(text, sizeof text, "%a", value);
    mission->fingerprint =
        Fingerprint().AddPart(mission->fingerprint).AddPart(name).AddPart(text).Text();
  }
  return OkStatus();
}

StatusOr<Mission> WithSm2Calibration(Mission mission) {
  const std::vector<std::pair<std::string, double>> values = std::move(mission.sm2.calibration);
  mission.sm2.calibration.clear();
  for (const auto& [name, value] : values) {
    if (Status s = SetParameter(&mission, name, value); !s.ok()) return s;
  }
  return mission;
}

}  // namespace parasim::mission
