#pragma once
/// @file
/// SKEIN_VECTOR_CLONES: build a hot loop for baseline x86-64, x86-64-v3 (AVX2) and x86-64-v4
/// (AVX-512), chosen at load time, with GCC's full vectoriser cost model. Elementwise IEEE
/// arithmetic gives the same bits at every width, and -ffp-contract=off (CMakeLists.txt) holds in
/// every clone, so no clone fuses a multiply-add. Elsewhere (other compilers, other CPUs) a plain
/// function.

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define SKEIN_VECTOR_CLONES \
  __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4"), \
                 optimize("vect-cost-model=dynamic")))
#else
#define SKEIN_VECTOR_CLONES
#endif
