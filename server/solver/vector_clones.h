// PARASIM_VECTOR_CLONES: compiles a loop kernel twice, for AVX2 and for the baseline x86-64
// (SSE2), and lets the dynamic loader pick the one the CPU runs (GCC's target_clones, resolved
// once through an IFUNC). IDA's vectors and matrices here have 14-46 components: the wider
// registers halve the instructions of their element-wise loops.
//
// Results do not depend on the clone taken. The kernels given this attribute are element-wise
// loops whose every element sees the same operations in the same order at any vector width,
// and AVX2 alone does not let GCC contract a multiply and an add into an FMA (that needs -mfma,
// which is not asked for); floating-point reductions are not vectorised at all without
// -ffast-math.
//
// Not in sanitizer builds: the IFUNC resolver runs while the dynamic loader relocates, before a
// sanitizer's runtime is up, and its instrumented code crashes there.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(__SANITIZE_THREAD__) && !defined(__SANITIZE_ADDRESS__)
#define PARASIM_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define PARASIM_VECTOR_CLONES
#endif
