// `parasim calibrate`: fits chosen mission parameters so that the altitudes at chosen events
// match published values (for the reference mission: the timed events of the ARD descent
// sequence), reproducibly, from a calibration file.
//
// Calibration file (YAML):
//   mission: ard.yaml                # relative to the calibration file
//   model: sm1                       # or sm2: the model whose runs are fitted (default sm1)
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
// With `model: sm2` the fit starts from the mission as SM2 runs it (its `sm2.calibration` values
// applied) and its result belongs in that map (docs/calibration.md).
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

#include "common/status.h"
#include "mission/mission.h"
#include "mission/mission_parameters.h"
#include "sim/descent_model.h"

namespace parasim::app {

struct CalibrationTarget {
  std::string event;
  double altitude_m = 0;
  std::string parameter;
};

struct CalibrationSpec {
  std::string mission_path;
  sim::ModelKind model = sim::ModelKind::kSm1;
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

/// Largest calibration file read (the shipped ones are under 1 KiB).
constexpr std::size_t kMaxCalibrationFileBytes = std::size_t{1} << 20;

/// Reads a calibration file, a regular file of at most kMaxCalibrationFileBytes; throws
/// parasim::InputError (file, line, field, allowed values).
CalibrationSpec LoadCalibrationSpec(const std::string& path);

/// Reads or sets a named parameter of a mission (names as above).
using mission::GetParameter;  // mission/mission_parameters.h
using mission::SetParameter;

/// Runs the calibration from the mission's current values (for SM2, with its sm2.calibration
/// applied); initial_values and values are those of the model's mission.
StatusOr<CalibrationResult> Calibrate(const CalibrationSpec& spec, mission::Mission mission);

/// The command: exit code 0 calibrated, 1 did not converge or a run failed, 2 bad input.
int RunCalibrate(const std::string& path, std::ostream& out, std::ostream& err);

}  // namespace parasim::app
