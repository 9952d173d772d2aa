#include "skein/core/simulator.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>

#include "skein/core/random.h"
#include "skein/core/worker_pool.h"
#include "step_kernels.h"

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

namespace {

// AddConsensusTerm (controller.h) with the select done on the bits, so that the compiler cannot
// turn it into a branch on w_ij: the same result, u + (s_j - s_i) if w_ij else u unchanged.
inline void AddConsensusTermBranchless(const Vec3& s_i, const Vec3& s_j, bool w_ij, Vec3* u) {
  const std::uint64_t keep_sum = std::uint64_t{0} - static_cast<std::uint64_t>(w_ij);
#pragma GCC unroll 3
  for (int a = 0; a < 3; ++a) {
    const double sum = (*u)[a] + (s_j[a] - s_i[a]);
    const auto bits = (std::bit_cast<std::uint64_t>(sum) & keep_sum) |
                      (std::bit_cast<std::uint64_t>((*u)[a]) & ~keep_sum);
    (*u)[a] = std::bit_cast<double>(bits);
  }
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
    std::vector<std::vector<kernels::PaddedVec3>> err;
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
  void UpdateShared(Replica& rep, int i0, int i1);
  void UpdatePerNeighbour(Replica& rep, int i0, int i1);
  void RunTask(int task, int phase);

  SwarmSpec spec_;
  Topology topology_;
  ReferenceModel reference_;
  int tau_m_;
  bool compensated_;
  bool shared_terms_;  // error terms computed once per (agent, delay), else per neighbour
  std::int64_t step_ = 0;
  std::vector<std::vector<Reference>> ref_ring_;  // r(s) for s in [t - tau_m - 1, t + 1]
  // kappa Delta r_v(s) for s = t (slot t & 1) and t + 1.
  std::vector<kernels::PaddedVec3> ff_ring_[2];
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
  for (std::int64_t s = -tau_m_; s <= 1; ++s) reference_.FillAll(s, &RefSlot(s));
  for (std::vector<Reference>& slot : ref_ring_) slot.resize(n);
  for (std::vector<kernels::PaddedVec3>& slot : ff_ring_) slot.resize(n);
  kernels::CalcFeedforward(spec_.sigma_s, RefsAt(0).data(), RefsAt(1).data(), 0, n,
                           ff_ring_[0].data());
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
      rep.err.assign(compensated_ ? slots : slots - 1, std::vector<kernels::PaddedVec3>(n));
    }
    if (compensated_) {
      // s(xi(s), r(s)) for the steps a delay can reach (s >= -tau_m).
      for (std::int64_t s = -tau_m_; s <= 0; ++s) {
        kernels::CalcErrorTerms(spec_.gains, rep.ring[Slot(s)].data(), RefsAt(s).data(), 0, n,
                                rep.err[Slot(s)].data());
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
    kernels::PaddedVec3* out = rep.err[l].data();
    if (rep.ring_step[slot] != t - l) {  // not held (never, with the constant initial function)
      for (int j = i0; j < i1; ++j)
        out[j] = kernels::Pad(CalcErrorTerm(gains, AgentState{}, ref_now[j]));
      continue;
    }
    kernels::CalcErrorTerms(gains, rep.ring[slot].data(), ref_now, i0, i1, out);
  }
}

// Phase 2 for agents [i0, i1), with error terms made here per sample (tau_m large against the
// degree): u(t) from the drawn network (Eq. 12) and xi(t + 1) (Eq. 1).
void SimulatorEngine::UpdatePerNeighbour(Replica& rep, int i0, int i1) {
  const std::int64_t t = step_;
  const bool compensated = compensated_;
  const Gains gains = spec_.gains;
  const double sigma_s = spec_.sigma_s;
  const std::uint8_t* alive = rep.realization.link_alive.data();
  const int* internal_delay = rep.realization.internal_delay.data();
  const int* channel_delay = rep.realization.channel_delay.data();
  const Reference* ref_now = RefsAt(t).data();
  const kernels::PaddedVec3* ff_now = ff_ring_[t & 1].data();
  const int* adj = topology_.neighbours_begin(0);
  const int* adj_edge = topology_.neighbour_edges_begin(0);
  const int* adj_channel = adj_channel_.data();
  // Per delay l = 0..tau_m: is xi(t - l) held, and where its states are.
  const auto lags = static_cast<std::size_t>(tau_m_) + 1;
  std::vector<const AgentState*> xi_at(lags);
  std::vector<std::uint8_t> valid(lags);
  for (std::size_t l = 0; l < lags; ++l) {
    const std::int64_t s = t - static_cast<std::int64_t>(l);
    valid[l] = rep.ring_step[Slot(s)] == s;
    xi_at[l] = rep.ring[Slot(s)].data();
  }
  const auto tau_max = static_cast<unsigned>(tau_m_);
  const AgentState* xi = rep.ring[Slot(t)].data();
  AgentState* xi_next = rep.ring[Slot(t + 1)].data();
  Vec3* inputs = rep.inputs.data();
  // The error term of sample xi_j(t - l), against r_j(t - l) or r_j(t).
  const auto term = [&](unsigned l, int j) -> Vec3 {
    const Reference& r = compensated ? RefsAt(t - l)[j] : ref_now[j];
    return CalcErrorTerm(gains, xi_at[l][j], r);
  };
  for (int i = i0; i < i1; ++i) {
    const auto tau_ii = static_cast<unsigned>(internal_delay[i]);
    const bool self_held = tau_ii <= tau_max && valid[tau_ii] != 0;
    // A sample that is not held counts as the zero state (as the agents' StateHistory does).
    const Vec3 s_i = self_held ? term(tau_ii, i)
                               : CalcErrorTerm(gains, AgentState{},
                                               compensated ? RefsAt(t - tau_ii)[i] : ref_now[i]);
    Vec3 u = StartControlInput(s_i, ff_now[i].vec3());
    const int k0 = topology_.adjacency_offset(i), k1 = topology_.adjacency_offset(i + 1);
    for (int k = k0; k < k1; ++k) {
      const int j = adj[k];
      const auto tau_ji = static_cast<unsigned>(channel_delay[adj_channel[k]]);
      const unsigned in_range = tau_ji <= tau_max ? 1U : 0U;
      const unsigned l = in_range != 0 ? tau_ji : 0U;
      // w_ij: alive and held. Bitwise, not &&: alive is a coin flip per step, and a branch on it
      // would mispredict about a third of the time.
      const bool w_ij = (in_range & valid[l] & alive[adj_edge[k]]) != 0;
      AddConsensusTermBranchless(s_i, term(l, j), w_ij, &u);
    }
    inputs[i] = u;
    xi_next[i] = StepModel(xi[i], u, sigma_s);
  }
}

// Phase 2 for agents [i0, i1) with the shared error terms in rep.err: the tables of step t for
// kernels::UpdateAgents (u(t), xi(t + 1) and, with compensation, the error terms of t + 1).
void SimulatorEngine::UpdateShared(Replica& rep, int i0, int i1) {
  const std::int64_t t = step_;
  // Per delay l = 0..tau_m, on the stack unless tau_m is large (parts of a replica run at once).
  const auto lags = static_cast<std::size_t>(tau_m_) + 1;
  constexpr std::size_t kInline = 16;
  std::array<std::uint8_t, kInline> held_inline;
  std::array<const kernels::PaddedVec3*, kInline> terms_inline;
  std::array<const Reference*, kInline> refs_inline;
  std::vector<std::uint8_t> held_heap;
  std::vector<const kernels::PaddedVec3*> terms_heap;
  std::vector<const Reference*> refs_heap;
  std::uint8_t* held = held_inline.data();
  const kernels::PaddedVec3** terms = terms_inline.data();
  const Reference** refs = refs_inline.data();
  if (lags > kInline) {
    held_heap.resize(lags);
    terms_heap.resize(lags);
    refs_heap.resize(lags);
    held = held_heap.data();
    terms = terms_heap.data();
    refs = refs_heap.data();
  }
  for (std::size_t l = 0; l < lags; ++l) {
    const std::int64_t s = t - static_cast<std::int64_t>(l);
    held[l] = rep.ring_step[Slot(s)] == s;
    terms[l] = rep.err[compensated_ ? Slot(s) : l].data();
    refs[l] = (compensated_ ? RefsAt(s) : RefsAt(t)).data();
  }
  kernels::ConsensusStep k;
  k.adjacency_offset = topology_.adjacency_offsets();
  k.neighbour = topology_.neighbours_begin(0);
  k.neighbour_edge = topology_.neighbour_edges_begin(0);
  k.neighbour_channel = adj_channel_.data();
  k.link_alive = rep.realization.link_alive.data();
  k.internal_delay = rep.realization.internal_delay.data();
  k.channel_delay = rep.realization.channel_delay.data();
  k.tau_max = static_cast<unsigned>(tau_m_);
  k.held = held;
  k.error_terms = terms;
  k.self_refs = refs;
  k.gains = spec_.gains;
  k.sigma_s = spec_.sigma_s;
  k.feedforward = ff_ring_[t & 1].data();
  k.xi = rep.ring[Slot(t)].data();
  k.xi_next = rep.ring[Slot(t + 1)].data();
  k.inputs = rep.inputs.data();
  if (compensated_) {
    k.ref_next = RefsAt(t + 1).data();
    k.error_terms_next = rep.err[Slot(t + 1)].data();
  }
  kernels::UpdateAgents(k, i0, i1);
}

void SimulatorEngine::RunTask(int task, int phase) {
  const int r = task / parts_, part = task % parts_;
  Replica& rep = replicas_[r];
  if (phase <= 1) {
    if (parts_ == 1) rep.network.BeginDraw(step_, &rep.realization);
    DrawAndPrepare(rep, part);
  }
  if (phase == 0 || phase == 2) {
    // Phase 2: u(t) and xi(t + 1); replica 0 also fills its agents' r(t + 2), which no replica
    // reads during this step.
    const int i0 = PartBegin(part), i1 = PartBegin(part + 1);
    if (shared_terms_) {
      UpdateShared(rep, i0, i1);
    } else {
      UpdatePerNeighbour(rep, i0, i1);
    }
    if (r == 0) {
      // The shared per-step work, for the next step: r(t + 2) and kappa Delta r_v(t + 1).
      reference_.FillRange(step_ + 2, i0, i1, RefSlot(step_ + 2).data());
      kernels::CalcFeedforward(spec_.sigma_s, RefsAt(step_ + 1).data(), RefsAt(step_ + 2).data(),
                               i0, i1, ff_ring_[(step_ + 1) & 1].data());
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
