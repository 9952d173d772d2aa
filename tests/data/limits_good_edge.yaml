# Accepted by every process (tests/cli/limits_cli_test.py): tau_m = 32 exactly (t_m = 32 sigma) and
# position_range at its limit of 1e5 m.
name: limits_good_edge
num_agents: 4
sigma: 0.2
gains: {k1: 0.08, k2: 0.13}
edges: [[1, 2], [2, 3], [3, 4], [4, 1]]
link_model: {kind: bernoulli, p: 0.7}
delays:
  t_m: 6.4
  internal: {default: {kind: uniform}}
  channel: {default: {kind: uniform}}
formation: {kind: circle_consistent, radius: 1.0, period_steps: 48}
initial: {kind: random, position_range: 1e5, velocity_range: 0.0}
seed: 20240601
steps: 20
divergence_threshold: 100000.0   # m, its limit: the initial errors are up to 2e5 m per axis
