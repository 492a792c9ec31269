// The serial N_Vector's operations compiled with the project's flags (serial_vector_ops.h).
// Each follows SUNDIALS 6.4's nvector_serial.c case by case, so that rounding is the same: in
// particular N_VLinearSum's a == b and a == -b cases factor the coefficient out. The
// element-wise ones are compiled for AVX2 too (vector_clones.h), with the same results.
#include "solver/serial_vector_ops.h"

#include <nvector/nvector_serial.h>

#include <algorithm>
#include <cmath>

#include "solver/vector_clones.h"

namespace parasim::solver {
namespace {

inline sunindextype Length(N_Vector v) { return NV_LENGTH_S(v); }
inline realtype* Data(N_Vector v) { return NV_DATA_S(v); }

PARASIM_VECTOR_CLONES void LinearSum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  const sunindextype n = Length(x);
  const realtype* xd = Data(x);
  const realtype* yd = Data(y);
  realtype* zd = Data(z);
  // z = a x + b y; the special cases of nvector_serial.c first, as it orders them.
  if (b == 1.0 && z == y) {  // y += a x
    for (sunindextype i = 0; i < n; ++i) zd[i] += a * xd[i];
    return;
  }
  if (a == 1.0 && z == x) {  // x += b y
    for (sunindextype i = 0; i < n; ++i) zd[i] += b * yd[i];
    return;
  }
  if (a == 1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
    return;
  }
  if (a == 1.0 && b == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] - yd[i];
    return;
  }
  if (a == -1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = yd[i] - xd[i];
    return;
  }
  if (a == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = b * yd[i] + xd[i];
    return;
  }
  if (b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + yd[i];
    return;
  }
  if (a == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = b * yd[i] - xd[i];
    return;
  }
  if (b == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] - yd[i];
    return;
  }
  if (a == b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
    return;
  }
  if (a == -b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
    return;
  }
  for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}

PARASIM_VECTOR_CLONES void Const(realtype c, N_Vector z) {
  const sunindextype n = Length(z);
  realtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c;
}

PARASIM_VECTOR_CLONES void Prod(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = Length(x);
  const realtype *xd = Data(x), *yd = Data(y);
  realtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
}

PARASIM_VECTOR_CLONES void Div(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = Length(x);
  const realtype *xd = Data(x), *yd = Data(y);
  realtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] / yd[i];
}

PARASIM_VECTOR_CLONES void Scale(realtype c, N_Vector x, N_Vector z) {
  const sunindextype n = Length(x);
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];  // c = +-1 give the same bits
}

PARASIM_VECTOR_CLONES void Abs(N_Vector x, N_Vector z) {
  const sunindextype n = Length(x);
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]);
}

PARASIM_VECTOR_CLONES void Inv(N_Vector x, N_Vector z) {
  const sunindextype n = Length(x);
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
}

PARASIM_VECTOR_CLONES void AddConst(N_Vector x, realtype b, N_Vector z) {
  const sunindextype n = Length(x);
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + b;
}

realtype DotProd(N_Vector x, N_Vector y) {
  const sunindextype n = Length(x);
  const realtype *xd = Data(x), *yd = Data(y);
  realtype sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) sum += xd[i] * yd[i];
  return sum;
}

realtype MaxNorm(N_Vector x) {
  const sunindextype n = Length(x);
  const realtype* xd = Data(x);
  realtype max = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    if (std::fabs(xd[i]) > max) max = std::fabs(xd[i]);
  }
  return max;
}

realtype WSqrSum(N_Vector x, N_Vector w) {
  const sunindextype n = Length(x);
  const realtype *xd = Data(x), *wd = Data(w);
  realtype sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    const realtype p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}

realtype WSqrSumMask(N_Vector x, N_Vector w, N_Vector id) {
  const sunindextype n = Length(x);
  const realtype *xd = Data(x), *wd = Data(w), *idd = Data(id);
  realtype sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    if (idd[i] > 0.0) {
      const realtype p = xd[i] * wd[i];
      sum += p * p;
    }
  }
  return sum;
}

realtype WrmsNorm(N_Vector x, N_Vector w) {
  return std::sqrt(WSqrSum(x, w) / static_cast<realtype>(Length(x)));
}

