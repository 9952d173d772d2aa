#!/usr/bin/env python3
"""Lockstep runs over real Fast DDS processes must equal skein-sim bit for bit: every agent's
position and velocity at every step, and every link state and delay. Two cases: the paper's 4-agent
tau_m = 2 scenario, and 16 agents (more than Fast DDS's default of 10 keyed instances per topic,
which once silently cut netem's relay and the recording at 10 agents)."""
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from swarm_test_lib import BUILD, SOURCE, check, export, launch, read_rows, run  # noqa: E402

work = tempfile.mkdtemp(prefix="skein_lockstep_")


def compare(name, config, num_agents, steps, domain):
    out = os.path.join(work, name)
    summary = launch(config, out, domain=domain, steps=steps)
    csv_dir = export(out)
    sim = os.path.join(work, name + "_sim")
    run([os.path.join(BUILD, "skein-sim"), "--config", config, "--steps", str(steps), "--out", sim, "--quiet"])

    dist = read_rows(os.path.join(csv_dir, "states.csv"))
    ref = read_rows(os.path.join(sim, "states.csv"))
    check(len(ref) == num_agents * steps, f"{name}: skein-sim wrote {len(ref)} rows")
    check(len(dist) == len(ref), f"{name}: the recording has {len(dist)} state rows, skein-sim {len(ref)}")
    columns = ["step", "agent", "x", "y", "z", "vx", "vy", "vz"]
    key = lambda r: (int(r["step"]), int(r["agent"]))  # noqa: E731
    dist.sort(key=key)
    ref.sort(key=key)
    mismatch = [(a, b) for a, b in zip(dist, ref) if [a[c] for c in columns] != [b[c] for c in columns]]
    if mismatch:
        a, b = mismatch[0]
        print("first mismatch:", {c: a[c] for c in columns}, "vs", {c: b[c] for c in columns})
    check(not mismatch, f"{name}: all {len(ref)} states equal skein-sim's bit for bit (17 significant digits)")
    moved = max(abs(float(r["x"]) - float(ref[i % num_agents]["x"])) for i, r in enumerate(ref))
    check(moved > 0.5, f"{name}: the agents actually moved, so the comparison is not trivial")

    links_d = read_rows(os.path.join(csv_dir, "links.csv"))
    links_r = read_rows(os.path.join(sim, "links.csv"))
    lkey = lambda r: (int(r["step"]), int(r["i"]), int(r["j"]))  # noqa: E731
    links_d.sort(key=lkey)
    links_r.sort(key=lkey)
    check(links_d == links_r, f"{name}: all {len(links_r)} link states and delays equal skein-sim's")
    down = sum(1 for r in links_r if r["alive"] == "0")
    check(0 < down < len(links_r), f"{name}: links failed {down} times out of {len(links_r)}")
    print(f"{name} summary:", summary)


compare("paper_4", os.path.join(SOURCE, "config", "paper_switching_tau2.yaml"), 4, 300, 71)
compare("ring_16", os.path.join(SOURCE, "tests", "data", "lockstep_16_agents.yaml"), 16, 200, 77)
