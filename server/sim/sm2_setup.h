// Building the SM2 model's parameters from a mission (defaults for what the mission's `sm2`
// maps leave out: docs/mission-format.md).
#pragma once

#include "common/status.h"
#include "mission/mission.h"
#include "physics/sm2.h"

namespace parasim::sim {

/// Fails when a parachute has no `sm2.aero_table`: SM2 has no canopy aerodynamics without it.
StatusOr<physics::Sm2Parameters> MakeSm2Parameters(const mission::Mission& mission);

}  // namespace parasim::sim
