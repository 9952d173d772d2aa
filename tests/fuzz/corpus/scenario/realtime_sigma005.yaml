# Realtime test scenario: 4 agents on a ring at sigma = 0.05 s (20 Hz), random links (p = 0.7),
# t_m = 0.1 s (tau_m = 2). Gains are scaled up for the short period (Jury-stable, mean-square
# stable at tau_m = 2; see skein-analyze).
name: realtime_sigma005
num_agents: 4
sigma: 0.05
gains: {k1: 1.0, k2: 1.5}
edges: [[1, 2], [2, 3], [3, 4], [4, 1]]
link_model: {kind: bernoulli, p: 0.7}
delays:
  t_m: 0.1
  internal: {default: {kind: uniform}}
  channel: {default: {kind: uniform}}
formation: {kind: circle_consistent, radius: 1.0, period_steps: 200}
initial: {kind: random, position_range: 2.0, velocity_range: 0.0}
seed: 7
steps: 400
