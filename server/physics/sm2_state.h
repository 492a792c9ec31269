// The one place that defines the SM2 state vector y (and y') of the DAE integrated by IDA.
//
// The payload block is SM1's (sm1_state.h), indices 0..13, so that trim, initial states and
// ground/altitude roots serve both models. Then 16 components per parachute i, from
// base = 14 + 16 i:
// clang-format off
//   base + 0..2     x_c, y_c, z_c   canopy reference point (centre of the canopy), NED   m
//   base + 3..5     u_c, v_c, w_c   canopy inertial velocity, canopy axes C              m/s
//   base + 6..9     e0..e3          canopy attitude quaternion, Earth (NED) to C         -
//   base + 10..12   p_c, q_c, r_c   canopy angular rate, canopy axes C                   rad/s
//   base + 13..15   x_j, y_j, z_j   riser-bridle joint, NED (massless: force balance)    m
// clang-format on
//
// Canopy axes C: x along the symmetry axis from the apex towards the suspension-line confluence
// point (the direction of travel in stable descent), y and z completing a right-handed frame.
// Every component is differential for IDA (id = 1 for its consistent initial conditions): the
// joint's row is a force balance that contains the joint velocity through the element dampers
// and a weak regularising damper (MODEL.md, "SM2", item 5), so its iteration matrix is never
// singular. The joint's position is quasi-static and left out of IDA's error test
// (sim/descent_model.cc, Sm2Descent::ExcludedFromErrorTest).
#pragma once

#include "physics/sm1_state.h"

namespace parasim::physics {

/// At most this many bridles per parachute in SM2 (the mission loader says so).
inline constexpr int kMaxBridles = 8;

struct Sm2StateLayout {
  static constexpr int kPayloadSize = Sm1StateLayout::kPayloadSize;
  static constexpr int kParachuteSize = 16;
  static constexpr int kCanopyPosition = 0;
  static constexpr int kCanopyVelocity = 3;
  static constexpr int kCanopyQuaternion = 6;
  static constexpr int kCanopyRate = 10;
  static constexpr int kJointPosition = 13;

  int parachute_count = 0;

  static constexpr int Base(int parachute) { return kPayloadSize + kParachuteSize * parachute; }
  constexpr int size() const { return kPayloadSize + kParachuteSize * parachute_count; }
};

}  // namespace parasim::physics
