// PARASIM_VECTOR_CLONES: compiles a hot function twice, for AVX2 and for the baseline x86-64
// (SSE2), and lets the dynamic loader pick the one the CPU runs (GCC's target_clones, resolved
// once through an IFUNC). Given to the dense solver's kernels, the serial vector's element-wise
// operations and the SM1/SM2 model evaluations: on IDA's 14-46 component systems and the models'
// 3-vector algebra the wider registers and three-operand instructions save a tenth to a half of
// their instructions.
//
// Results do not depend on the clone taken. Without -ffast-math GCC never reorders or
// reassociates floating-point operations, whatever the target: its vectoriser only groups
// independent operations of the same kind, and it does not vectorise floating-point reductions
// at all. AVX2 alone does not let GCC contract a multiply and an add into an FMA (that needs
// -mfma, which is not asked for; the objects hold no vfmadd). Eigen chooses its packet types from
// preprocessor macros (__AVX__ and the like) that target_clones does not set, so both clones run
// the same Eigen code. The ARD time histories are byte-identical with and without the clones.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define PARASIM_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define PARASIM_VECTOR_CLONES
#endif
