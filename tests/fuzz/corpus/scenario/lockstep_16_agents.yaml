# Lockstep test scenario with more agents than Fast DDS's default 10 keyed instances: 16 agents on a
# ring with 8 diameters (degree 3), random links (p = 0.8) and delays uniform on {0..2} steps. The
# paper's gains and sigma; skein-analyze finds them Jury-stable on this graph.
name: lockstep_16_agents
num_agents: 16
sigma: 0.2
gains: {k1: 0.08, k2: 0.13}
edges: [[1, 2], [2, 3], [3, 4], [4, 5], [5, 6], [6, 7], [7, 8], [8, 9], [9, 10], [10, 11], [11, 12], [12, 13], [13, 14], [14, 15], [15, 16], [16, 1], [1, 9], [2, 10], [3, 11], [4, 12], [5, 13], [6, 14], [7, 15], [8, 16]]
link_model: {kind: bernoulli, p: 0.8}
delays:
  t_m: 0.4
  internal: {default: {kind: uniform}}
  channel: {default: {kind: uniform}}
formation: {kind: circle_consistent, radius: 3.0, period_steps: 48}
initial: {kind: random, position_range: 5.0, velocity_range: 0.0}
seed: 16
steps: 200
