# every key
p: 0.9
t_m: 0.2
tau_max: 2
links:
  - [1, 2]
  - [2, 3]
apply_at_step: 0
