# Paper Section IV-C, case 1, Fig. 12 (controller Eq. 21): each UAV flies alone to its own target
# O1(10,0), O2(25,8.66), O3(25,-8.66), O4(0,0), arriving after 50 s, with tau_m = 2. There are no
# links, so only the internal delays act; f_i = 0 and h_i(t) is a straight line that holds.
name: paper_deployment_case1
num_agents: 4
sigma: 0.2                    # s
gains: {k1: 0.08, k2: 0.13}
edges: []
delays:
  t_m: 0.4                    # s; tau_m = 2
  internal:
    default: {kind: uniform}
  channel:
    default: {kind: uniform}  # no channels exist; kept for symmetry with the other scenarios
formation:
  kind: offsets
  offsets: [[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]]
deployment:                   # m, m/s
  - {start: [0, 0, 0], target: [10, 0, 0], velocity: [0.2, 0, 0]}
  - {start: [0, 0, 0], target: [25, 8.66, 0], velocity: [0.5, 0.1732, 0]}
  - {start: [0, 0, 0], target: [25, -8.66, 0], velocity: [0.5, -0.1732, 0]}
  - {start: [0, 0, 0], target: [0, 0, 0], velocity: [0, 0, 0]}
initial:
  kind: random
  position_range: 5.0
  velocity_range: 0.0
seed: 20240601
steps: 2000
