# Refused at load: 4096 agents x 20000 steps would write about 52 GB (the cap is 16 GiB).
name: limits_bad_output_size
num_agents: 4096
sigma: 0.2
gains: {k1: 0.08, k2: 0.13}
topology: {kind: ring}
link_model: {kind: bernoulli, p: 0.7}
delays:
  t_m: 0.4
  internal: {default: {kind: uniform}}
  channel: {default: {kind: uniform}}
formation: {kind: circle_consistent, radius: 1.0, period_steps: 48}
initial: {kind: random, position_range: 5.0, velocity_range: 0.0}
seed: 20240601
steps: 20000
