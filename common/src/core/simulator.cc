#include "skein/core/simulator.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "multiversion.h"
#include "skein/core/random.h"
#include "skein/core/worker_pool.h"

namespace skein::core {

std::vector<AgentState> MakeInitialStates(const SwarmSpec& spec) {
  std::vector<AgentState> out(spec.num_agents);
  const InitialStateSpec& init = spec.initial;
  if (init.kind == InitialStateSpec::Kind::kExplicit) {
    for (int i = 0; i < spec.num_agents; ++i) {
      out[i].pos = init.positions[i];
      if (!init.velocities.empty()) out[i].vel = init.velocities[i];
    }
    return out;
  }
  const StepKey key = MakeStepKey(spec.seed, 0);
  for (int i = 0; i < spec.num_agents; ++i) {
    for (int a = 0; a < 3; ++a) {
      const auto entity = (static_cast<std::uint64_t>(i) << 8);
      const double up = ToUnit(Draw(key, DrawStream::kInitialState, entity | a));
      const double uv = ToUnit(Draw(key, DrawStream::kInitialState, entity | (a + 3)));
      out[i].pos[a] = (2.0 * up - 1.0) * init.position_range_m;
      out[i].vel[a] = (2.0 * uv - 1.0) * init.velocity_range_mps;
    }
  }
  return out;
}

// The 4-lane helpers below pass vectors by value; they have internal linkage, so the AVX argument
// ABI that -Wpsabi warns about never crosses a library boundary.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace {

// An error term (or a control input) as one 4-lane vector: the three axes and an unused lane 3
// (zero), so that the consensus loop does each neighbour's three axes with one subtract, one add
// and one select. Each lane is the scalar IEEE operation of controller.h, so the same bits.
using Lanes = double __attribute__((vector_size(32)));
using LaneMask = std::int64_t __attribute__((vector_size(32)));
struct alignas(32) Term {
  Lanes v;
};

inline Term ToTerm(const Vec3& s) { return Term{Lanes{s[0], s[1], s[2], 0.0}}; }

// CalcErrorTerm (controller.h) lane by lane.
inline Term CalcErrorTermLanes(const Gains& k, const AgentState& xi, const Reference& r) {
  const Lanes pos{xi.pos[0], xi.pos[1], xi.pos[2], 0.0};
  const Lanes vel{xi.vel[0], xi.vel[1], xi.vel[2], 0.0};
  const Lanes rpos{r.pos[0], r.pos[1], r.pos[2], 0.0};
  const Lanes rvel{r.vel[0], r.vel[1], r.vel[2], 0.0};
  return Term{k.k1 * (pos - rpos) + k.k2 * (vel - rvel)};
}

// AddConsensusTerm (controller.h) with the select done on the bits, so that the compiler cannot
// turn it into a branch on w_ij: the same result, u + (s_j - s_i) if w_ij else u unchanged.
// keep_sum is all ones (w_ij = 1) or all zeros in every lane.
inline Lanes AddConsensusTermBranchless(Lanes s_i, Lanes s_j, LaneMask keep_sum, Lanes u) {
  const Lanes sum = u + (s_j - s_i);
  const LaneMask bits =
      (std::bit_cast<LaneMask>(sum) & keep_sum) | (std::bit_cast<LaneMask>(u) & ~keep_sum);
  return std::bit_cast<Lanes>(bits);
}

// out[j] = CalcErrorTerm(gains, xi[j], r[j]) for j in [begin, end).
SKEIN_FLOAT_CLONES
void CalcErrorTerms(Gains gains, const AgentState* xi, const Reference* r, int begin, int end,
                    Term* out) {
  for (int j = begin; j < end; ++j) out[j] = CalcErrorTermLanes(gains, xi[j], r[j]);
}

// out[i] = kappa Delta r_iv = (next[i].vel - now[i].vel) / sigma (ReferenceModel::Feedforward).
SKEIN_FLOAT_CLONES
void CalcFeedforward(double sigma_s, const Reference* now, const Reference* next, int begin,
                     int end, Vec3* out) {
  for (int i = begin; i < end; ++i) {
    const double f_x = (next[i].vel[0] - now[i].vel[0]) / sigma_s;
    const double f_y = (next[i].vel[1] - now[i].vel[1]) / sigma_s;
    const double f_z = (next[i].vel[2] - now[i].vel[2]) / sigma_s;
    out[i][0] = f_x;
    out[i][1] = f_y;
    out[i][2] = f_z;
  }
}

// What the update loop reads and writes for one replica and step (SimulatorEngine::Update).
struct UpdateContext {
  bool compensated = false;
  Gains gains;
  double sigma_s = 0.0;
  const std::uint8_t* alive = nullptr;
  const int* internal_delay = nullptr;
  const int* channel_delay = nullptr;
  const Reference* ref_now = nullptr;   // r(t)
  const Reference* ref_next = nullptr;  // r(t + 1)
  const Vec3* ff_now = nullptr;
  const int* adj = nullptr;
  const int* adj_edge = nullptr;
  const int* adj_channel = nullptr;
  const Topology* topology = nullptr;
  // The reference ring (SimulatorEngine::RefsAt) and t, for r(t - tau) at any tau.
  const std::vector<Reference>* ref_ring = nullptr;
  std::int64_t ref_ring_size = 0;
  std::int64_t t = 0;
  // Per delay l = 0..tau_max: xi(t - l), r(t - l), the error terms (shared only), held or not.
  const AgentState* const* xi_at = nullptr;
  const Reference* const* ref_at = nullptr;
  const Term* const* err_at = nullptr;
  const std::uint8_t* valid = nullptr;
  unsigned tau_max = 0;
  const AgentState* xi = nullptr;
  AgentState* xi_next = nullptr;
  Term* err_next = nullptr;  // shared and compensated: s(xi(t + 1), r(t + 1))
  Vec3* inputs = nullptr;
  bool prefetch = false;  // prefetch the neighbours' terms (SimulatorEngine::scattered_)
};

// r_i(t - tau) as SimulatorEngine::RefsAt(t - tau)[i].
inline const Reference& RefAtDelay(const UpdateContext& c, int tau, int i) {
  const std::int64_t n = c.ref_ring_size;
  return c.ref_ring[static_cast<std::size_t>(((c.t - tau) % n + n) % n)][i];
}

// How far ahead UpdateRange prefetches the neighbours' error terms (a few hundred cycles of work).
constexpr int kPrefetchAgents = 4;

// u(t) (Eq. 12) and xi(t + 1) (Eq. 1) for agents [i0, i1). kShared: error terms from c.err_at,
// else made here per sample against r_j(t - l) (compensated) or r_j(t).
template <bool kShared, bool kPrefetch>
__attribute__((always_inline)) inline void UpdateRange(const UpdateContext& c, int i0, int i1) {
  const bool compensated = c.compensated;
  const Gains gains = c.gains;
  const unsigned tau_max = c.tau_max;
  const std::uint8_t* valid = c.valid;
  // The error term of sample xi_j(t - l): shared, or made here.
  const auto term = [&](int l, int j) -> Lanes {
    if constexpr (kShared) {
      return c.err_at[l][j].v;
    } else {
      const Reference& r = compensated ? c.ref_at[l][j] : c.ref_now[j];
      return CalcErrorTermLanes(gains, c.xi_at[l][j], r).v;
    }
  };
  const Topology& topology = *c.topology;
  for (int i = i0; i < i1; ++i) {
    if constexpr (kShared && kPrefetch) {
      // On a graph without locality (random regular) the neighbours' terms are scattered over
      // tau_m + 1 arrays larger than L2: ask for those of agent i + kPrefetchAgents now.
      if (i + kPrefetchAgents < i1) {
        const int ip = i + kPrefetchAgents;
        const int kp1 = topology.adjacency_offset(ip + 1);
        for (int k = topology.adjacency_offset(ip); k < kp1; ++k) {
          const auto tau = static_cast<unsigned>(c.channel_delay[c.adj_channel[k]]);
          __builtin_prefetch(&c.err_at[tau <= tau_max ? tau : 0U][c.adj[k]]);
        }
      }
    }
    const int tau_ii = c.internal_delay[i];
    const bool self_held = static_cast<unsigned>(tau_ii) <= tau_max && valid[tau_ii] != 0;
    // A sample that is not held counts as the zero state (as the agents' StateHistory does).
    const Lanes s_i =
        self_held ? term(tau_ii, i)
                  : CalcErrorTermLanes(gains, AgentState{},
                                       compensated ? RefAtDelay(c, tau_ii, i) : c.ref_now[i])
                        .v;
    // StartControlInput (controller.h) lane by lane.
    Lanes u = ToTerm(c.ff_now[i]).v - s_i;
    const int k0 = topology.adjacency_offset(i), k1 = topology.adjacency_offset(i + 1);
    for (int k = k0; k < k1; ++k) {
      const int j = c.adj[k];
      const auto tau_ji = static_cast<unsigned>(c.channel_delay[c.adj_channel[k]]);
      const unsigned in_range = tau_ji <= tau_max ? 1U : 0U;
      const unsigned l = in_range != 0 ? tau_ji : 0U;
      // w_ij: alive and held. Bitwise, not &&: alive is a coin flip per step, and a branch on it
      // would mispredict about a third of the time.
      const auto w_ij =
          static_cast<std::int64_t>((in_range & valid[l] & c.alive[c.adj_edge[k]]) != 0);
      const std::int64_t keep = std::int64_t{0} - w_ij;
      u = AddConsensusTermBranchless(s_i, term(static_cast<int>(l), j), LaneMask{} + keep, u);
    }
    const Vec3 u_i{u[0], u[1], u[2]};
    c.inputs[i] = u_i;
    c.xi_next[i] = StepModel(c.xi[i], u_i, c.sigma_s);
    if constexpr (kShared) {
      if (compensated) c.err_next[i] = CalcErrorTermLanes(gains, c.xi_next[i], c.ref_next[i]);
    }
  }
}

SKEIN_FLOAT_CLONES
void UpdateRangeShared(const UpdateContext& c, int i0, int i1) {
  if (c.prefetch) {
    UpdateRange<true, true>(c, i0, i1);
  } else {
    UpdateRange<true, false>(c, i0, i1);
  }
}
SKEIN_FLOAT_CLONES
void UpdateRangePerSample(const UpdateContext& c, int i0, int i1) {
  UpdateRange<false, false>(c, i0, i1);
}

}  // namespace

