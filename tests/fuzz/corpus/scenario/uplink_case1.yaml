# Deployment case 1 (paper Section III-C) for the Crazyflie uplink test: four UAVs fly to four
# unassigned targets (the planner assigns them) in 12 s, then hold; tests/data/crazyflies_case*.yaml
# maps it into a 2 m room at the paper's 1/20.
name: uplink_case1
num_agents: 4
sigma: 0.2
gains: {k1: 0.08, k2: 0.13}
edges: []
delays:
  t_m: 0.4
  internal: {default: {kind: uniform}}
  channel: {default: {kind: uniform}}
deployment_plan:
  case: independent
  targets: [[25, -8.66, 0], [0, 0, 0], [25, 8.66, 0], [10, 0, 0]]
  duration: 12
  profile: {kind: min_jerk}
initial:
  kind: explicit
  positions: [[4, 6, 0], [2, -6, 0], [-4, 2, 0], [8, 0, 0]]
seed: 20240601
steps: 250
