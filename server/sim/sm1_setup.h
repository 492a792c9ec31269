// Building the SM1 model, its initial mode and initial state from a mission.
#pragma once

#include <vector>

#include "mission/mission.h"
#include "physics/sm1.h"

namespace parasim::sim {

physics::Sm1Parameters MakeSm1Parameters(const mission::Mission& mission);

/// Mass properties of the mission's vehicle in the physics' form.
physics::PayloadMass MakePayloadMass(const mission::MassProperties& mass);

/// The mode at t = 0: payload mass from the mission, every parachute stowed.
physics::Sm1Mode MakeInitialMode(const mission::Mission& mission);

/// The state at t = 0 from a given initial state (not trim): air-relative velocity from
/// (airspeed, flight-path angle, heading) plus the wind, attitude from the Euler angles.
std::vector<double> MakeGivenInitialState(const mission::Mission& mission,
                                          const physics::Sm1Model& model);

}  // namespace parasim::sim
