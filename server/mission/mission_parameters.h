// Named estimated parameters of a mission, read and set by name: what `parasim calibrate` fits
// (app/calibrate_command.h) and what a mission's per-model calibration block overrides (the
// top-level `sm2.calibration` map, applied when the mission runs with SM2).
//
// Names: initial_state.airspeed_m_s, initial_state.flight_path_angle_deg,
// parachutes.NAME.drag_area_m2, parachutes.NAME.stages[I].fraction (the last stage of that
// parachute takes 1 minus the others, so the fractions keep summing to 1; I cannot be the last).
#pragma once

#include <string>

#include "common/status.h"
#include "mission/mission.h"

namespace parasim::mission {

/// The names allowed, for messages.
extern const char* const kParameterNames;

StatusOr<double> GetParameter(const Mission& mission, const std::string& name);
Status SetParameter(Mission* mission, const std::string& name, double value);

/// The mission as SM2 runs it: the `sm2.calibration` values set in their order, the block then
/// emptied (so that setting a parameter of the result is not undone).
StatusOr<Mission> WithSm2Calibration(Mission mission);

}  // namespace parasim::mission
