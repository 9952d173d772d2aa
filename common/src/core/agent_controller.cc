#include "skein/core/agent_controller.h"

#include <stdexcept>

#include "skein/core/random.h"
#include "skein/core/simulator.h"

namespace skein::core {

AgentController::AgentController(const SwarmSpec& spec, int agent)
    : spec_(spec),
      agent_(agent),
      topology_(spec.num_agents, spec.edges),
      delays_(spec.delays, topology_, spec.tau_m()),
      reference_(spec),
      history_(spec.tau_m()) {
  if (agent < 0 || agent >= spec.num_agents) {
    throw std::invalid_argument("AgentController: agent index outside [0, N)");
  }
  state_ = MakeInitialStates(spec)[agent];
  history_.Put(0, state_);
  history_.FillBefore(0, state_);
}

AgentStepResult AgentController::Step(std::span<const NeighbourSample> neighbours) {
  const std::int64_t t = step_;
  AgentStepResult out;
  out.internal_delay = delays_.InternalDelay(MakeStepKey(spec_.seed, t), agent_);
  const Reference r_now = reference_.At(agent_, t);
  const bool compensated = spec_.delay_compensated;
  ControlSample self;
  history_.Lookup(t, out.internal_delay, &self.state);
  self.ref = compensated ? reference_.At(agent_, t - out.internal_delay) : r_now;
  scratch_.clear();
  for (const NeighbourSample& n : neighbours) {
    ControlSample s;
    s.state = n.state;
    s.ref = compensated ? reference_.At(n.j, n.sample_step) : reference_.At(n.j, t);
    scratch_.push_back(s);
  }
  const Vec3 ff = reference_.Feedforward(r_now, reference_.At(agent_, t + 1));
  out.input = CalcControlInput(spec_.gains, self, scratch_, ff);
  out.next = StepModel(state_, out.input, spec_.sigma_s);
  out.neighbours_used = static_cast<int>(neighbours.size());
  state_ = out.next;
  step_ = t + 1;
  history_.Put(step_, state_);
  return out;
}

void AgentController::Restart(std::int64_t step, const AgentState& state) {
  step_ = step;
  state_ = state;
  history_.Put(step, state);
  history_.FillBefore(step, state);
}

}  // namespace skein::core
