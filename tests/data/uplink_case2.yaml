# Deployment case 2 (paper Section III-C, Fig. 13's targets) for the Crazyflie uplink test: two
# pairs fly in line formation to their target areas in 12 s over random links (p = 0.7).
name: uplink_case2
num_agents: 4
sigma: 0.2
gains: {k1: 0.08, k2: 0.13}
edges: [[1, 2], [3, 4]]
link_model: {kind: bernoulli, p: 0.7}
delays:
  t_m: 0.4
  internal: {default: {kind: uniform}}
  channel: {default: {kind: uniform}}
deployment_plan:
  case: sub_formations
  groups:
    - {uavs: [1, 2], area: [25, 8.66, 0], offsets: [[0, 0, 0], [-4.4722, 2.2361, 0]]}
    - {uavs: [3, 4], area: [25, -8.66, 0], offsets: [[0, 0, 0], [-4.4722, -2.2361, 0]]}
  duration: 12
  profile: {kind: min_jerk}
initial:
  kind: explicit
  positions: [[4, 4, 0], [-2, 8, 0], [4, -4, 0], [-2, -8, 0]]
seed: 20240601
steps: 250
