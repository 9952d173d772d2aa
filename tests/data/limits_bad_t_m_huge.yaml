# Refused by every process at load (tests/cli/limits_cli_test.py): t_m = 1e300 once gave tau_m = 0.
name: limits_bad_t_m_huge
num_agents: 4
sigma: 0.2
gains: {k1: 0.08, k2: 0.13}
edges: [[1, 2], [2, 3], [3, 4], [4, 1]]
link_model: {kind: bernoulli, p: 0.7}
delays:
  t_m: 1e300
  internal: {default: {kind: uniform}}
  channel: {default: {kind: uniform}}
formation: {kind: circle_consistent, radius: 1.0, period_steps: 48}
initial: {kind: random, position_range: 5.0, velocity_range: 0.0}
seed: 20240601
steps: 2000
