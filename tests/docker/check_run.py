#!/usr/bin/python3
"""Judges a docker-compose swarm run from what it left: the ground station's summary JSON (its last
stdout line), its stats and SQLite recording, every agent's stats. Prints the start-up figures."""
import argparse
import json
import os
import sqlite3
import sys

# As tests/dds/test_realtime.py for tests/data/realtime_sigma005.yaml (400 steps, sigma 0.05 s).
RMS_BOUND_M = 0.1      # RMS formation error over the last 20%
START_ERROR_M = 0.5    # the run must start away from the formation
MIN_TICKS_FRACTION = 0.975


def fail(message):
    print(f"check_run.py: FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: {e}")


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--summary", required=True, help="file with the ground station's stdout")
    p.add_argument("--recordings", required=True, help="copy of the recordings volume")
    p.add_argument("--agents", type=int, required=True)
    p.add_argument("--steps", type=int, required=True)
    p.add_argument("--up-ns", type=int, required=True, help="CLOCK_REALTIME ns when `compose up` began")
    p.add_argument("--start-delay", type=float, default=5.0, help="skein-ground --start-delay (s)")
    args = p.parse_args()
    args.start_delay_ns = int(args.start_delay * 1e9)

    with open(args.summary, encoding="utf-8") as f:
        lines = [line for line in f.read().splitlines() if line.strip()]
    if not lines:
        fail("the ground station printed no summary")
    try:
        summary = json.loads(lines[-1])
    except ValueError:
        fail(f"the ground station's last stdout line is not JSON: {lines[-1]!r}")
    print("summary:", json.dumps(summary))
    if summary.get("diverged"):
        fail("the swarm diverged")
    if summary.get("num_agents") != args.agents or summary.get("steps") != args.steps:
        fail(f"summary of {summary.get('num_agents')} agents / {summary.get('steps')} steps, expected "
             f"{args.agents} / {args.steps}")
    if not summary.get("max_error_m", 0) > START_ERROR_M:
        fail(f"max_error_m {summary.get('max_error_m')} <= {START_ERROR_M}: the run started in formation")
    if not summary.get("rms_error_tail_m", float("inf")) < RMS_BOUND_M:
        fail(f"rms_error_tail_m {summary.get('rms_error_tail_m')} >= {RMS_BOUND_M} m")

    ground = read_json(os.path.join(args.recordings, "ground.json"))
    if ground.get("end") != "finished" or ground.get("lost_agents") or ground.get("unfinished_agents"):
        fail(f"ground station: end {ground.get('end')}, lost {ground.get('lost_agents')}, unfinished "
             f"{ground.get('unfinished_agents')}")
    for i in range(1, args.agents + 1):
        stats = read_json(os.path.join(args.recordings, f"agent_{i}.json"))
        if stats.get("mode") != "realtime" or stats.get("ticks", 0) < MIN_TICKS_FRACTION * args.steps:
            fail(f"agent {i}: mode {stats.get('mode')}, {stats.get('ticks')} ticks of {args.steps}")

    db = os.path.join(args.recordings, os.path.basename(ground.get("recording", "")))
    if not os.path.isfile(db):
        fail(f"no recording {db}")
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    seen = [r[0] for r in con.execute("SELECT DISTINCT agent FROM states ORDER BY agent")]
    if seen != list(range(1, args.agents + 1)):
        fail(f"agents recorded: {seen}, expected 1..{args.agents}")
    per_agent = dict(con.execute("SELECT agent, COUNT(*) FROM states GROUP BY agent"))
    if min(per_agent.values()) < MIN_TICKS_FRACTION * args.steps:
        fail(f"states recorded per agent: {per_agent}")
    start_ns = int(con.execute("SELECT value FROM meta WHERE key = 'mission_start_time_ns'").fetchone()[0])
    # Step 0 is each agent's initial state, sent when the mission arrives; step 1 the first control step.
    first_ns = con.execute("SELECT MIN(received_ns) FROM states WHERE step = 1").fetchone()[0]
    con.close()
    print(f"agents seen: {seen}; states per agent: {per_agent}")
    print(f"start-up from compose up: mission published {(start_ns - args.start_delay_ns - args.up_ns) / 1e9:.1f} s, "
          f"mission start (step 0) {(start_ns - args.up_ns) / 1e9:.1f} s, first step-1 state received "
          f"{(first_ns - args.up_ns) / 1e9:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
