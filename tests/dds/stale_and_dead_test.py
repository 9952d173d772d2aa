#!/usr/bin/env python3
"""(1) Samples delayed beyond t_m are dropped and counted: in realtime, netem's delay law is widened
at runtime (skein_netem --set) past t_m. (2) An agent killed mid-run: its neighbours see its links
as down and the rest stay stable."""
import json
import os
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(__file__))
from swarm_test_lib import BUILD, SOURCE, check, export, launch, log_text, read_rows  # noqa: E402

qos = os.path.join(SOURCE, "config", "qos.yaml")
work = tempfile.mkdtemp(prefix="skein_stale_")

# (1) Stale samples in realtime. At 5 s netem's delays widen to uniform on {0..6} steps (up to
# 0.3 s) while t_m stays 0.1 s: netem must drop what it would hold beyond t_m. At 11 s netem's own
# drop bound is raised to 1 s, so it now delivers samples older than the agents' t_m, and the
# agents must drop those themselves.
widen = os.path.join(work, "widen.yaml")
with open(widen, "w", encoding="utf-8") as f:
    f.write("tau_max: 6\n")
unguard = os.path.join(work, "unguard.yaml")
with open(unguard, "w", encoding="utf-8") as f:
    f.write("t_m: 1.0\n")
def push_changes():
    for at, change in ((5, widen), (6, unguard)):
        time.sleep(at)
        subprocess.run([os.path.join(BUILD, "skein_netem"), "--set", change, "--qos", qos,
                        "--domain", "74"], check=False)
pusher = threading.Thread(target=push_changes)
pusher.start()
out = os.path.join(work, "realtime")
launch(os.path.join(SOURCE, "tests", "data", "realtime_sigma005.yaml"), out, domain=74, mode="realtime")
pusher.join()
netem = log_text(out, "netem")
check("delays uniform on {0..6}" in netem, "netem logged the widening of the delays")
check("drop above t_m = 1" in netem, "netem logged the raised drop bound")
with open(os.path.join(out, "netem_stats.json"), encoding="utf-8") as f:
    stats = json.load(f)
check(stats["dropped_over_t_m"] > 0, f"netem dropped {stats['dropped_over_t_m']} samples delayed beyond t_m")
stale = late = 0
for i in range(1, 5):
    with open(os.path.join(out, f"agent_{i}_stats.json"), encoding="utf-8") as f:
        a = json.load(f)
    stale += a["stale_drops"]
    late += a["stale_on_arrival"]
check(late > 0, f"agents rejected {late} samples that arrived older than t_m, and counted them")
check(stale > 0, f"agents dropped {stale} held samples that aged past t_m")

# (2) Kill agent 3 (kill -9) mid-run in lockstep. Delay-compensated, so that without the kill the
# error would decay to zero: the survivors (now the path 4-1-2) must still converge.
scenario = os.path.join(work, "kill.yaml")
with open(os.path.join(SOURCE, "config", "paper_switching_tau2.yaml"), encoding="utf-8") as f:
    text = f.read()
with open(scenario, "w", encoding="utf-8") as f:
    f.write(text.replace("delay_compensated: false", "delay_compensated: true"))
out = os.path.join(work, "kill")
summary = launch(scenario, out, domain=75, steps=2500, extra=["--kill-agent", "3", "--kill-at-step", "500"])
netem = log_text(out, "netem")
check("agent 3 silent" in netem, "netem noticed agent 3 died and took its links down")
rows = read_rows(os.path.join(export(out), "states.csv"))
last = max(int(r["step"]) for r in rows)
check(last >= 2400, f"the survivors flew on to step {last}")
last3 = max((int(r["step"]) for r in rows if r["agent"] == "3"), default=-1)
check(0 <= last3 < last - 1000, f"agent 3 died mid-run (its last recorded step is {last3})")
tail = [r for r in rows if int(r["step"]) > last - 100 and r["agent"] in ("1", "2", "4")]
err = max((float(r["ex"]) ** 2 + float(r["ey"]) ** 2 + float(r["ez"]) ** 2) ** 0.5 for r in tail)
check(err < 1e-3, f"agents 1, 2, 4 converge without agent 3 (max error {err:.2e} m over the last 100 steps)")
for i in (2, 4):
    check("links up to {1}" in log_text(out, f"agent_{i}") or "links up to {}" in log_text(out, f"agent_{i}"),
          f"agent {i} saw its link to agent 3 go down")
