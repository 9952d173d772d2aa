#!/usr/bin/python3
"""uplink_bench: one ground station streaming setpoints to N simulated Crazyflies.

For each N (default 4, 16, 49) it writes a scenario of N agents on a ring holding a grid formation
(5 m apart, 0.25 m in the room at the paper's 1/20; sigma = 0.2 s, p = 0.9, t_m = 0.4 s, 20 s of
flight) and a fleet file of N udp:// Crazyflies, then runs netem + N agents + skein-ground
--crazyflies (streaming at 20 Hz per UAV) + skein-cfsim --count N with the skein_launch package,
and reads the ground station's and skein-cfsim's stats JSON:

- setpoints/s: setpoints the simulated drones received, over the streaming time;
- drops: setpoints the ground station sent that no drone received;
- latency p50/p99: from an agent's state publication (its source time) to the first setpoint the
  ground station sent from that state (skein-ground's uplink report);
- tracking RMS: |pose - setpoint| over the flight, worst UAV.

Anchor (issue): crazyswarm users report 0.5-1 s with 16 drones; target p99 < 50 ms at 49 drones.
Run with /usr/bin/python3 (python3-yaml, python3-psutil).
"""
import argparse
import json
import math
import os
import sys
import tempfile

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(SOURCE, "ground_station"))

from skein_launch import SwarmOptions, run_swarm  # noqa: E402

SPACING_M = 5.0
SCALE = 0.05
RATE_HZ = 20
STEPS = 100
SIGMA_S = 0.2
LATENCY_P99_TARGET_MS = 50.0


def grid(n):
    cols = math.ceil(math.sqrt(n))
    x0 = -(cols - 1) / 2 * SPACING_M
    return [[x0 + (i % cols) * SPACING_M, x0 + (i // cols) * SPACING_M, 0.0] for i in range(n)]


def write_inputs(n, tmp, base_port):
    offsets = grid(n)
    # Start 1 m off the formation, in a fixed pattern, so the swarm moves a little at first.
    initial = [[p[0] + (0.5 if i % 2 else -0.5), p[1] + (0.5 if i % 3 else -0.5), 0.0] for i, p in enumerate(offsets)]
    scenario = {
        "name": f"uplink_bench_{n}", "num_agents": n, "sigma": SIGMA_S, "gains": {"k1": 0.08, "k2": 0.13},
        "topology": {"kind": "ring"}, "link_model": {"kind": "bernoulli", "p": 0.9},
        "delays": {"t_m": 0.4, "internal": {"default": {"kind": "uniform"}},
                   "channel": {"default": {"kind": "uniform"}}},
        "formation": {"kind": "offsets", "offsets": offsets},
        "initial": {"kind": "explicit", "positions": initial}, "seed": 1, "steps": STEPS,
    }
    offset = [0.0, 0.0, 1.0]
    # skein_agent: explicit, since safe_dump sorts the names (cf10 before cf2).
    robots = {f"cf{i + 1}": {"enabled": True, "uri": f"udp://127.0.0.1:{base_port + i}", "skein_agent": i + 1,
                             "initial_position": [offset[0] + SCALE * p[0], offset[1] + SCALE * p[1], 0.0]}
              for i, p in enumerate(initial)}
    fleet = {"robots": robots,
             "skein": {"scale": SCALE, "offset": offset, "rate_hz": RATE_HZ, "min_separation": 0.1,
                       "geofence": {"min": [-1.5, -1.5, 0], "max": [1.5, 1.5, 2]}}}
    paths = os.path.join(tmp, f"scenario_{n}.yaml"), os.path.join(tmp, f"fleet_{n}.yaml")
    for path, doc in zip(paths, (scenario, fleet)):
        with open(path, "w", encoding="utf-8") as f:
            yaml.safe_dump(doc, f)
    return paths


def run_one(n, args, tmp):
    scenario, fleet = write_inputs(n, tmp, args.base_port)
    result = run_swarm(SwarmOptions(config=scenario, build=args.build, mode="realtime", domain=args.domain,
                                    out=os.path.join(tmp, f"run_{n}"), crazyflies=fleet, cfsim=True,
                                    timeout_s=180))
    if not result.ok or not result.ground_stats or not result.cfsim_stats:
        raise SystemExit(f"N = {n}: the run failed: " + "; ".join(result.report_lines()))
    uplink = result.ground_stats["uplink"]
    sent = sum(u["setpoints"] for u in uplink["uavs"])
    received = sum(d["setpoints"] for d in result.cfsim_stats["drones"])
    streamed_s = STEPS * SIGMA_S + 5.0  # the mission plus skein-ground's default start delay
    return {
        "uavs": n, "rate_hz_per_uav": RATE_HZ, "setpoints_sent": sent, "setpoints_received": received,
        "setpoints_per_s": received / streamed_s, "expected_per_s": n * RATE_HZ, "drops": sent - received,
        "latency_p50_ms": uplink["latency_p50_ms"], "latency_p99_ms": uplink["latency_p99_ms"],
        "tracking_rms_worst_m": max(u["tracking_rms_m"] for u in uplink["uavs"]),
        "landing": uplink["landing"], "load_avg_1m": os.getloadavg()[0],
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(SOURCE, "build"), help="build directory with the binaries")
    ap.add_argument("--uavs", default="4,16,49", help="comma-separated fleet sizes")
    ap.add_argument("--domain", type=int, default=87, help="DDS domain")
    ap.add_argument("--base-port", type=int, default=19850, help="UDP port of the first simulated drone")
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args(argv)
    args.build = os.path.abspath(args.build)
    results = []
    with tempfile.TemporaryDirectory(prefix="skein_uplink_bench_") as tmp:
        for n in (int(x) for x in args.uavs.split(",")):
            r = run_one(n, args, tmp)
            results.append(r)
            print(f"N = {n:2d}: {r['setpoints_per_s']:7.1f} setpoints/s (expected {r['expected_per_s']}), "
                  f"drops {r['drops']}, latency p50 {r['latency_p50_ms']:.2f} ms p99 {r['latency_p99_ms']:.2f} ms"
                  f"{'' if r['latency_p99_ms'] < LATENCY_P99_TARGET_MS else ' (target p99 < 50 ms NOT met)'}, "
                  f"tracking RMS worst {r['tracking_rms_worst_m'] * 1000:.1f} mm, load {r['load_avg_1m']:.1f}",
                  flush=True)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(results, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
