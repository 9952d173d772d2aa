# Paper Section IV-B, Figs. 10-11: as Figs. 7-9 but with tau_m = 3 (t_m = 0.6 s), which the paper
# reports as beyond the tolerable delay (no formation is achieved).
name: paper_switching_tau3
num_agents: 4
sigma: 0.2                    # s
gains: {k1: 0.08, k2: 0.13}
edges: [[1, 2], [2, 3], [3, 4], [4, 1]]
link_model:
  kind: bernoulli
  p: 0.7
delays:
  t_m: 0.6                    # s; tau_m = ceil(0.6 / 0.2) = 3
  internal:
    default: {kind: uniform}
  channel:
    default: {kind: uniform}
formation:
  kind: circle_consistent
  radius: 1.0
  period_steps: 48
delay_compensated: false
initial:
  kind: random
  position_range: 5.0
  velocity_range: 0.0
seed: 20240601
steps: 2000
