#pragma once
/// @file
/// The network draws' inner loops over many entities, built for several x86-64 levels (function
/// multiversioning: baseline, AVX2, AVX-512, picked at load time). Each is the scalar expression
/// of random.h applied entity by entity; integer only, so every version gives the same bits.

#include <cstdint>

#include "skein/core/random.h"

namespace skein::core::kernels {

/// out[c] = ToIndex(DrawHashed(key, hash[c]), values) for c in [begin, end).
void DrawIndices(StepKey key, const std::uint64_t* hash, int values, int begin, int end, int* out);

/// out[c] = (DrawHashed(key, hash[c]) >> 11) < threshold for c in [begin, end).
void DrawBelow(StepKey key, const std::uint64_t* hash, std::uint64_t threshold, int begin, int end,
               std::uint8_t* out);

}  // namespace skein::core::kernels
