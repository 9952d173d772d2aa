# Paper Section IV-C, case 2, Fig. 13, written as a deployment plan: two sub-formations, (1,2) and
# (3,4), each flies one shared trajectory h (h_1 = h_2, h_3 = h_4) to its target area's centre and
# keeps its line formation f around it, so UAV i ends at O_i = centre + f_i:
# O1(25, 8.66), O2(20.5278, 10.8961), O3(25, -8.66), O4(20.5278, -10.8961). Links only within a
# pair (p = 0.7), tau_m = 2. The loader plans it into the same deployment and formation as
# paper_deployment_case2.yaml.
name: deploy_case2_groups
num_agents: 4
sigma: 0.2                    # s
gains: {k1: 0.08, k2: 0.13}
edges: [[1, 2], [3, 4]]       # only the links within a group
link_model: {kind: bernoulli, p: 0.7}
delays:
  t_m: 0.4                    # s; tau_m = 2
  internal: {default: {kind: uniform}}
  channel: {default: {kind: uniform}}
deployment_plan:
  case: sub_formations
  groups:
    - uavs: [1, 2]
      area: [25, 8.66, 0]                         # m, the centre where h ends
      offsets: [[0, 0, 0], [-4.4722, 2.2361, 0]]  # m, f_1 and f_2: a line 5 m long
      start: [0, 0, 0]                            # m, h(0), as in the paper
    - uavs: [3, 4]
      area: [25, -8.66, 0]
      offsets: [[0, 0, 0], [-4.4722, -2.2361, 0]]
      start: [0, 0, 0]
  duration: 50                # s, both groups arrive together, as in the paper
  profile: {kind: constant_velocity}
initial:
  kind: random
  position_range: 5.0
  velocity_range: 0.0
seed: 20240601
steps: 2000
