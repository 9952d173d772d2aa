#pragma once
/// @file
/// Counter-based random draws: every random choice in skein is a pure function of
/// (seed, step, stream, entity), so each process can draw its own part in any order with no shared
/// state, and a distributed run reproduces the reference simulator bit for bit.
///
/// Scheme: key = SplitMix64(SplitMix64(seed) ^ step); draw = SplitMix64(key ^ SplitMix64(stream<<56
/// ^ entity)). SplitMix64 is the finaliser of Steele, Lea & Flood (2014), a bijection on 64 bits
/// with full avalanche. Entities: an undirected link {a<b} is (a<<32)|b; a directed channel
/// j -> i is (j<<32)|i; an agent is its 0-based index; an initial-state component is
/// (agent<<8)|component. A uniform double is (draw>>11) * 2^-53 in [0, 1); an integer in {0..n-1}
/// is ((draw>>32) * n) >> 32 (bias below n * 2^-32).

#include <cstdint>

namespace skein::core {

/// Independent streams of draws. The numeric values are part of the reproducibility contract.
enum class DrawStream : std::uint64_t {
  kLinkSurvival = 1,    ///< is undirected link alive at this step
  kLinkTransition = 2,  ///< Gilbert–Elliott state change of a link at this step
  kChannelDelay = 3,    ///< tau_ji(t) of directed channel j -> i
  kInternalDelay = 4,   ///< tau_ii(t) of agent i
  kInitialState = 5,    ///< initial position/velocity components (step 0)
  kAlgorithm1 = 6,      ///< the paper's Algorithm 1 (analysis only)
  kMonteCarlo = 7,      ///< Lyapunov/mean-square Monte Carlo (analysis only)
};

constexpr std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// The per-step part of the counter, computed once per step and shared by all entities.
struct StepKey {
  std::uint64_t value;
};

constexpr StepKey MakeStepKey(std::uint64_t seed, std::int64_t step) {
  return StepKey{SplitMix64(SplitMix64(seed) ^ static_cast<std::uint64_t>(step))};
}

constexpr std::uint64_t Draw(StepKey key, DrawStream stream, std::uint64_t entity) {
  return SplitMix64(key.value ^ SplitMix64((static_cast<std::uint64_t>(stream) << 56) ^ entity));
}

/// The step-independent half of Draw(): precompute it once per entity.
constexpr std::uint64_t EntityHash(DrawStream stream, std::uint64_t entity) {
  return SplitMix64((static_cast<std::uint64_t>(stream) << 56) ^ entity);
}
/// Draw(key, stream, entity) == DrawHashed(key, EntityHash(stream, entity)).
constexpr std::uint64_t DrawHashed(StepKey key, std::uint64_t entity_hash) {
  return SplitMix64(key.value ^ entity_hash);
}

/// Uniform on [0, 1) with 53 random bits.
constexpr double ToUnit(std::uint64_t draw) { return static_cast<double>(draw >> 11) * 0x1.0p-53; }

/// Uniform on {0, ..., n-1}, n >= 1.
constexpr int ToIndex(std::uint64_t draw, int n) {
  return static_cast<int>(((draw >> 32) * static_cast<std::uint64_t>(n)) >> 32);
}

constexpr std::uint64_t LinkEntity(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(a < b ? a : b);
  const auto hi = static_cast<std::uint64_t>(a < b ? b : a);
  return (lo << 32) | hi;
}
constexpr std::uint64_t ChannelEntity(int from, int to) {
  return (static_cast<std::uint64_t>(from) << 32) | static_cast<std::uint64_t>(to);
}

}  // namespace skein::core
