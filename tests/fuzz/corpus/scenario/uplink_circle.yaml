# The paper's time-varying circle (Section IV-A) for the Crazyflie streaming test: four agents on
# a ring, every link alive, no delays, 20 s. A 1 m circle at 1/20 would put the UAVs 7 cm apart,
# so tests/data/crazyflies_circle.yaml flies it at 1/4.
name: uplink_circle
num_agents: 4
sigma: 0.2
gains: {k1: 0.08, k2: 0.13}
edges: [[1, 2], [2, 3], [3, 4], [4, 1]]
link_model: {kind: bernoulli, p: 1.0}
delays: {t_m: 0.4}
formation: {kind: circle_consistent, radius: 1.0, period_steps: 48}
initial:
  kind: explicit
  positions: [[2, 1.5, 0], [-2, 1.5, 0], [-2, -1.5, 0], [2, -1.5, 0]]
seed: 20240601
steps: 100
