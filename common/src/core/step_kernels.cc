#include "step_kernels.h"

#include <cstring>

#include "multiversion.h"

// Lanes never cross a call boundary (the helpers are always inlined), so the vector ABI that
// -Wpsabi warns of never applies.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace skein::core::kernels {
namespace {

// Four doubles: x, y, z and a fourth lane (zero, or unused where a comment says so). One AVX
// register, or two SSE2 ones in the baseline build.
using Lanes = double __attribute__((vector_size(32)));
using Mask = std::int64_t __attribute__((vector_size(32)));

[[gnu::always_inline]] inline Lanes Load(const Vec3& v) { return Lanes{v[0], v[1], v[2], 0.0}; }
[[gnu::always_inline]] inline Lanes LoadLanes(const double* p) {
  Lanes x;
  std::memcpy(&x, p, sizeof(Lanes));
  return x;
}
[[gnu::always_inline]] inline void StoreLanes(Lanes x, double* p) {
  std::memcpy(p, &x, sizeof(Lanes));
}
[[gnu::always_inline]] inline Lanes Load(const PaddedVec3& v) {
  Lanes x;
  std::memcpy(&x, v.v, sizeof(Lanes));
  return x;
}
[[gnu::always_inline]] inline void Store(Lanes x, Vec3* out) {
  (*out)[0] = x[0];
  (*out)[1] = x[1];
  (*out)[2] = x[2];
}
// The zero lane stays zero: every caller's lane 3 is 0 op 0.
[[gnu::always_inline]] inline void Store(Lanes x, PaddedVec3* out) {
  std::memcpy(out->v, &x, sizeof(Lanes));
}

}  // namespace

// Per agent, four lanes from memory at once: [x y z v_x] at the position and [v_x v_y v_z, the
// next agent's x] at the velocity, so lane 3 of each product is another number (finite, unused),
// set to zero before the store. The last agent of the range reads nothing past its own struct.
SKEIN_FLOAT_CLONES
void CalcErrorTerms(Gains gains, const AgentState* __restrict xi, const Reference* __restrict r,
                    int begin, int end, PaddedVec3* __restrict out) {
  static_assert(sizeof(AgentState) == 6 * sizeof(double) &&
                sizeof(Reference) == sizeof(AgentState));
  static_assert(sizeof(PaddedVec3) == sizeof(Lanes));
  const Lanes k1 = {gains.k1, gains.k1, gains.k1, gains.k1};
  const Lanes k2 = {gains.k2, gains.k2, gains.k2, gains.k2};
  const Mask kXyz = {-1, -1, -1, 0};  // lane 3 to +0.0
  int j = begin;
  for (; j + 1 < end; ++j) {
    const double* x = xi[j].pos.data();
    const double* q = r[j].pos.data();
    const Lanes term =
        k1 * (LoadLanes(x) - LoadLanes(q)) + k2 * (LoadLanes(x + 3) - LoadLanes(q + 3));
    Store(reinterpret_cast<Lanes>(reinterpret_cast<Mask>(term) & kXyz), &out[j]);
  }
  if (j < end) {
    Store(k1 * (Load(xi[j].pos) - Load(r[j].pos)) + k2 * (Load(xi[j].vel) - Load(r[j].vel)),
          &out[j]);
  }
}

SKEIN_FLOAT_CLONES
void CalcFeedforward(double sigma_s, const Reference* __restrict now,
                     const Reference* __restrict next, int begin, int end,
                     PaddedVec3* __restrict out) {
  const Lanes sigma = {sigma_s, sigma_s, sigma_s, sigma_s};
  for (int i = begin; i < end; ++i) Store((Load(next[i].vel) - Load(now[i].vel)) / sigma, &out[i]);
}

