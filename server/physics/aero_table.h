// Payload aerodynamic coefficients versus angle of attack (MODEL.md, "SM1: Payload").
//
// The table holds the longitudinal coefficients at the reference CG, body axes:
//   C_X, C_Z, C_M            static coefficients
//   C_Xq, C_Zq, C_Mq         rate derivatives, multiplying the non-dimensional rate q d / V
//                            (not q d / 2V, as in the paper's force equations)
//   C_lp                     roll damping, multiplying p d / V (0 if the file has no column)
// and, optionally, lateral derivatives of their own (LateralDerivatives; which of them the table
// holds is in columns(): those it does not hold keep SM1's symmetry rule or the mission's
// constants)
// at alpha in degrees, piecewise linear between rows; outside the table's range the end rows hold.
// The angle is the body angle of attack alpha = atan2(w, u) in [0, 360) deg: the capsule flying
// heat shield first sits near 180 deg. A table may cover any sub-range (e.g. 90-270 deg).
#pragma once

#include <cstddef>
#include <vector>

#include "physics/grid_segment.h"

namespace parasim::physics {

struct LongitudinalCoefficients {
  double cx = 0, cz = 0, cm = 0;
  double cxq = 0, czq = 0, cmq = 0;
  double clp = 0;
};

/// What the two-plane symmetry rule cannot say (docs/tables-format.md, "Lateral columns"):
/// yaw damping C_nr (multiplying r b / V), the sideslip derivatives per radian of
/// beta = asin(v / V), and a drag C_D along the air velocity.
struct LateralDerivatives {
  double cnr = 0;
  double cy_beta = 0, cl_beta = 0, cn_beta = 0;
  double cd = 0;
};

/// Which LateralDerivatives a table holds (a column left out of the file is not held).
struct LateralColumns {
  bool cnr = false, cy_beta = false, cl_beta = false, cn_beta = false, cd = false;
  bool any() const { return cnr || cy_beta || cl_beta || cn_beta || cd; }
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
  /// With lateral derivatives: lateral[i] at rows[i].alpha_deg (one per row), of which the
  /// fields `held` says are data; the others read as 0.
  static AeroTable WithLateral(std::vector<AeroTableRow> rows,
                               std::vector<LateralDerivatives> lateral, LateralColumns held);
  AeroTable() : AeroTable(Constant({})) {}

  /// Coefficients at alpha_rad (any real value: it is wrapped into [0, 2 pi)).
  LongitudinalCoefficients Evaluate(double alpha_rad) const;
  /// The lateral derivatives at alpha_rad, interpolated as Evaluate does; fields whose column the
  /// table does not hold are 0.
  LateralDerivatives EvaluateLateral(double alpha_rad) const;
  const LateralColumns& lateral_columns() const { return lateral_; }
  /// Whether alpha_rad (wrapped into [0, 2 pi)) lies within the rows' range, where Evaluate
  /// interpolates rather than holds an end row. A one-row table (constant) covers every angle.
  bool Covers(double alpha_rad) const;
  /// The rows' range of alpha, degrees.
  double first_alpha_deg() const { return rows_.front().alpha_deg; }
  double last_alpha_deg() const { return rows_.back().alpha_deg; }
  const std::vector<AeroTableRow>& rows() const { return rows_; }
  /// The same table with every longitudinal coefficient multiplied by its factor in `factors`
  /// (the mission's `aerodynamics.scale`, e.g. a dispersion of C_X by a few per cent); the
  /// lateral columns are kept as they are.
  AeroTable Scaled(const LongitudinalCoefficients& factors) const;

 private:
  /// The bracketing rows of alpha_rad and the weight of the upper one (lo == hi: an end held).
  void Bracket(double alpha_rad, std::size_t* lo, std::size_t* hi, double* t) const;

  std::vector<AeroTableRow> rows_;
  std::vector<LateralDerivatives> lateral_rows_;  ///< one per row, or none
  LateralColumns lateral_;
  GridSegment segment_;  ///< over the rows' alpha_deg
};

}  // namespace parasim::physics
