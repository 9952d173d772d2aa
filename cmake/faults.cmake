# (filled in by the hardening work: faults)