namespace detail {

// The state shared by all replicas (spec, topology, adjacency tables, references) and, per
// replica, its network draws, state history and error terms.
class SimulatorEngine {
 public:
  SimulatorEngine(const SwarmSpec& spec, const std::vector<std::uint64_t>& seeds,
                  const SimulatorOptions& options);

  const Topology& topology() const { return topology_; }
  std::int64_t step() const { return step_; }
  int replicas() const { return static_cast<int>(replicas_.size()); }
  const std::vector<AgentState>& states(int r) const {
    return replicas_[r].ring[StateHistory::SlotIndex(step_, tau_m_)];
  }
  const std::vector<Reference>& refs() const { return RefsAt(step_); }
  std::span<const StepView> Step();

 private:
  struct Replica {
    Replica(const SwarmSpec& spec, const Topology& topology, std::uint64_t seed)
        : network(spec, topology, seed) {}
    NetworkProcess network;
    // xi(s) for s in [t - tau_m - 1, t + 1]: ring[SlotIndex(s)] holds every agent of one step.
    std::vector<std::vector<AgentState>> ring;
    std::vector<std::int64_t> ring_step;
    // Error terms: with compensation s(xi(s), r(s)) per ring slot; without, s(xi(t - l), r(t))
    // for l = 0..tau_m (remade each step). Empty if the step computes them per neighbour.
    std::vector<std::vector<Term>> err;
    std::vector<Vec3> inputs;
    NetworkRealization realization;
  };

