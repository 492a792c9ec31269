// A direct SUNLinearSolver for SUNDIALS' dense matrix (SUNMATRIX_DENSE, column-major): LU with
// partial pivoting by Eigen (PartialPivLU), the algorithm of SUNLinSol_Dense, with Eigen's
// vectorised kernels. On IDA's 14-46 component iteration matrices of SM2 it factors and solves
// several times faster than SUNLinSol_Dense's loops. Each solve multiplies by the inverse formed
// from the factors at setup (one matrix-vector product instead of two triangular solves: IDA
// solves many times per factorisation); the results differ from SUNLinSol_Dense's by rounding
// only. A zero pivot is reported as SUNLinSol_Dense reports it (SUNLS_LUFACT_FAIL, recoverable;
// the 1-based column in SUNLinSolLastFlag). Scratch is allocated at the first factorisation of a
// size and reused.
#pragma once

#include <sundials/sundials_linearsolver.h>

namespace parasim::solver {

/// A new solver (free it with SUNLinSolFree); nullptr if out of memory.
SUNLinearSolver NewEigenDenseLinearSolver(SUNContext context);

}  // namespace parasim::solver
