#!/usr/bin/env python3
"""A realtime run (sigma = 0.05 s, agents on their own clocks, netem holding samples for real
durations) reaches the formation. Bound: RMS formation error over the last 20% below 0.1 m, from
an initial spread of up to 2 m per axis (generous: timing figures live in the benchmarks)."""
import json
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from swarm_test_lib import SOURCE, check, launch  # noqa: E402

RMS_BOUND_M = 0.1
config = os.path.join(SOURCE, "tests", "data", "realtime_sigma005.yaml")
out = os.path.join(tempfile.mkdtemp(prefix="skein_realtime_"), "swarm")
summary = launch(config, out, domain=72, mode="realtime")
print(json.dumps(summary))
check(not summary["diverged"], "no divergence")
check(summary["max_error_m"] > 0.5, f"the run started away from the formation (max error {summary['max_error_m']:.3f} m)")
check(summary["rms_error_tail_m"] < RMS_BOUND_M,
      f"tail RMS error {summary['rms_error_tail_m']:.4f} m < {RMS_BOUND_M} m")
for i in range(1, 5):
    with open(os.path.join(out, f"agent_{i}_stats.json"), encoding="utf-8") as f:
        stats = json.load(f)
    print(f"agent {i}: {stats}")
    check(stats["ticks"] >= 390, f"agent {i} ran {stats['ticks']} ticks")
