// A direct SUNLinearSolver for SUNDIALS' dense matrix (SUNMATRIX_DENSE, column-major). Set-up
// inverts the matrix by Gauss-Jordan elimination with partial pivoting (the pivots of
// SUNLinSol_Dense's LU); each solve is then one matrix-vector product, since IDA solves many
// times with one iteration matrix. Both are plain column loops over Eigen-held storage, also
// compiled for AVX2 (solver/vector_clones.h; the results do not depend on the CPU). On IDA's
// 14-46 component matrices this is faster than SUNLinSol_Dense, even compiled with
// optimisation (its LU solves are scalar loops: on the ARD mission the whole run takes 22-29 %
// more instructions with it), and than Eigen's blocked LU and triangular solves; the results
// differ from SUNLinSol_Dense's by rounding only. A zero pivot is reported as
// SUNLinSol_Dense reports it (SUNLS_LUFACT_FAIL, recoverable; the 1-based column in
// SUNLinSolLastFlag). Scratch is allocated at the first set-up of a size and reused.
#pragma once

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

namespace parasim::solver {

/// A new solver (free it with SUNLinSolFree); nullptr if out of memory.
SUNLinearSolver NewGaussJordanDenseLinearSolver(SUNContext context);

}  // namespace parasim::solver
