#!/usr/bin/python3
"""Discovery time to a fully matched swarm (the ground station's "... matched after X s": every
agent's mission reader and state writer, netem's reader and link writer) for N agents, with simple
(multicast) discovery and with a Fast DDS discovery server, each process in a network namespace of
its own on one bridge (tests/netns/netns_lab.py). Root only. Prints a table (and --json)."""
import argparse
import json
import os
import re
import shutil
import statistics
import sys
import tempfile
import time

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), os.pardir))
sys.path.insert(0, os.path.join(REPO, "tests", "netns"))

import netns_lab  # noqa: E402
from skein_launch import SwarmOptions, run_swarm  # noqa: E402

MATCHED = re.compile(r"matched after ([0-9.]+) s")
SERVER_HOST = "dserver"
SINGLE_HOST = "host"


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--build", default=os.path.join(REPO, "build"), help="build dir with the skein binaries")
    p.add_argument("--agents", default="4,16,64", help="comma-separated swarm sizes (default 4,16,64)")
    p.add_argument("--discovery", default="simple,server", help="simple, server or both (default)")
    p.add_argument("--layout", choices=("per-process", "single-host"), default="per-process",
                   help="a namespace per process (default), or every process in one namespace")
    p.add_argument("--repeat", type=int, default=1, help="runs per cell (median reported)")
    p.add_argument("--steps", type=int, default=10, help="mission steps after the match (sigma 0.2 s)")
    p.add_argument("--match-timeout", type=float, default=120.0, help="skein-ground --match-timeout [s]")
    p.add_argument("--security", choices=("off", "on"), default="off", help="DDS Security (default off)")
    p.add_argument("--out", default=None, help="keep the runs' logs here (default: a temp dir, removed)")
    p.add_argument("--json", default=None, help="also write the figures to this JSON file")
    a = p.parse_args(argv)
    a.agents = [int(n) for n in a.agents.split(",")]
    a.discovery = [d for d in a.discovery.split(",")]
    if any(d not in ("simple", "server") for d in a.discovery):
        p.error("--discovery takes simple and/or server")
    if any(n < 1 or n > 240 for n in a.agents) or a.repeat < 1 or a.steps < 1:
        p.error("--agents in 1..240, --repeat and --steps >= 1")
    return a


def scenario(path, n):
    with open(path, "w", encoding="utf-8") as f:
        f.write(f"# discovery_time_bench: {n} agents on a ring, 5 Hz.\nname: discovery_n{n}\n"
                f"num_agents: {n}\nsigma: 0.2\ntopology: {{kind: ring}}\ndelays: {{t_m: 0.4}}\n")
    return path


def one_run(args, n, mode, out):
    """{'ground_s': the ground's own figure, 'launch_s': from all processes started to the match
    line (0.1 s resolution), 'ok': the run ended well} for one swarm."""
    os.makedirs(out, exist_ok=True)
    config = scenario(os.path.join(out, "scenario.yaml"), n)
    extra = [SERVER_HOST] if mode == "server" else []
    if args.layout == "per-process":
        hosts, host_of = netns_lab.swarm_hosts(n, extra), None
    else:
        hosts, host_of = [SINGLE_HOST], (lambda name: SINGLE_HOST)
    seen = {}

    def on_poll(run):
        if "launch_s" in seen:
            return
        try:
            with open(run.layout.log("ground"), encoding="utf-8") as f:
                m = MATCHED.search(f.read())
        except OSError:
            return
        if m:
            seen["launch_s"], seen["ground_s"] = run.elapsed_s, float(m.group(1))

    with netns_lab.Lab(hosts, subnet=9, multicast=(mode == "simple")) as lab:
        server_host = SERVER_HOST if args.layout == "per-process" else SINGLE_HOST
        qos = netns_lab.write_qos(os.path.join(out, "qos.yaml"), mode, args.security == "on",
                                  server=lab.address(server_host) if mode == "server" else None)
        options = SwarmOptions(config=config, build=args.build, qos=qos, mode="realtime", out=os.path.join(out, "run"),
                               steps=args.steps, match_timeout_s=args.match_timeout, clean_shm=False)
        server = (netns_lab.DiscoveryServer(lab, server_host, os.path.join(out, "server.log"))
                  if mode == "server" else None)
        if server:
            server.__enter__()
        try:
            with netns_lab.processes_in_namespaces(lab, host_of):
                result = run_swarm(options, on_poll=on_poll, log=lambda m: None)
        finally:
            if server:
                server.__exit__()
    if result.interrupted_by is not None:
        sys.exit(128 + result.interrupted_by)
    out = {"ground_s": seen.get("ground_s"), "launch_s": seen.get("launch_s"), "ok": result.ok}
    if not result.ok:  # discovery may still have been timed; say how the run ended
        out["ends"] = "; ".join(result.report_lines())
    return out


def median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def fmt(v):
    return "timeout" if v is None else f"{v:.2f}"


def main(argv):
    args = parse_args(argv)
    reason = netns_lab.unavailable_reason()
    if reason:
        print(f"discovery_time_bench: {reason}", file=sys.stderr)
        return 2
    keep = args.out is not None
    base = args.out or tempfile.mkdtemp(prefix="skein_discovery_bench_")
    rows = []
    try:
        for mode in args.discovery:
            for n in args.agents:
                runs = []
                for r in range(args.repeat):
                    t = time.monotonic()
                    runs.append(one_run(args, n, mode, os.path.join(base, f"{mode}_n{n}_{r}")))
                    print(f"  {mode} N={n} run {r + 1}: {runs[-1]} ({time.monotonic() - t:.0f} s wall)",
                          file=sys.stderr, flush=True)
                rows.append({"discovery": mode, "agents": n, "layout": args.layout,
                             "ground_matched_s": median([x["ground_s"] for x in runs]),
                             "since_launch_s": median([x["launch_s"] for x in runs]),
                             "runs_ok": sum(x["ok"] for x in runs), "runs": len(runs)})
    finally:
        if not keep:
            shutil.rmtree(base, ignore_errors=True)
    print(f"{'discovery':<10} {'agents':>6} {'ground matched [s]':>19} {'since launch [s]':>17} {'runs ok':>8}")
    for row in rows:
        print(f"{row['discovery']:<10} {row['agents']:>6} {fmt(row['ground_matched_s']):>19} "
              f"{fmt(row['since_launch_s']):>17} {row['runs_ok']:>4}/{row['runs']}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=2)
    return 0 if all(r["ground_matched_s"] is not None for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
