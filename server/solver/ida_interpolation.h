// The solution on IDA's last step, interpolated as IDAGetDky does it, without IDA's own
// unoptimised code on the way.
//
// The samples of a run outnumber IDA's steps four to one (100 Hz output, about 26 steps per
// simulated second under the mains), and Debian's IDA is built without optimisation: its
// IDAGetDky spent more instructions on the interpolation coefficients and its checks than the
// compiled linear combination it ends in. This computes the same coefficients in the same order
// from IDA's step history (its divided differences phi and step sums psi, ida_impl.h) and hands
// them to the same N_VLinearCombination, so that the result is bit for bit IDAGetDky's
// (tests/solver/ida_interpolation_test.cc). Only the SUNDIALS release whose memory layout was
// checked takes this path; any other calls IDAGetDky.
#pragma once

#include <nvector/nvector_serial.h>

namespace parasim::solver {

/// y(t) for t on IDA's last step, as IDAGetDky(ida_mem, t, 0, y): the same flag and, on
/// success, the same bits. Outside the last step (or with another SUNDIALS release) it is
/// IDAGetDky itself, with its error report.
int InterpolateOnLastStep(void* ida_mem, double t, N_Vector y);

/// Whether InterpolateOnLastStep computes the interpolation itself (false: IDAGetDky does).
bool InterpolatesOnItsOwn();

}  // namespace parasim::solver
