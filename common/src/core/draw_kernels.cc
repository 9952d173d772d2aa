#include "draw_kernels.h"

#include "multiversion.h"

// SplitMix64 needs 64-bit multiplies: native with AVX-512DQ, three 32-bit ones with AVX2.
#define SKEIN_DRAW_CLONES SKEIN_INTEGER_CLONES

namespace skein::core::kernels {

SKEIN_DRAW_CLONES
void DrawIndices(StepKey key, const std::uint64_t* hash, int values, int begin, int end, int* out) {
  for (int c = begin; c < end; ++c) out[c] = ToIndex(DrawHashed(key, hash[c]), values);
}

SKEIN_DRAW_CLONES
void DrawBelow(StepKey key, const std::uint64_t* hash, std::uint64_t threshold, int begin, int end,
               std::uint8_t* out) {
  for (int c = begin; c < end; ++c) out[c] = (DrawHashed(key, hash[c]) >> 11) < threshold;
}

}  // namespace skein::core::kernels
