# 64 agents on a ring with the paper's switching setting (Figs. 4-6: p = 0.7, K = [0.08, 0.13],
# sigma = 0.2 s, no delays in the flight itself): the skein-analyze benchmark's ring at N = 64
# (bench/analyze_bench.sh). A ring's Laplacian spectrum lies in [0, 4] at every even N, as on the
# paper's 4-ring, so the paper's gains carry over. skein-analyze scans the delay bounds itself
# (constant delays up to --tau-cap, mean square up to --mean-square-cap), whatever t_m says here.
name: scale_ring_64
num_agents: 64
sigma: 0.2                    # s
gains: {k1: 0.08, k2: 0.13}
topology: {kind: ring}        # agents i and i+1 mod N
link_model: {kind: bernoulli, p: 0.7}
delays:
  t_m: 0.0
formation: {kind: circle_consistent, radius: 1.0, period_steps: 48}
initial: {kind: random, position_range: 5.0, velocity_range: 0.0}
seed: 20240601
steps: 2000
