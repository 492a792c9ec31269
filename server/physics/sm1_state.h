// The one place that defines the SM1 state vector y (and y') of the DAE integrated by IDA.
//
//   index           symbol      meaning                                        unit
//   0..2            u, v, w     payload inertial velocity, body axes           m/s
//   3..5            p, q, r     payload angular rate, body axes                rad/s
//   6..9            e0..e3      attitude quaternion, Earth (NED) to body       -
//   10..12          x, y, z     payload position, NED (altitude h = -z)        m
//   13              s_c         payload air-relative path length               m
//   14 + 5i         d_i         separation of parachute i from its attachment  m
//                               point along the riser (riser stretch + l_0)
//   15 + 5i         V_p,i       air-relative speed of parachute i along the    m/s
//                               riser, towards the payload
//   16 + 5i..18+5i  e_R,i       the riser's direction, from parachute i to the -
//                               attachment point, in the quaternion's Earth
//                               frame (NED, or ECEF over a round Earth)
//
// The separation d_i is integrated directly, with d_i' = V_P - V_p (V_P the attachment point's
// speed along the riser), not s_p: the difference of two path lengths of 15 km would lose digits
// and show up as riser-force noise, and integrating the attachment point's own separation makes
// the riser's work on the payload and the parachute exactly the spring's and the damper's
// (MODEL.md, "Riser"). With the paper's CG reference, d_i' = V_c - V_p: d_i = s_c - s_p.
// e_R,i (MODEL.md, "Riser"; physics/README.md, "The riser's direction") is the chord from a
// parachute that moves along its riser to the attachment point: it turns as P moves across it,
// e_R' = (I - e_R e_R^T) v_P / d. With the paper's `flight_path` direction it is unused (frozen)
// and the riser lies along the payload's air-relative velocity.
// Every component is differential (IDA id = 1).
//
// Over a round Earth (Sm1Parameters::round_earth) slots 6..9 are the quaternion ECEF to body and
// 10..12 the ECEF position (x, y, z) in m; u, v, w and p, q, r are inertial (physics/README.md,
// "Round Earth"). The altitude is then geodetic: Sm1Model::AltitudeM, never -y[kDown].
#pragma once

namespace parasim::physics {

struct Sm1StateLayout {
  static constexpr int kU = 0, kV = 1, kW = 2;
  static constexpr int kP = 3, kQ = 4, kR = 5;
  static constexpr int kE0 = 6;  ///< e0..e3 at 6..9
  static constexpr int kNorth = 10, kEast = 11, kDown = 12;
  static constexpr int kPath = 13;
  static constexpr int kPayloadSize = 14;

  int parachute_count = 0;

  static constexpr int kParachuteSize = 5;

  static constexpr int Separation(int parachute) {
    return kPayloadSize + kParachuteSize * parachute;
  }
  static constexpr int ParachuteSpeed(int parachute) { return Separation(parachute) + 1; }
  /// The first of the three components of e_R.
  static constexpr int RiserDirection(int parachute) { return Separation(parachute) + 2; }
  constexpr int size() const { return kPayloadSize + kParachuteSize * parachute_count; }
};

}  // namespace parasim::physics
