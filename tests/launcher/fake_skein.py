"""Stand-ins for skein-agent, skein-netem and skein-ground in the launcher's unit tests: no DDS, but
the same options as the process contract (argparse rejects anything else with exit 2), a recording
in SQLite (WAL) with a states table, the summary JSON on stdout and --stats-json at exit.

Usage: fake_skein.py agent|netem|ground ARGS...  Environment knobs:
  FAKE_SKEIN_FAIL=NAME:CODE  that child (agent_2, netem) exits CODE after 0.2 s
  FAKE_SKEIN_AGENT_S         how long an agent runs (default 0.3 s)
  FAKE_SKEIN_NETEM_S         how long netem runs (default: until SIGTERM)
  FAKE_SKEIN_STEP_RATE       steps per second the ground station records (default 200)
"""
import argparse
import csv
import json
import os
import signal
import sqlite3
import sys
import time

import yaml

TICK_S = 0.005
VERDICTS = ("accepted", "non_finite", "out_of_range", "unknown_id", "spoofed", "future", "stale", "not_neighbour")
stop = []


def on_term(signo, frame):
    stop.append(signo)


def shared(ap, config_required=True):
    ap.add_argument("--config", required=config_required)
    ap.add_argument("--qos")
    ap.add_argument("--domain", type=int)
    ap.add_argument("--mode", choices=["lockstep", "realtime"], default="lockstep")
    ap.add_argument("--log-level", default="info")
    ap.add_argument("--stats-json")


def fail_if_asked(name):
    want, _, code = os.environ.get("FAKE_SKEIN_FAIL", "").partition(":")
    if want == name:
        time.sleep(0.2)
        print(f"fake {name}: failing with exit {code} as asked", file=sys.stderr, flush=True)
        sys.exit(int(code))


def run_until(seconds):
    end = time.monotonic() + seconds
    while not stop and time.monotonic() < end:
        time.sleep(TICK_S)


def write_stats(path, stats):
    if path:
        with open(path, "w", encoding="utf-8") as f:
            json.dump(stats, f)


def agent(argv):
    ap = argparse.ArgumentParser(prog="skein-agent")
    shared(ap)
    ap.add_argument("--id", type=int, required=True)
    ap.add_argument("--no-netem", action="store_true")
    ap.add_argument("--mission-timeout", type=float)
    ap.add_argument("--tick-phase")
    ap.add_argument("--rt-priority", type=int)
    ap.add_argument("--relay", choices=("samples", "realization"))
    ap.add_argument("--force", action="store_true")
    args = ap.parse_args(argv)
    fail_if_asked(f"agent_{args.id}")
    run_until(float(os.environ.get("FAKE_SKEIN_AGENT_S", "0.3")))
    stats = {"agent": args.id, "mode": args.mode, "argv": argv, "steps_done": 10,
             "verdicts": dict.fromkeys(VERDICTS, 0) | {"accepted": 20}, "rejected": 0, "stale_drops": 0,
             "stale_on_arrival": 0, "writes_refused": 0, "deadline_misses": 0, "link_changes": 0,
             "neighbour_steps": {}}
    if args.mode == "realtime":
        stats |= {"ticks": 10, "jitter_p50_us": 50, "jitter_p99_us": 200, "jitter_max_us": 300, "late_ticks": 0}
    write_stats(args.stats_json, stats)
    return 0


def netem(argv):
    if argv[:1] == ["set"]:
        ap = argparse.ArgumentParser(prog="skein-netem set")
        ap.add_argument("change")
        ap.add_argument("--qos")
        ap.add_argument("--domain", type=int)
        ap.parse_args(argv[1:])
        return 0
    ap = argparse.ArgumentParser(prog="skein-netem")
    shared(ap)
    ap.add_argument("--continuous-delay", action="store_true")
    ap.add_argument("--startup-timeout", type=float)
    ap.add_argument("--agent-timeout", type=float)
    ap.add_argument("--rt-priority", type=int)
    ap.add_argument("--relay", choices=("samples", "realization"))
    args = ap.parse_args(argv)
    fail_if_asked("netem")
    run_until(float(os.environ.get("FAKE_SKEIN_NETEM_S", "inf")))
    stats = {"mode": args.mode, "argv": argv, "steps": 10, "relayed": 1000000, "samples_per_s": 1000.0,
             "dropped_over_t_m": 0, "verdicts": dict.fromkeys(VERDICTS, 0), "rejected": 0, "writes_refused": 0,
             "changes_applied": 0, "changes_rejected": 0, "presumed_dead": []}
    if args.mode == "realtime":
        stats |= {"hold_lateness_p50_us": 40, "hold_lateness_p99_us": 90}
    write_stats(args.stats_json, stats)
    return 0


def ground(argv):
    if argv[:1] == ["export"]:
        ap = argparse.ArgumentParser(prog="skein-ground export")
        ap.add_argument("--db", required=True)
        ap.add_argument("--out", required=True)
        args = ap.parse_args(argv[1:])
        return export(args.db, args.out)
    ap = argparse.ArgumentParser(prog="skein-ground")
    shared(ap)
    ap.add_argument("--db", required=True)
    ap.add_argument("--steps", type=int)
    ap.add_argument("--start-delay", type=float)
    ap.add_argument("--expect-readers", type=int)
    ap.add_argument("--match-timeout", type=float)
    ap.add_argument("--step-timeout", type=float)
    ap.add_argument("--timeout", type=float)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    with open(args.config, encoding="utf-8") as f:
        scenario = yaml.safe_load(f)
    steps = args.steps or scenario.get("steps", 1000)
    rate = float(os.environ.get("FAKE_SKEIN_STEP_RATE", "200"))
    con = sqlite3.connect(args.db, isolation_level=None)
    con.execute("PRAGMA journal_mode=WAL")
    con.execute("CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT)")
    con.execute("CREATE TABLE states(step INTEGER NOT NULL, agent INTEGER NOT NULL, x, PRIMARY KEY(step, agent))")
    con.execute("INSERT INTO meta VALUES('mission_start_time_ns', ?)", (str(time.time_ns()),))
    t0 = time.monotonic()
    step = 0
    while step < steps and not stop:
        con.executemany("INSERT INTO states VALUES(?, ?, 0.0)",
                        [(step, i) for i in range(1, scenario["num_agents"] + 1)])
        step += 1
        time.sleep(max(0.0, t0 + step / rate - time.monotonic()))
    summary = {"steps": step, "num_agents": scenario["num_agents"], "diverged": False}
    if args.json:
        print(json.dumps(summary), flush=True)
    end = "interrupted" if stop else "finished"
    write_stats(args.stats_json, {"summary": summary, "argv": argv, "end": end, "recording": args.db})
    return 130 if stop else 0


def export(db, out):
    os.makedirs(out, exist_ok=True)
    con = sqlite3.connect(db)
    with open(os.path.join(out, "states.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["step", "agent", "x"])
        w.writerows(con.execute("SELECT step, agent, x FROM states ORDER BY step, agent"))
    return 0


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, on_term)
    roles = {"agent": agent, "netem": netem, "ground": ground}
    sys.exit(roles[sys.argv[1]](sys.argv[2:]))
