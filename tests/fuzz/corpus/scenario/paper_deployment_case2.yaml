# Paper Section IV-C, case 2, Fig. 13: two pairs, (1,2) and (3,4), fly in line formation to their
# targets over random links (p = 0.7) with tau_m = 2. h_1 = h_2 and h_3 = h_4; the offsets f_2, f_4
# put agents 2 and 4 at O2(20.5278, 10.8961) and O4(20.5278, -10.8961).
name: paper_deployment_case2
num_agents: 4
sigma: 0.2                    # s
gains: {k1: 0.08, k2: 0.13}
edges: [[1, 2], [3, 4]]       # only the links within a pair
link_model:
  kind: bernoulli
  p: 0.7
delays:
  t_m: 0.4                    # s; tau_m = 2
  internal:
    default: {kind: uniform}
  channel:
    default: {kind: uniform}
formation:
  kind: offsets
  offsets:                    # m
    - [0, 0, 0]
    - [-4.4722, 2.2361, 0]
    - [0, 0, 0]
    - [-4.4722, -2.2361, 0]
deployment:                   # m, m/s
  - {start: [0, 0, 0], target: [25, 8.66, 0], velocity: [0.5, 0.1732, 0]}
  - {start: [0, 0, 0], target: [25, 8.66, 0], velocity: [0.5, 0.1732, 0]}
  - {start: [0, 0, 0], target: [25, -8.66, 0], velocity: [0.5, -0.1732, 0]}
  - {start: [0, 0, 0], target: [25, -8.66, 0], velocity: [0.5, -0.1732, 0]}
initial:
  kind: random
  position_range: 5.0
  velocity_range: 0.0
seed: 20240601
steps: 2000
