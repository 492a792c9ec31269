// Payload aerodynamic coefficients versus angle of attack (MODEL.md, "SM1: Payload").
//
// The table holds the longitudinal coefficients at the reference CG, body axes:
//   C_X, C_Z, C_M            static coefficients
//   C_Xq, C_Zq, C_Mq         rate derivatives, multiplying the non-dimensional rate q d / V
//                            (not q d / 2V, as in the paper's force equations)
//   C_lp                     roll damping, multiplying p d / V (0 if the file has no column)
// at alpha in degrees, piecewise linear between rows; outside the table's range the end rows hold.
// The angle is the body angle of attack alpha = atan2(w, u) in [0, 360) deg: the capsule flying
// heat shield first sits near 180 deg. A table may cover any sub-range (e.g. 90-270 deg).
#pragma once

#include <vector>

#include "physics/grid_segment.h"

namespace parasim::physics {

struct LongitudinalCoefficients {
  double cx = 0, cz = 0, cm = 0;
  double cxq = 0, czq = 0, cmq = 0;
  double clp = 0;
};

struct AeroTableRow {
  double alpha_deg = 0;
  LongitudinalCoefficients c;
};

class AeroTable {
 public:
  /// Constant coefficients at every angle (a ballistic check body).
  static AeroTable Constant(const LongitudinalCoefficients& c);
  /// rows: strictly increasing alpha_deg, at least one row (validated by the loader).
  explicit AeroTable(std::vector<AeroTableRow> rows);
  AeroTable() : AeroTable(Constant({})) {}

  /// Coefficients at alpha_rad (any real value: it is wrapped into [0, 2 pi)).
  LongitudinalCoefficients Evaluate(double alpha_rad) const;
  /// Whether alpha_rad (wrapped into [0, 2 pi)) lies within the rows' range, where Evaluate
  /// interpolates rather than holds an end row. A one-row table (constant) covers every angle.
  bool Covers(double alpha_rad) const;
  /// The rows' range of alpha, degrees.
  double first_alpha_deg() const { return rows_.front().alpha_deg; }
  double last_alpha_deg() const { return rows_.back().alpha_deg; }
  const std::vector<AeroTableRow>& rows() const { return rows_; }

 private:
  std::vector<AeroTableRow> rows_;
  GridSegment segment_;  ///< over the rows' alpha_deg
};

}  // namespace parasim::physics
