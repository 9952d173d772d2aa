#!/usr/bin/env python3
"""Spoofed, NaN, unknown-id and future samples are rejected and counted, and never used: a lockstep
run with hostile peers publishing them still equals skein-sim bit for bit."""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from swarm_test_lib import BUILD, SOURCE, check, export, launch, log_text, read_rows, run  # noqa: E402

DOMAIN = 73
STEPS = 200
config = os.path.join(SOURCE, "config", "paper_switching_tau2.yaml")
qos = os.path.join(SOURCE, "config", "qos.yaml")
work = tempfile.mkdtemp(prefix="skein_bad_")
inject = os.path.join(BUILD, "skein_inject")
common = ["--qos", qos, "--domain", str(DOMAIN), "--duration", "25"]
# One peer lies about who it is (and sends NaN and unknown ids); one impersonates agent 2's
# participant name but sends samples from the future, and NaN.
hostile = [
    subprocess.Popen([inject, *common, "--kind", "all", "--name", "skein_inject", "--claim", "2"]),
    subprocess.Popen([inject, *common, "--kind", "future", "--name", "skein_agent_2", "--claim", "2"]),
    subprocess.Popen([inject, *common, "--kind", "nan", "--name", "skein_agent_3", "--claim", "3"]),
]
try:
    out = os.path.join(work, "swarm")
    launch(config, out, domain=DOMAIN, steps=STEPS)
finally:
    for p in hostile:
        p.terminate()
        p.wait()

netem = log_text(out, "netem")
for verdict in ("spoofed", "non_finite", "unknown_id", "future"):
    check(f": {verdict} (" in netem, f"netem rejected and counted a {verdict} sample")
csv_dir = export(out)
run([os.path.join(BUILD, "skein-sim"), "--config", config, "--steps", str(STEPS), "--out",
     os.path.join(work, "sim"), "--quiet"])
cols = ["step", "agent", "x", "y", "z", "vx", "vy", "vz"]
key = lambda r: (int(r["step"]), int(r["agent"]))  # noqa: E731
dist = sorted(read_rows(os.path.join(csv_dir, "states.csv")), key=key)
ref = sorted(read_rows(os.path.join(work, "sim", "states.csv")), key=key)
check(len(dist) == len(ref) and all([a[c] for c in cols] == [b[c] for c in cols] for a, b in zip(dist, ref)),
      "no bad sample was used: the trajectories equal skein-sim's bit for bit")
ground = log_text(out, "ground")
check("rejected" in ground, "the ground station counted rejections too")
