// Payload aerodynamic coefficients versus angle of attack and sideslip (docs/tables-format.md,
// "Two-dimensional payload table"): for a body the two-plane symmetry rule of an axisymmetric
// capsule does not describe (a lifting or finned body, a capsule with a trim tab, a tumbling
// brick), SM1 looks the coupled coefficients up at the flight's (alpha, beta) instead.
//
// Body axes, at the reference CG, with SM1's normalisation (MODEL.md, "SM1: Payload"):
//   C_X, C_Y, C_Z, C_l, C_m, C_n    static force and moment coefficients
//   C_Xq, C_Zq, C_mq                multiplying q c_r / V
//   C_Yr, C_nr                      multiplying r b_r / V
//   C_lp                            multiplying p b_r / V
// at alpha = atan2(w, u) in [0, 360] deg and beta = asin(v / V) in [-90, 90] deg, bilinear
// between the grid's nodes; outside the grid each angle is clamped to its end (Covers says so).
#pragma once

#include <cstddef>
#include <vector>

#include "physics/grid_segment.h"

namespace parasim::physics {

struct CoupledCoefficients {
  double cx = 0, cy = 0, cz = 0;
  double cl = 0, cm = 0, cn = 0;
  double cxq = 0, czq = 0, cmq = 0;
  double cyr = 0, cnr = 0;
  double clp = 0;
};

class AeroTable2D {
 public:
  /// alpha_deg, beta_deg: strictly increasing, two values or more each (validated by the
  /// loader). nodes: alpha-major, nodes[i * beta_deg.size() + j] at (alpha_deg[i], beta_deg[j]).
  AeroTable2D(std::vector<double> alpha_deg, std::vector<double> beta_deg,
              std::vector<CoupledCoefficients> nodes);

  /// Coefficients at (alpha_rad wrapped into [0, 2 pi), beta_rad), each clamped to the grid.
  CoupledCoefficients Evaluate(double alpha_rad, double beta_rad) const;
  /// Whether both angles (alpha wrapped) lie within the grid, where Evaluate interpolates.
  bool Covers(double alpha_rad, double beta_rad) const;

  double first_alpha_deg() const { return alpha_deg_.front(); }
  double last_alpha_deg() const { return alpha_deg_.back(); }
  double first_beta_deg() const { return beta_deg_.front(); }
  double last_beta_deg() const { return beta_deg_.back(); }
  const std::vector<double>& alpha_deg() const { return alpha_deg_; }
  const std::vector<double>& beta_deg() const { return beta_deg_; }
  const CoupledCoefficients& Node(std::size_t i, std::size_t j) const {
    return nodes_[i * beta_deg_.size() + j];
  }

 private:
  std::vector<double> alpha_deg_, beta_deg_;
  std::vector<CoupledCoefficients> nodes_;
  GridSegment alpha_segment_, beta_segment_;
};

}  // namespace parasim::physics