namespace {

// The error term of sample xi_j(t - l), made here against r_j(t) (the per-neighbour mode, without
// delay compensation): four-double loads inside the structs, lane 3 unused.
[[gnu::always_inline]] inline Lanes MakeTerm(const ConsensusStep& s, unsigned l, int j) {
  const Lanes k1 = {s.gains.k1, s.gains.k1, s.gains.k1, s.gains.k1};
  const Lanes k2 = {s.gains.k2, s.gains.k2, s.gains.k2, s.gains.k2};
  const double* x = s.states[l][j].pos.data();
  const double* q = s.ref_now[j].pos.data();
  const Lanes x_tail = LoadLanes(x + 2), q_tail = LoadLanes(q + 2);
  const Lanes vel = __builtin_shufflevector(x_tail, x_tail, 1, 2, 3, 3);
  const Lanes ref_vel = __builtin_shufflevector(q_tail, q_tail, 1, 2, 3, 3);
  return k1 * (LoadLanes(x) - LoadLanes(q)) + k2 * (vel - ref_vel);
}

// s_i(t): agent i's own sample xi_i(t - tau_ii), its error term; a sample that is not held counts
// as the zero state (as the agents' StateHistory does). kShared: the term is in error_terms.
template <bool kShared>
[[gnu::always_inline]] inline Lanes SelfTerm(const ConsensusStep& s, int i) {
  const auto tau_ii = static_cast<unsigned>(s.internal_delay[i]);
  if (tau_ii <= s.tau_max && s.held[tau_ii] != 0) {
    if constexpr (kShared) {
      return Load(s.error_terms[tau_ii][i]);
    } else {
      return MakeTerm(s, tau_ii, i);
    }
  }
  return Load(
      CalcErrorTerm(s.gains, AgentState{}, s.self_refs[tau_ii <= s.tau_max ? tau_ii : 0][i]));
}

// AddConsensusTerm for adjacency entry k of an agent with error term s_i: u + (s_j - s_i) where
// w_ij (alive and held), else u unchanged (a select on the bits, never an addition of zero, and
// never a branch on w_ij).
template <bool kShared>
[[gnu::always_inline]] inline Lanes AddNeighbour(const ConsensusStep& s, int k, Lanes s_i,
                                                 Lanes u) {
  const auto tau_ji = static_cast<unsigned>(s.channel_delay[s.neighbour_channel[k]]);
  const unsigned in_range = tau_ji <= s.tau_max ? 1U : 0U;
  const unsigned l = in_range != 0 ? tau_ji : 0U;
  const std::int64_t w_ij = in_range & s.held[l] & s.link_alive[s.neighbour_edge[k]];
  const Mask keep_sum = Mask{} - w_ij;
  Lanes s_j;
  if constexpr (kShared) {
    s_j = Load(s.error_terms[l][s.neighbour[k]]);
  } else {
    s_j = MakeTerm(s, l, s.neighbour[k]);
  }
  const Lanes sum = u + (s_j - s_i);
  return keep_sum ? sum : u;
}

// u_i(t) is known: store it, xi_i(t + 1) (StepModel, Eq. 1) and, with compensation, its error term.
[[gnu::always_inline]] inline void Finish(const ConsensusStep& s, int i, Lanes u) {
  const Lanes sigma = {s.sigma_s, s.sigma_s, s.sigma_s, s.sigma_s};
  Store(u, &s.inputs[i]);
  // Two loads inside xi_i: [x y z v_x] and [z v_x v_y v_z]; lane 3 of each result is unused.
  const double* x = s.xi[i].pos.data();
  const Lanes pos = LoadLanes(x), tail = LoadLanes(x + 2);
  const Lanes vel = __builtin_shufflevector(tail, tail, 1, 2, 3, 3);
  const Lanes pos_next = pos + sigma * vel, vel_next = vel + sigma * u;
  AgentState& next = s.xi_next[i];
  StoreLanes(__builtin_shufflevector(pos_next, vel_next, 0, 1, 2, 4), next.pos.data());
  next.vel[1] = vel_next[1];
  next.vel[2] = vel_next[2];
  if (s.error_terms_next != nullptr) {
    s.error_terms_next[i] = Pad(CalcErrorTerm(s.gains, next, s.ref_next[i]));
  }
}

template <bool kShared>
[[gnu::always_inline]] inline void UpdateAgentsImpl(const ConsensusStep& s, int begin, int end) {
  int i = begin;
  // Two agents of equal degree at a time, their neighbours interleaved: two independent chains
  // of selects for the out-of-order core. Each agent's own order is unchanged.
  for (; i + 2 <= end; i += 2) {
    const int a0 = s.adjacency_offset[i], b0 = s.adjacency_offset[i + 1],
              b1 = s.adjacency_offset[i + 2];
    const Lanes s_a = SelfTerm<kShared>(s, i), s_b = SelfTerm<kShared>(s, i + 1);
    // StartControlInput: u = kappa Delta r_iv - s_i.
    Lanes u_a = Load(s.feedforward[i]) - s_a, u_b = Load(s.feedforward[i + 1]) - s_b;
    if (b0 - a0 == b1 - b0) {
      for (int m = 0; m < b0 - a0; ++m) {
        u_a = AddNeighbour<kShared>(s, a0 + m, s_a, u_a);
        u_b = AddNeighbour<kShared>(s, b0 + m, s_b, u_b);
      }
    } else {
      for (int k = a0; k < b0; ++k) u_a = AddNeighbour<kShared>(s, k, s_a, u_a);
      for (int k = b0; k < b1; ++k) u_b = AddNeighbour<kShared>(s, k, s_b, u_b);
    }
    Finish(s, i, u_a);
    Finish(s, i + 1, u_b);
  }
  for (; i < end; ++i) {
    const Lanes s_i = SelfTerm<kShared>(s, i);
    Lanes u = Load(s.feedforward[i]) - s_i;
    for (int k = s.adjacency_offset[i]; k < s.adjacency_offset[i + 1]; ++k) {
      u = AddNeighbour<kShared>(s, k, s_i, u);
    }
    Finish(s, i, u);
  }
}

}  // namespace

SKEIN_FLOAT_CLONES
void UpdateAgents(const ConsensusStep& step, int begin, int end) {
  const ConsensusStep s = step;  // locals: no store below can alias the tables
  if (s.error_terms != nullptr) {
    UpdateAgentsImpl<true>(s, begin, end);
  } else {
    UpdateAgentsImpl<false>(s, begin, end);
  }
}

}  // namespace skein::core::kernels
