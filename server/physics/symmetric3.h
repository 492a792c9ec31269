// x = A^-1 b for a symmetric positive definite 3x3 A, by cofactors (the adjugate of a symmetric
// matrix is symmetric too): about 30 multiply-adds and one division, against some 150
// instructions of branching and pivot search in a general 3x3 factorisation. A is well
// conditioned where it is used (an inertia tensor; the suspension joint's damping matrix, whose
// smallest eigenvalue is at least its regulariser), so the cofactors lose nothing that pivoting
// would keep.
#pragma once

#include <Eigen/Core>

namespace parasim::physics {

/// A given by its upper triangle a00, a01, a02, a11, a12, a22.
inline Eigen::Vector3d SolveSymmetric3(double a00, double a01, double a02, double a11, double a12,
                                       double a22, const Eigen::Vector3d& b) {
  const double c00 = a11 * a22 - a12 * a12;
  const double c01 = a02 * a12 - a01 * a22;
  const double c02 = a01 * a12 - a02 * a11;
  const double c11 = a00 * a22 - a02 * a02;
  const double c12 = a01 * a02 - a00 * a12;
  const double c22 = a00 * a11 - a01 * a01;
  const double inverse_det = 1.0 / (a00 * c00 + a01 * c01 + a02 * c02);
  return inverse_det * Eigen::Vector3d(c00 * b[0] + c01 * b[1] + c02 * b[2],
                                       c01 * b[0] + c11 * b[1] + c12 * b[2],
                                       c02 * b[0] + c12 * b[1] + c22 * b[2]);
}

/// A's upper triangle is read (A is taken to be symmetric).
inline Eigen::Vector3d SolveSymmetric3(const Eigen::Matrix3d& a, const Eigen::Vector3d& b) {
  return SolveSymmetric3(a(0, 0), a(0, 1), a(0, 2), a(1, 1), a(1, 2), a(2, 2), b);
}

}  // namespace parasim::physics
