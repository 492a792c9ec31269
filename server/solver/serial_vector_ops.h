// The serial N_Vector's operations, compiled with the project's optimisation flags.
//
// Debian 12's SUNDIALS 6.4.1 libraries are built without optimisation (their code keeps every
// variable on the stack), and on this project's small systems (16 to 46 components) IDA spent
// about a third of an ARD run inside the serial vector's operations: the linear combinations of
// its predictor, interpolation and error test, and the weighted RMS norms. SUNDIALS lets a
// program supply any vector operation through the vector's operation table; this installs the
// operations IDA and KINSOL use, written here as plain loops. The vector itself stays SUNDIALS'
// serial vector (same content, NV_DATA_S, N_VGetArrayPointer), and N_VClone copies the table, so
// every work vector IDA clones from it uses these too.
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
