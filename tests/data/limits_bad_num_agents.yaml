# Refused at load: N = 30000 once ended in std::bad_alloc.
name: limits_bad_num_agents
num_agents: 30000
sigma: 0.2
gains: {k1: 0.08, k2: 0.13}
topology: {kind: ring}
link_model: {kind: bernoulli, p: 0.7}
delays:
  t_m: 0.4
  internal: {default: {kind: uniform}}
  channel: {default: {kind: uniform}}
formation: {kind: circle_consistent, radius: 1.0, period_steps: 48}
initial: {kind: random, position_range: 5.0, velocity_range: 0.0}
seed: 20240601
steps: 2000
