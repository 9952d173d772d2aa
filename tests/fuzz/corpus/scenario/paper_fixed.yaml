# Paper Section IV-A, Figs. 2-3: time-varying circular formation under the fixed ring topology
# (every link always alive, p = 1) with no delays. Uses the consistent circle (see NOTES.md).
name: paper_fixed
num_agents: 4
sigma: 0.2                    # s
gains: {k1: 0.08, k2: 0.13}   # K = I_3 (x) [k1, k2]
edges: [[1, 2], [2, 3], [3, 4], [4, 1]]
link_model:
  kind: bernoulli
  p: 1.0
delays:
  t_m: 0.0
formation:
  kind: circle_consistent
  radius: 1.0                 # 5 sigma = 1 m
  period_steps: 48            # omega = pi/24 per step
initial:
  kind: random
  position_range: 5.0
  velocity_range: 0.0
seed: 20240601
steps: 2000