  const std::vector<Reference>& RefsAt(std::int64_t step) const {
    const auto n = static_cast<std::int64_t>(ref_ring_.size());
    return ref_ring_[static_cast<std::size_t>((step % n + n) % n)];
  }
  std::vector<Reference>& RefSlot(std::int64_t step) {
    return const_cast<std::vector<Reference>&>(RefsAt(step));
  }
  std::size_t Slot(std::int64_t step) const { return StateHistory::SlotIndex(step, tau_m_); }
  int PartBegin(int part) const {
    return static_cast<int>(static_cast<std::int64_t>(topology_.num_agents()) * part / parts_);
  }
  void DrawAndPrepare(Replica& rep, int part);
  template <bool kShared>
  void Update(Replica& rep, int part);
  void RunTask(int task, int phase);

  SwarmSpec spec_;
  Topology topology_;
  ReferenceModel reference_;
  int tau_m_;
  bool compensated_;
  bool shared_terms_;  // error terms computed once per (agent, delay), else per neighbour
  // Neighbours far apart in index (mean |i - j| > kLocalSpan), so that the update loop's reads of
  // their terms miss the cache and are worth prefetching (a random graph, not a ring).
  bool scattered_ = false;
  static constexpr double kLocalSpan = 64.0;
  std::int64_t step_ = 0;
  std::vector<std::vector<Reference>> ref_ring_;  // r(s) for s in [t - tau_m - 1, t + 1]
  std::vector<Vec3> ff_ring_[2];  // kappa Delta r_v(s) for s = t (slot t & 1) and t + 1
  std::vector<int> adj_channel_;  // channel id j -> i per adjacency entry of i, in adjacency order
  std::vector<Replica> replicas_;
  std::vector<StepView> views_;
  int parts_ = 1;  // agent parts per replica
  std::unique_ptr<WorkerPool> pool_;
};

SimulatorEngine::SimulatorEngine(const SwarmSpec& spec, const std::vector<std::uint64_t>& seeds,
                                 const SimulatorOptions& options)
    : spec_(spec),
      topology_(spec.num_agents, spec.edges),
      reference_(spec_),
      tau_m_(spec.tau_m()),
      compensated_(spec.delay_compensated),
      ref_ring_(static_cast<std::size_t>(spec.tau_m()) + 3) {
  const int n = topology_.num_agents();
  adj_channel_.reserve(2 * static_cast<std::size_t>(topology_.num_edges()));
  for (int i = 0; i < n; ++i) {
    const int* nb = topology_.neighbours_begin(i);
    const int* ne = topology_.neighbour_edges_begin(i);
    for (int k = 0; k < topology_.degree(i); ++k) {
      adj_channel_.push_back(Topology::ChannelId(ne[k], nb[k], i));
    }
  }
  double span = 0.0;
  for (int i = 0; i < n; ++i) {
    const int* nb = topology_.neighbours_begin(i);
    for (int k = 0; k < topology_.degree(i); ++k) span += std::abs(nb[k] - i);
  }
  scattered_ =
      !adj_channel_.empty() && span / static_cast<double>(adj_channel_.size()) > kLocalSpan;
  for (std::int64_t s = -tau_m_; s <= 1; ++s) reference_.FillAll(s, &RefSlot(s));
  for (std::vector<Reference>& slot : ref_ring_) slot.resize(n);
  for (std::vector<Vec3>& slot : ff_ring_) slot.resize(n);
  CalcFeedforward(spec_.sigma_s, RefsAt(0).data(), RefsAt(1).data(), 0, n, ff_ring_[0].data());
  // Shared terms cost tau_m + 1 error terms per agent and step without compensation (one with),
  // per-neighbour terms 1 + degree: take the cheaper.
  const double mean_degree = n > 0 ? 2.0 * topology_.num_edges() / n : 0.0;
  shared_terms_ = compensated_ || tau_m_ + 1 <= mean_degree + 1.0;

  const std::size_t slots = static_cast<std::size_t>(tau_m_) + 2;
  replicas_.reserve(seeds.size());
  for (const std::uint64_t seed : seeds) {
    SwarmSpec rs = spec_;
    rs.seed = seed;
    Replica& rep = replicas_.emplace_back(rs, topology_, seed);
    const std::vector<AgentState> initial = MakeInitialStates(rs);
    rep.ring.assign(slots, initial);
    rep.ring_step.resize(slots);
    for (std::size_t k = 0; k < slots; ++k) {
      const std::int64_t s = -static_cast<std::int64_t>(k);  // steps 0, -1, ..., -(tau_m + 1)
      rep.ring_step[Slot(s)] = s;
    }
    if (shared_terms_) {
      rep.err.assign(compensated_ ? slots : slots - 1, std::vector<Term>(n));
    }
    if (compensated_) {
      // s(xi(s), r(s)) for the steps a delay can reach (s >= -tau_m).
      for (std::int64_t s = -tau_m_; s <= 0; ++s) {
        const std::vector<Reference>& r = RefsAt(s);
        for (int i = 0; i < n; ++i) {
          rep.err[Slot(s)][i] = CalcErrorTermLanes(spec_.gains, rep.ring[Slot(s)][i], r[i]);
        }
      }
    }
    rep.inputs.resize(n);
  }
  views_.resize(replicas_.size());
  for (std::size_t r = 0; r < replicas_.size(); ++r) {
    views_[r].topology = &topology_;
    views_[r].network = &replicas_[r].realization;
  }
  const int threads = ResolveThreads(options.threads);
  const int max_parts = std::max(1, n / SimulatorOptions::kMinAgentsPerPart);
  parts_ = replicas() >= threads ? 1 : std::min(threads, max_parts);
  const int tasks = replicas() * parts_;
  if (std::min(threads, tasks) > 1) pool_ = std::make_unique<WorkerPool>(std::min(threads, tasks));
}

// Phase 1 of a step for agents [PartBegin(part), PartBegin(part + 1)): their part of the network
// draws and, without compensation, their error terms s(xi_j(t - l), r_j(t)).
void SimulatorEngine::DrawAndPrepare(Replica& rep, int part) {
  rep.network.DrawPart(part, parts_, &rep.realization);
  if (!shared_terms_ || compensated_) return;
  const std::int64_t t = step_;
  const Reference* ref_now = RefsAt(t).data();
  const Gains gains = spec_.gains;
  const int i0 = PartBegin(part), i1 = PartBegin(part + 1);
  for (int l = 0; l <= tau_m_; ++l) {
    const std::size_t slot = Slot(t - l);
    Term* out = rep.err[l].data();
    if (rep.ring_step[slot] != t - l) {  // not held (never, with the constant initial function)
      for (int j = i0; j < i1; ++j) out[j] = CalcErrorTermLanes(gains, AgentState{}, ref_now[j]);
      continue;
    }
    CalcErrorTerms(gains, rep.ring[slot].data(), ref_now, i0, i1, out);
  }
}

// Phase 2 for agents [PartBegin(part), PartBegin(part + 1)): u(t) from the drawn network (Eq. 12)
// and xi(t + 1) (Eq. 1); replica 0 also fills its agents' r(t + 2), which no replica reads during
// this step. kShared: error terms from rep.err, else made here per sample.
template <bool kShared>
void SimulatorEngine::Update(Replica& rep, int part) {
  const std::int64_t t = step_;
  UpdateContext c;
  c.compensated = compensated_;
  c.gains = spec_.gains;
  c.sigma_s = spec_.sigma_s;
  c.alive = rep.realization.link_alive.data();
  c.internal_delay = rep.realization.internal_delay.data();
  c.channel_delay = rep.realization.channel_delay.data();
  c.ref_now = RefsAt(t).data();
  c.ref_next = RefsAt(t + 1).data();
  c.ff_now = ff_ring_[t & 1].data();
  c.adj = topology_.neighbours_begin(0);
  c.adj_edge = topology_.neighbour_edges_begin(0);
  c.adj_channel = adj_channel_.data();
  c.topology = &topology_;
  c.ref_ring = ref_ring_.data();
  c.ref_ring_size = static_cast<std::int64_t>(ref_ring_.size());
  c.t = t;
  // Per delay l = 0..tau_m: is xi(t - l) held, and where its states, references and error terms
  // are.
  constexpr int kMaxInline = 16;
  std::vector<const AgentState*> heap_xi;
  std::vector<const Reference*> heap_ref;
  std::vector<const Term*> heap_err;
  std::vector<std::uint8_t> heap_valid;
  const AgentState* inline_xi[kMaxInline];
  const Reference* inline_ref[kMaxInline];
  const Term* inline_err[kMaxInline];
  std::uint8_t inline_valid[kMaxInline];
  const AgentState** xi_at = inline_xi;
  const Reference** ref_at = inline_ref;
  const Term** err_at = inline_err;
  std::uint8_t* valid = inline_valid;
  if (tau_m_ + 1 > kMaxInline) {
    heap_xi.resize(tau_m_ + 1);
    heap_ref.resize(tau_m_ + 1);
    heap_err.resize(tau_m_ + 1);
    heap_valid.resize(tau_m_ + 1);
    xi_at = heap_xi.data();
    ref_at = heap_ref.data();
    err_at = heap_err.data();
    valid = heap_valid.data();
  }
  for (int l = 0; l <= tau_m_; ++l) {
    const std::size_t slot = Slot(t - l);
    valid[l] = rep.ring_step[slot] == t - l;
    xi_at[l] = rep.ring[slot].data();
    ref_at[l] = RefsAt(t - l).data();
    err_at[l] =
        kShared ? rep.err[compensated_ ? slot : static_cast<std::size_t>(l)].data() : nullptr;
  }
  c.xi_at = xi_at;
  c.ref_at = ref_at;
  c.err_at = err_at;
  c.valid = valid;
  c.tau_max = static_cast<unsigned>(tau_m_);
  c.xi = rep.ring[Slot(t)].data();
  c.xi_next = rep.ring[Slot(t + 1)].data();
  c.err_next = kShared && compensated_ ? rep.err[Slot(t + 1)].data() : nullptr;
  c.inputs = rep.inputs.data();
  c.prefetch = scattered_;
  const int i0 = PartBegin(part), i1 = PartBegin(part + 1);
  if constexpr (kShared) {
    UpdateRangeShared(c, i0, i1);
  } else {
    UpdateRangePerSample(c, i0, i1);
  }
}

void SimulatorEngine::RunTask(int task, int phase) {
  const int r = task / parts_, part = task % parts_;
  Replica& rep = replicas_[r];
  if (phase <= 1) {
    if (parts_ == 1) rep.network.BeginDraw(step_, &rep.realization);
    DrawAndPrepare(rep, part);
  }
  if (phase == 0 || phase == 2) {
    if (shared_terms_) {
      Update<true>(rep, part);
    } else {
      Update<false>(rep, part);
    }
    if (r == 0) {
      // The shared per-step work, for the next step: r(t + 2) and kappa Delta r_v(t + 1).
      const int i0 = PartBegin(part), i1 = PartBegin(part + 1);
      reference_.FillRange(step_ + 2, i0, i1, RefSlot(step_ + 2).data());
      CalcFeedforward(spec_.sigma_s, RefsAt(step_ + 1).data(), RefsAt(step_ + 2).data(), i0, i1,
                      ff_ring_[(step_ + 1) & 1].data());
    }
  }
}

std::span<const StepView> SimulatorEngine::Step() {
  const std::int64_t t = step_;
  const int tasks = replicas() * parts_;
  // parts_ == 1: each task steps a whole replica (phase 0). Otherwise the draws of every part
  // (phase 1) must be complete before any part's update (phase 2) reads them.
  if (parts_ > 1) {
    for (Replica& rep : replicas_) rep.network.BeginDraw(t, &rep.realization);
  }
  const auto run_phase = [&](int phase) {
    if (!pool_) {
      for (int task = 0; task < tasks; ++task) RunTask(task, phase);
      return;
    }
    const int workers = pool_->size();
    pool_->Run([&](int k) {
      for (int task = k; task < tasks; task += workers) RunTask(task, phase);
    });
  };
  if (parts_ == 1) {
    run_phase(0);
  } else {
    run_phase(1);
    run_phase(2);
  }
  for (std::size_t r = 0; r < replicas_.size(); ++r) {
    Replica& rep = replicas_[r];
    rep.ring_step[Slot(t + 1)] = t + 1;
    StepView& v = views_[r];
    v.step = t;
    v.states = rep.ring[Slot(t)];
    v.refs = RefsAt(t);
    v.inputs = rep.inputs;
  }
  step_ = t + 1;
  return views_;
}

}  // namespace detail

