# Paper Section IV-A, Figs. 4-6: circular formation under switching topology; every ring link is
# alive at each step with probability p = 0.7 (reciprocal), no delays.
name: paper_switching
num_agents: 4
sigma: 0.2                    # s
gains: {k1: 0.08, k2: 0.13}
edges: [[1, 2], [2, 3], [3, 4], [4, 1]]
link_model:
  kind: bernoulli
  p: 0.7
delays:
  t_m: 0.0
formation:
  kind: circle_consistent
  radius: 1.0
  period_steps: 48
initial:
  kind: random
  position_range: 5.0
  velocity_range: 0.0
seed: 20240601
steps: 2000
