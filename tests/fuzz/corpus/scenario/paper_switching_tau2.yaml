# Paper Section IV-B, Figs. 7-9: switching topology (p = 0.7) with hybrid time-varying delays,
# tau_m = 2 (t_m = 0.4 s): internal and channel delays uniform on {0, 1, 2} steps, drawn each step.
name: paper_switching_tau2
num_agents: 4
sigma: 0.2                    # s
gains: {k1: 0.08, k2: 0.13}
edges: [[1, 2], [2, 3], [3, 4], [4, 1]]
link_model:
  kind: bernoulli
  p: 0.7
delays:
  t_m: 0.4                    # s; tau_m = ceil(0.4 / 0.2) = 2
  internal:
    default: {kind: uniform}
  channel:
    default: {kind: uniform}
formation:
  kind: circle_consistent
  radius: 1.0
  period_steps: 48
delay_compensated: false      # Eq. 12 as printed: compare with the current formation f(t)
initial:
  kind: random
  position_range: 5.0
  velocity_range: 0.0
seed: 20240601
steps: 2000