realtype WrmsNormMask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(WSqrSumMask(x, w, id) / static_cast<realtype>(Length(x)));
}

realtype Min(N_Vector x) {
  const sunindextype n = Length(x);
  const realtype* xd = Data(x);
  realtype min = xd[0];
  for (sunindextype i = 1; i < n; ++i) {
    if (xd[i] < min) min = xd[i];
  }
  return min;
}

realtype WL2Norm(N_Vector x, N_Vector w) { return std::sqrt(WSqrSum(x, w)); }

realtype L1Norm(N_Vector x) {
  const sunindextype n = Length(x);
  const realtype* xd = Data(x);
  realtype sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) sum += std::fabs(xd[i]);
  return sum;
}

void Compare(realtype c, N_Vector x, N_Vector z) {
  const sunindextype n = Length(x);
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]) >= c ? 1.0 : 0.0;
}

booleantype InvTest(N_Vector x, N_Vector z) {
  const sunindextype n = Length(x);
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  booleantype no_zero_found = SUNTRUE;
  for (sunindextype i = 0; i < n; ++i) {
    if (xd[i] == 0.0) {
      no_zero_found = SUNFALSE;
    } else {
      zd[i] = 1.0 / xd[i];
    }
  }
  return no_zero_found;
}

// z = sum c[i] X[i], vector by vector as nvector_serial.c does (each element summed in the
// order i = 0, 1, ...): each pass is a loop the compiler vectorises.
// z = sum_i c[i] X[i] as nvector_serial.c computes it: z = c[0] X[0] (or z *= c[0], or nothing
// when X[0] is z and c[0] = 1), then z += c[i] X[i] for i = 1, 2, ... in turn. Here up to three
// terms are added per pass over z (the first pass also forms c[0] X[0]), so that z is loaded and
// stored once per pass rather than once per term; every element sees the same operations in
// the same order, so the result is the same to the last bit.
PARASIM_VECTOR_CLONES void AddTerms(sunindextype n, int count, const realtype* c, N_Vector* X,
                                    const realtype* first, realtype c_first, realtype* zd) {
  const realtype* a = Data(X[0]);
  const realtype ca = c[0];
  if (count == 1) {
    if (first) {
      for (sunindextype j = 0; j < n; ++j) zd[j] = c_first * first[j] + ca * a[j];
    } else {
      for (sunindextype j = 0; j < n; ++j) zd[j] += ca * a[j];
    }
    return;
  }
  const realtype* b = Data(X[1]);
  const realtype cb = c[1];
  if (count == 2) {
    if (first) {
      for (sunindextype j = 0; j < n; ++j) zd[j] = (c_first * first[j] + ca * a[j]) + cb * b[j];
    } else {
      for (sunindextype j = 0; j < n; ++j) zd[j] = (zd[j] + ca * a[j]) + cb * b[j];
    }
    return;
  }
  const realtype* d = Data(X[2]);
  const realtype cd = c[2];
  if (first) {
    for (sunindextype j = 0; j < n; ++j) {
      zd[j] = ((c_first * first[j] + ca * a[j]) + cb * b[j]) + cd * d[j];
    }
  } else {
    for (sunindextype j = 0; j < n; ++j) zd[j] = ((zd[j] + ca * a[j]) + cb * b[j]) + cd * d[j];
  }
}

PARASIM_VECTOR_CLONES int LinearCombination(int nvec, realtype* c, N_Vector* X, N_Vector z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    Scale(c[0], X[0], z);
    return 0;
  }
  if (nvec == 2) {
    LinearSum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  const sunindextype n = Length(z);
  realtype* zd = Data(z);
  bool aliased = false;  // a later term read after z changed: term by term, as the serial code
  for (int i = 1; i < nvec; ++i) aliased = aliased || X[i] == z;
  if (aliased) {
    if (X[0] != z || c[0] != 1.0) {
      const realtype c0 = c[0];
      const realtype* x0 = Data(X[0]);
      for (sunindextype j = 0; j < n; ++j) zd[j] = c0 * x0[j];
    }
    for (int i = 1; i < nvec; ++i) {
      const realtype ci = c[i];
      const realtype* xd = Data(X[i]);
      for (sunindextype j = 0; j < n; ++j) zd[j] += ci * xd[j];
    }
    return 0;
  }
  // The first pass forms c[0] X[0] too, unless z already is X[0] with c[0] = 1.
  const bool z_is_first_term = X[0] == z && c[0] == 1.0;
  const realtype* first = z_is_first_term ? nullptr : Data(X[0]);
  for (int i = 1; i < nvec; i += 3) {
    AddTerms(n, std::min(3, nvec - i), c + i, X + i, first, c[0], zd);
    first = nullptr;
  }
  return 0;
}

