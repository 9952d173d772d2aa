#include "skein/core/simulator.h"

#include <algorithm>
#include <array>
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

// A per-delay table of one step: on the stack unless tau_m is large (the parts of a replica are
// updated at once, so it cannot be a member).
template <typename T>
class LagTable {
 public:
  explicit LagTable(std::size_t size) {
    if (size > kInline) heap_.resize(size);
  }
  T* data() { return heap_.empty() ? inline_.data() : heap_.data(); }
  T& operator[](std::size_t l) { return data()[l]; }

 private:
  static constexpr std::size_t kInline = 16;
  std::array<T, kInline> inline_{};
  std::vector<T> heap_;
};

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
  void Update(Replica& rep, int i0, int i1);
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

// Phase 2 for agents [i0, i1): u(t) from the drawn network (Eq. 12), xi(t + 1) (Eq. 1) and, with
// compensation, the error terms of t + 1, by kernels::UpdateAgents over the tables of step t. Error
// terms are read from rep.err, or (per-neighbour mode) made from the states where they are read.
void SimulatorEngine::Update(Replica& rep, int i0, int i1) {
  const std::int64_t t = step_;
  // Per delay l = 0..tau_m: is xi(t - l) held, its states, its error terms (shared mode), and the
  // reference a self sample that is not held is taken against.
  const auto lags = static_cast<std::size_t>(tau_m_) + 1;
  LagTable<std::uint8_t> held(lags);
  LagTable<const AgentState*> states(lags);
  LagTable<const kernels::PaddedVec3*> terms(lags);
  LagTable<const Reference*> refs(lags);
  for (std::size_t l = 0; l < lags; ++l) {
    const std::int64_t s = t - static_cast<std::int64_t>(l);
    held[l] = rep.ring_step[Slot(s)] == s;
    states[l] = rep.ring[Slot(s)].data();
    if (shared_terms_) terms[l] = rep.err[compensated_ ? Slot(s) : l].data();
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
  k.held = held.data();
  if (shared_terms_) {
    k.error_terms = terms.data();
  } else {
    k.states = states.data();
    k.ref_now = RefsAt(t).data();
  }
  k.self_refs = refs.data();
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
    Update(rep, i0, i1);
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
