// The one place that defines the SM1 state vector y (and y') of the DAE integrated by IDA.
//
//   index           symbol      meaning                                        unit
//   0..2            u, v, w     payload inertial velocity, body axes           m/s
//   3..5            p, q, r     payload angular rate, body axes                rad/s
//   6..9            e0..e3      attitude quaternion, Earth (NED) to body       -
//   10..12          x, y, z     payload position, NED (altitude h = -z)        m
//   13              s_c         payload air-relative path length               m
//   14 + 2i         d_i         separation of parachute i from its attachment  m
//                               point along the path (riser stretch + l_0)
//   15 + 2i         V_p,i       air-relative speed of parachute i on the path  m/s
//
// The separation d_i is integrated directly, with d_i' = V_P - V_p (V_P the attachment point's
// speed along the path), not s_p: the difference of two path lengths of 15 km would lose digits
// and show up as riser-force noise, and integrating the attachment point's own separation makes
// the riser's work on the payload and the parachute exactly the spring's and the damper's
// (MODEL.md, "Riser"). With the paper's CG reference, d_i' = V_c - V_p: d_i = s_c - s_p.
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

  static constexpr int Separation(int parachute) { return kPayloadSize + 2 * parachute; }
  static constexpr int ParachuteSpeed(int parachute) { return kPayloadSize + 2 * parachute + 1; }
  constexpr int size() const { return kPayloadSize + 2 * parachute_count; }
};

}  // namespace parasim::physics
