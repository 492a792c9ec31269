// `parasim calibrate`: fits chosen mission parameters so that the altitudes at chosen events
// match published values (for the reference mission: the timed events of the ARD descent
// sequence), reproducibly, from a calibration file.
//
// Calibration file (YAML):
//   mission: ard.yaml                # relative to the calibration file
//   tolerance_m: 0.5                 # stop when every target is within this
//   max_sweeps: 12
//   targets:                         # in the order they are solved
//     - {event: drogue_snatch, altitude_m: 13430, parameter: initial_state.airspeed_m_s}
//     - {event: drogue_disreef, altitude_m: 12546, parameter: parachutes.drogue.stages[0].fraction}
// Each target pairs an event with the one parameter that mostly sets its altitude; the solver
// sweeps the targets in order (Gauss-Seidel), solving each with the secant method, until all are
// within tolerance. Parameters: initial_state.airspeed_m_s, initial_state.flight_path_angle_deg,
// parachutes.NAME.drag_area_m2, parachutes.NAME.stages[I].fraction (the last stage of that
// parachute takes 1 minus the others, so the fractions keep summing to 1).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "common/status.h"
#include "mission/mission.h"

namespace parasim::app {

struct CalibrationTarget {
  std::string event;
  double altitude_m = 0;
  std::string parameter;
};

struct CalibrationSpec {
  std::string mission_path;
  double tolerance_m = 0.5;
  int max_sweeps = 12;
  std::vector<CalibrationTarget> targets;
};

struct CalibrationResult {
  std::vector<double> initial_values;  ///< per target's parameter, before
  std::vector<double> values;          ///< after
  std::vector<double> altitudes_m;     ///< at each target event, after
  int sweeps = 0;
  int runs = 0;
  bool converged = false;
};

/// Reads a calibration file; throws parasim::InputError (file, line, field, allowed values).
CalibrationSpec LoadCalibrationSpec(const std::string& path);

/// Reads or sets a named parameter of a mission (names as above).
StatusOr<double> GetParameter(const mission::Mission& mission, const std::string& name);
Status SetParameter(mission::Mission* mission, const std::string& name, double value);

/// Runs the calibration from the mission's current values.
StatusOr<CalibrationResult> Calibrate(const CalibrationSpec& spec, mission::Mission mission);

/// The command: exit code 0 calibrated, 1 did not converge or a run failed, 2 bad input.
int RunCalibrate(const std::string& path, std::ostream& out, std::ostream& err);

}  // namespace parasim::app
