// The serial N_Vector's operations, compiled with the project's flags and for AVX2.
//
// IDA and KINSOL spend much of an ARD run in the serial vector's operations on these small
// systems (16 to 46 components): the linear combinations of the predictor, interpolation and
// error test, and the weighted RMS norms. SUNDIALS lets a program supply any vector operation
// through the vector's operation table; this installs the operations IDA and KINSOL use,
// written here as plain loops. The vector itself stays SUNDIALS' serial vector (same content,
// NV_DATA_S, N_VGetArrayPointer), and N_VClone copies the table, so every work vector IDA
// clones from it uses these too.
//
// Why not SUNDIALS' own: first written because Debian 12's SUNDIALS is compiled without
// optimisation. Built with optimisation (scripts/build-sundials.sh: -O2, portable, so scalar
// SSE2 loops), SUNDIALS' own operations (fused ones enabled) still cost more: the ARD run takes
// 26 % (SM1) and 25 % (SM2) more instructions and 18 % more wall time with them; with
// SUNDIALS at -O3, 12-13 % and 6-8 %. The element-wise loops here are compiled for AVX2 too
// (vector_clones.h), the linear combination adds three terms per pass over its result, and the
// link inlines them into one another.
//
// Each operation does the same floating-point operations in the same order as the serial
// implementation of SUNDIALS 6.4 (element by element; sums from the first element to the last),
// so the results are identical to the last bit (serial_vector_ops_test.cc compares them).
#pragma once

#include <sundials/sundials_nvector.h>

namespace parasim::solver {

/// Replaces the operations of serial vector v (from N_VNew_Serial, or a clone) by the compiled
/// ones; the fused and vector-array operations are installed too (as N_VEnableFusedOps_Serial
/// would, with SUNDIALS' own versions). Operations not listed in the .cc keep SUNDIALS'. A null
/// vector is left alone.
void InstallCompiledSerialOps(N_Vector v);

}  // namespace parasim::solver