// Z[i] = a[i] x + Y[i].
PARASIM_VECTOR_CLONES int ScaleAddMulti(int nvec, realtype* a, N_Vector x, N_Vector* Y,
                                        N_Vector* Z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    LinearSum(a[0], x, 1.0, Y[0], Z[0]);
    return 0;
  }
  const sunindextype n = Length(x);
  const realtype* xd = Data(x);
  for (int i = 0; i < nvec; ++i) {
    const realtype* yd = Data(Y[i]);
    realtype* zd = Data(Z[i]);
    for (sunindextype j = 0; j < n; ++j) zd[j] = a[i] * xd[j] + yd[j];
  }
  return 0;
}

int DotProdMulti(int nvec, N_Vector x, N_Vector* Y, realtype* dot_products) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) dot_products[i] = DotProd(x, Y[i]);
  return 0;
}

int LinearSumVectorArray(int nvec, realtype a, N_Vector* X, realtype b, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) LinearSum(a, X[i], b, Y[i], Z[i]);
  return 0;
}

int ScaleVectorArray(int nvec, realtype* c, N_Vector* X, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) Scale(c[i], X[i], Z[i]);
  return 0;
}

int ConstVectorArray(int nvec, realtype c, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) Const(c, Z[i]);
  return 0;
}

int WrmsNormVectorArray(int nvec, N_Vector* X, N_Vector* W, realtype* norms) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) norms[i] = WrmsNorm(X[i], W[i]);
  return 0;
}

int WrmsNormMaskVectorArray(int nvec, N_Vector* X, N_Vector* W, N_Vector id, realtype* norms) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) norms[i] = WrmsNormMask(X[i], W[i], id);
  return 0;
}

}  // namespace

void InstallCompiledSerialOps(N_Vector v) {
  if (v == nullptr || v->ops == nullptr) return;  // the caller's allocation check reports it
  // SUNDIALS' own fused operations first (for those not replaced below).
  N_VEnableFusedOps_Serial(v, SUNTRUE);
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = LinearSum;
  ops->nvconst = Const;
  ops->nvprod = Prod;
  ops->nvdiv = Div;
  ops->nvscale = Scale;
  ops->nvabs = Abs;
  ops->nvinv = Inv;
  ops->nvaddconst = AddConst;
  ops->nvdotprod = DotProd;
  ops->nvmaxnorm = MaxNorm;
  ops->nvwrmsnorm = WrmsNorm;
  ops->nvwrmsnormmask = WrmsNormMask;
  ops->nvmin = Min;
  ops->nvwl2norm = WL2Norm;
  ops->nvl1norm = L1Norm;
  ops->nvcompare = Compare;
  ops->nvinvtest = InvTest;
  ops->nvlinearcombination = LinearCombination;
  ops->nvscaleaddmulti = ScaleAddMulti;
  ops->nvdotprodmulti = DotProdMulti;
  ops->nvlinearsumvectorarray = LinearSumVectorArray;
  ops->nvscalevectorarray = ScaleVectorArray;
  ops->nvconstvectorarray = ConstVectorArray;
  ops->nvwrmsnormvectorarray = WrmsNormVectorArray;
  ops->nvwrmsnormmaskvectorarray = WrmsNormMaskVectorArray;
  // The local reductions (what the norms above are made of, for packages that call them).
  ops->nvdotprodlocal = DotProd;
  ops->nvmaxnormlocal = MaxNorm;
  ops->nvminlocal = Min;
  ops->nvl1normlocal = L1Norm;
  ops->nvinvtestlocal = InvTest;
  ops->nvwsqrsumlocal = WSqrSum;
  ops->nvwsqrsummasklocal = WSqrSumMask;
}

}  // namespace parasim::solver
