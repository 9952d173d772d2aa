# Deployment case 1 (paper Section III-C, IV-C) as a plan with unassigned targets: the paper's
# four targets O(10,0), O(25,8.66), O(25,-8.66), O(0,0), listed in no particular order; the planner
# assigns them to the UAVs by minimum total distance (Hungarian algorithm) from where the UAVs
# stand (initial.positions), and each UAV flies a minimum-jerk line within v_max and a_max,
# alone (f_i = 0, no links), with tau_m = 2.
name: deploy_case1_assign
num_agents: 4
sigma: 0.2                    # s
gains: {k1: 0.08, k2: 0.13}
edges: []
delays:
  t_m: 0.4                    # s; tau_m = 2
  internal: {default: {kind: uniform}}
  channel: {default: {kind: uniform}}
deployment_plan:
  case: independent
  targets:                    # m; unassigned
    - [25, -8.66, 0]
    - [0, 0, 0]
    - [25, 8.66, 0]
    - [10, 0, 0]
  profile: {kind: min_jerk, v_max: 0.6, a_max: 0.1}   # m/s, m/s^2; durations from the limits
initial:
  kind: explicit              # where the UAVs stand; the plan's starts
  positions: [[2, 3, 0], [1, -3, 0], [-2, 1, 0], [4, 0, 0]]
seed: 20240601
steps: 2000
