t_m: 0.6
tau_max: 3
apply_at_step: 100
