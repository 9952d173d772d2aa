# (filled in by the hardening work: soak)