Simulator::Simulator(const SwarmSpec& spec, const SimulatorOptions& options)
    : engine_(std::make_unique<detail::SimulatorEngine>(spec, std::vector<std::uint64_t>{spec.seed},
                                                        options)) {}
Simulator::~Simulator() = default;
const Topology& Simulator::topology() const { return engine_->topology(); }
std::int64_t Simulator::step() const { return engine_->step(); }
const std::vector<AgentState>& Simulator::states() const { return engine_->states(0); }
const std::vector<Reference>& Simulator::refs() const { return engine_->refs(); }
const StepView& Simulator::Step() { return engine_->Step()[0]; }

EnsembleSimulator::EnsembleSimulator(const SwarmSpec& spec, const std::vector<std::uint64_t>& seeds,
                                     const SimulatorOptions& options)
    : engine_(std::make_unique<detail::SimulatorEngine>(spec, seeds, options)) {}
EnsembleSimulator::~EnsembleSimulator() = default;
int EnsembleSimulator::replicas() const { return engine_->replicas(); }
const Topology& EnsembleSimulator::topology() const { return engine_->topology(); }
std::int64_t EnsembleSimulator::step() const { return engine_->step(); }
const std::vector<AgentState>& EnsembleSimulator::states(int r) const { return engine_->states(r); }
const std::vector<Reference>& EnsembleSimulator::refs() const { return engine_->refs(); }
std::span<const StepView> EnsembleSimulator::Step() { return engine_->Step(); }

SimulationSummary RunSimulation(const SwarmSpec& spec,
                                const std::function<void(const StepView&)>& observer) {
  Simulator sim(spec);
  SummaryBuilder summary(spec.num_agents, spec.steps, spec.divergence_threshold_m);
  const int links_total = sim.topology().num_edges();
  for (std::int64_t t = 0; t < spec.steps; ++t) {
    const StepView& v = sim.Step();
    const int alive = static_cast<int>(
        std::count(v.network->link_alive.begin(), v.network->link_alive.end(), std::uint8_t{1}));
    summary.Add(v.step, v.states, v.refs, alive, links_total);
    if (observer) observer(v);
    const bool finite = std::all_of(v.states.begin(), v.states.end(), [](const AgentState& s) {
      return std::isfinite(s.pos[0]) && std::isfinite(s.pos[1]) && std::isfinite(s.pos[2]);
    });
    if (!finite) break;
  }
  return summary.Finish();
}

}  // namespace skein::core
