# Paper Section IV-A, Figs. 2-3, with the formation exactly as printed: its velocity is a backward
# difference, one step inconsistent with the position, which leaves a steady error (NOTES.md).
name: paper_fixed_printed
num_agents: 4
sigma: 0.2                    # s
gains: {k1: 0.08, k2: 0.13}
edges: [[1, 2], [2, 3], [3, 4], [4, 1]]
link_model:
  kind: bernoulli
  p: 1.0
delays:
  t_m: 0.0
formation:
  kind: circle_printed
  radius: 1.0                 # 5 sigma = 1 m
  period_steps: 48            # omega = pi/24 per step
initial:
  kind: random
  position_range: 5.0
  velocity_range: 0.0
seed: 20240601
steps: 2000
