#pragma once
/// @file
/// The simulator's inner loops over agents: error terms, feedforward, and Eq. 12 + Eq. 1 with error
/// terms shared per (agent, delay). Built for several x86-64 levels (multiversion.h); the three
/// axes go through one 4-lane vector, lane by lane the same IEEE operations as controller.h and
/// ReferenceModel, so every build gives the bits of AgentController.

#include <cstdint>

#include "skein/core/controller.h"

namespace skein::core::kernels {

/// x, y, z and a zero lane, 32-byte aligned: an error term or a feedforward that one aligned load
/// puts into a vector, always within one cache line.
struct alignas(32) PaddedVec3 {
  double v[4] = {0.0, 0.0, 0.0, 0.0};
  Vec3 vec3() const { return {v[0], v[1], v[2]}; }
};
inline PaddedVec3 Pad(const Vec3& a) { return {{a[0], a[1], a[2], 0.0}}; }

/// What one step's update reads and writes; every array is indexed as in SimulatorEngine.
struct ConsensusStep {
  // The graph: adjacency of agent i is [adjacency_offset[i], adjacency_offset[i + 1]).
  const int* adjacency_offset = nullptr;
  const int* neighbour = nullptr;          // j per adjacency entry
  const int* neighbour_edge = nullptr;     // undirected edge {i, j} per adjacency entry
  const int* neighbour_channel = nullptr;  // channel j -> i per adjacency entry
  // The network of step t.
  const std::uint8_t* link_alive = nullptr;  // per edge
  const int* internal_delay = nullptr;       // tau_ii(t) per agent
  const int* channel_delay = nullptr;        // tau_ji(t) per channel
  // Per delay l = 0..tau_max: is xi(t - l) held, its error terms, and r(t - l) (compensated) or
  // r(t) (not) for a self sample that is not held.
  unsigned tau_max = 0;
  const std::uint8_t* held = nullptr;
  // Per delay l, the shared error terms of every agent; if nullptr (per-neighbour mode, without
  // compensation), each is made from states[l] and ref_now where it is read.
  const PaddedVec3* const* error_terms = nullptr;
  const AgentState* const* states = nullptr;
  const Reference* ref_now = nullptr;
  const Reference* const* self_refs = nullptr;
  Gains gains{};
  double sigma_s = 0.0;
  const PaddedVec3* feedforward = nullptr;  // kappa Delta r_iv(t)
  const AgentState* xi = nullptr;           // xi(t)
  AgentState* xi_next = nullptr;            // xi(t + 1), written
  Vec3* inputs = nullptr;                   // u(t), written
  // With delay compensation: s(xi(t + 1), r(t + 1)) is written here (else nullptr).
  const Reference* ref_next = nullptr;
  PaddedVec3* error_terms_next = nullptr;
};

/// out[j] = CalcErrorTerm(gains, xi[j], r[j]) for j in [begin, end).
void CalcErrorTerms(Gains gains, const AgentState* xi, const Reference* r, int begin, int end,
                    PaddedVec3* out);

/// out[i] = kappa Delta r_iv = (next[i].vel - now[i].vel) / sigma (ReferenceModel::Feedforward)
/// for i in [begin, end).
void CalcFeedforward(double sigma_s, const Reference* now, const Reference* next, int begin,
                     int end, PaddedVec3* out);

/// u_i = kappa Delta r_iv - s_i + sum_j w_ij (s_j - s_i) and xi_i(t + 1) for agents [begin, end).
void UpdateAgents(const ConsensusStep& step, int begin, int end);

}  // namespace skein::core::kernels
