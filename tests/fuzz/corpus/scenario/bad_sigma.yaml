# A complete scenario that must be rejected: sigma must be > 0 (used by the CLI test
# cli.sim_bad_config, which expects a non-zero exit status).
name: bad_sigma
num_agents: 4
sigma: 0
gains: {k1: 0.08, k2: 0.13}
edges: [[1, 2], [2, 3], [3, 4], [4, 1]]
link_model:
  kind: bernoulli
  p: 0.7
delays:
  t_m: 0.4
  internal:
    default: {kind: uniform}
  channel:
    default: {kind: uniform}
formation:
  kind: circle_consistent
initial:
  kind: random
  position_range: 5.0
seed: 20240601
steps: 2000
