#pragma once
/// @file
/// Function multiversioning for the hot loops over agents and entities: each is built for baseline
/// x86-64 and for wider vectors, with GCC's full vectoriser cost model (-O2 vectorises only the
/// trivial loops), and the loader picks the best one for the CPU. Elsewhere (other compilers,
/// other CPUs) they are plain functions.
/// - SKEIN_FLOAT_CLONES: baseline, AVX2, AVX-512F, none of them with FMA. Elementwise IEEE
///   arithmetic gives the same bits at every width, but GCC 12's SLP vectoriser fused an
///   add/subtract pattern (vfmsubadd) in the x86-64-v3 clone despite -ffp-contract=off, so the
///   floating-point clones name ISAs without FMA (SimulatorTest.EqualsAPlainStepBitForBit caught
///   it).
/// - SKEIN_INTEGER_CLONES: baseline, x86-64-v3, x86-64-v4 (AVX-512DQ has the 64-bit multiply that
///   SplitMix64 needs); integer only, so every clone gives the same bits.

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define SKEIN_FLOAT_CLONES                                    \
  __attribute__((target_clones("default", "avx2", "avx512f"), \
                 optimize("vect-cost-model=dynamic", "fp-contract=off")))
#define SKEIN_INTEGER_CLONES                                                   \
  __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4"), \
                 optimize("vect-cost-model=dynamic")))
#else
#define SKEIN_FLOAT_CLONES
#define SKEIN_INTEGER_CLONES
#endif
