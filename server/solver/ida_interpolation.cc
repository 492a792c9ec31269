#include "solver/ida_interpolation.h"

#include <ida/ida.h>
#include <sundials/sundials_config.h>

#include <cmath>

// The IDA memory's layout is that of the release checked here.
#if SUNDIALS_VERSION_MAJOR == 6 && SUNDIALS_VERSION_MINOR == 4
#define PARASIM_IDA_OWN_INTERPOLATION 1
#include <ida/ida_impl.h>
#else
#define PARASIM_IDA_OWN_INTERPOLATION 0
#endif

namespace parasim::solver {

bool InterpolatesOnItsOwn() { return PARASIM_IDA_OWN_INTERPOLATION != 0; }

int InterpolateOnLastStep(void* ida_mem, double t, N_Vector y) {
#if PARASIM_IDA_OWN_INTERPOLATION
  if (ida_mem == nullptr || y == nullptr) return IDAGetDky(ida_mem, t, 0, y);
  const IDAMem m = static_cast<IDAMem>(ida_mem);
  // IDAGetDky's own check of t, reproduced (its tolerance is 100 ulp of tn + h): a t before
  // the last step goes to IDAGetDky, which reports it. IDAGetDky accepts any t beyond tn (an
  // extrapolation), and so does this.
  double fuzz = 100.0 * m->ida_uround * (std::abs(m->ida_tn) + std::abs(m->ida_hh));
  if (m->ida_hh < 0.0) fuzz = -fuzz;
  const double t_first = m->ida_tn - m->ida_hused - fuzz;
  const int order = m->ida_kused;
  if ((t - t_first) * m->ida_hh < 0.0 || order < 0 || order >= MXORDP1) {
    return IDAGetDky(ida_mem, t, 0, y);
  }
  // IDAGetDky's recurrence for k = 0 (SUNDIALS 6.4, ida.c): c_0 = 1,
  // c_j = (0 c_{j-1}^(-1) + c_{j-1} (delta + psi_{j-2})) / psi_{j-1}, psi_{-1} = 0, delta = t - tn;
  // the zero term is kept so that the rounding (and the sign of a zero) is IDAGetDky's.
  double c[MXORDP1];
  const double delta = t - m->ida_tn;
  c[0] = 1.0;
  double psi_before = 0.0;
  for (int j = 1; j <= order; ++j) {
    c[j] = (0.0 * 0.0 + c[j - 1] * (delta + psi_before)) / m->ida_psi[j - 1];
    psi_before = m->ida_psi[j - 1];
  }
  return N_VLinearCombination(order + 1, c, m->ida_phi, y) == 0 ? IDA_SUCCESS : IDA_VECTOROP_ERR;
#else
  return IDAGetDky(ida_mem, t, 0, y);
#endif
}

}  // namespace parasim::solver
