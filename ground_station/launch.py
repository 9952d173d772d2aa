#!/usr/bin/env python3
"""skein_launch: start a whole swarm on this machine as separate processes -- N agents, netem and
the ground station -- wait for the mission to finish, stop everything cleanly, print the summary,
and (optionally) export the recording and draw the paper's figures.

Every process is a real Fast DDS participant; they talk only over DDS.
"""
import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
MATCH_TIMEOUT_S = 60  # realtime: how long skein_ground waits for the mission readers to match


def find_binary(build, name):
    path = os.path.join(build, name)
    if not os.path.exists(path):
        sys.exit(f"skein_launch: {path} not found; build first (cmake --build --preset default)")
    return path


def num_agents(config):
    # The authoritative parse happens in the processes; this only sizes the launch.
    with open(config, encoding="utf-8") as f:
        for line in f:
            m = re.match(r"\s*num_agents\s*:\s*(\d+)", line)
            if m:
                return int(m.group(1))
    sys.exit(f"skein_launch: {config}: no num_agents")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", required=True, help="swarm scenario YAML")
    ap.add_argument("--qos", help="DDS settings YAML (default: qos.yaml next to the scenario if there is "
                                  "one, else the repository's config/qos.yaml)")
    ap.add_argument("--build", default=os.path.join(HERE, "..", "build"), help="build directory with the binaries")
    ap.add_argument("--mode", choices=["lockstep", "realtime"], default="lockstep")
    ap.add_argument("--no-netem", action="store_true", help="realtime only: agents read each other directly")
    ap.add_argument("--domain", type=int, help="DDS domain id override (isolates concurrent swarms)")
    ap.add_argument("--out", default="out/run", help="directory for the recording, logs, CSVs and plots")
    ap.add_argument("--steps", type=int, help="override the number of steps (writes a copy of the config)")
    ap.add_argument("--plots", action="store_true", help="export CSVs and draw the figures")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds before giving up")
    ap.add_argument("--kill-agent", type=int, help="test hook: kill -9 this agent id after --kill-after s")
    ap.add_argument("--kill-after", type=float, default=2.0)
    ap.add_argument("--spread-ticks", action="store_true",
                    help="realtime: stagger the agents' ticks over half a period (skein_agent --tick-phase spread)")
    ap.add_argument("--rt-priority", type=int, default=0,
                    help="realtime: SCHED_FIFO priority for the agents' and netem's loops (needs CAP_SYS_NICE)")
    ap.add_argument("--kill-at-step", type=int,
                    help="test hook: kill the agent once netem's log reports this step instead (lockstep)")
    ap.add_argument("--extra-agent-args", default="", help="extra arguments for every agent")
    args = ap.parse_args()

    build = os.path.abspath(args.build)
    out = os.path.abspath(args.out)
    logs = os.path.join(out, "logs")
    os.makedirs(logs, exist_ok=True)
    config = os.path.abspath(args.config)
    if args.steps:
        with open(config, encoding="utf-8") as f:
            text = re.sub(r"(?m)^steps\s*:.*$", f"steps: {args.steps}", f.read())
        config = os.path.join(out, "scenario.yaml")
        with open(config, "w", encoding="utf-8") as f:
            f.write(text)
    if args.qos:
        qos = os.path.abspath(args.qos)
    else:
        qos = os.path.join(os.path.dirname(os.path.abspath(args.config)), "qos.yaml")
        if not os.path.exists(qos):
            qos = os.path.join(HERE, os.pardir, "config", "qos.yaml")
        qos = os.path.normpath(qos)
    n = num_agents(config)
    common = ["--config", config, "--qos", qos]
    if args.domain is not None:
        common += ["--domain", str(args.domain)]
    db = os.path.join(out, "recording.sqlite")
    for suffix in ("", "-wal", "-shm"):
        if os.path.exists(db + suffix):
            os.remove(db + suffix)

    if shutil.which("fastdds"):
        # Segments left by a killed run would otherwise linger.
        subprocess.run(["fastdds", "shm", "clean"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    procs = {}

    def start(name, argv):
        log = open(os.path.join(logs, name + ".log"), "w", encoding="utf-8")
        procs[name] = (subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT), log)

    print(f"skein_launch: {n} agents, mode {args.mode}{', no netem' if args.no_netem else ''}; logs in {logs}",
          file=sys.stderr)
    rt = ["--rt-priority", str(args.rt_priority)] if args.rt_priority and args.mode == "realtime" else []
    if not args.no_netem:
        start("netem", [find_binary(build, "skein_netem"), *common, "--mode", args.mode, *rt,
                        "--stats-json", os.path.join(out, "netem_stats.json")])
    for i in range(1, n + 1):
        extra = args.extra_agent_args.split() if args.extra_agent_args else []
        argv = [find_binary(build, "skein_agent"), *common, "--id", str(i), "--mode", args.mode, *rt, *extra]
        if args.no_netem:
            argv.append("--no-netem")
        if args.spread_ticks and args.mode == "realtime":
            argv += ["--tick-phase", "spread"]
        if args.mode == "realtime":
            argv += ["--stats-json", os.path.join(out, f"agent_{i}_stats.json")]
        start(f"agent_{i}", argv)
    summary_path = os.path.join(out, "summary.json")
    ground_out = open(summary_path, "w", encoding="utf-8")
    ground_log = open(os.path.join(logs, "ground.log"), "w", encoding="utf-8")
    ground = subprocess.Popen([find_binary(build, "skein_ground"), *common, "--db", db, "--mode", args.mode,
                               "--json", "--timeout", str(args.timeout),
                               "--expect-readers", str(n if args.no_netem else n + 1),
                               "--match-timeout", str(MATCH_TIMEOUT_S)],
                              stdout=ground_out, stderr=ground_log)

    killed = False

    def kill_due():
        if args.kill_at_step is None:
            return time.monotonic() - t0 > args.kill_after
        try:
            with open(os.path.join(logs, "netem.log"), encoding="utf-8") as f:
                steps = [int(m.group(1)) for m in re.finditer(r"step (\d+)/", f.read())]
        except OSError:
            return False
        return bool(steps) and max(steps) >= args.kill_at_step
    t0 = time.monotonic()
    rc = None
    try:
        while rc is None:
            rc = ground.poll()
            if args.kill_agent and not killed and kill_due():
                procs[f"agent_{args.kill_agent}"][0].send_signal(signal.SIGKILL)
                killed = True
                print(f"skein_launch: killed agent {args.kill_agent} (test hook)", file=sys.stderr)
            if time.monotonic() - t0 > args.timeout + MATCH_TIMEOUT_S + 30:
                ground.terminate()
            time.sleep(0.1)
    except KeyboardInterrupt:
        ground.send_signal(signal.SIGINT)
        rc = ground.wait()
    ground_out.close()

    # Give the others a moment to finish on their own, then stop them.
    deadline = time.monotonic() + 10
    for name, (p, log) in procs.items():
        try:
            p.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.terminate()
    for name, (p, log) in procs.items():
        try:
            p.wait(timeout=5)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
        log.close()
    bad = [name for name, (p, _) in procs.items()
           if p.returncode not in (0, -signal.SIGTERM) and not (killed and name == f"agent_{args.kill_agent}")]

    try:
        with open(summary_path, encoding="utf-8") as f:
            summary = json.load(f)
    except (OSError, ValueError):
        summary = None
    if rc != 0 or summary is None:
        print(f"skein_launch: the ground station failed (exit {rc}); see {logs}/ground.log", file=sys.stderr)
        with open(os.path.join(logs, "ground.log"), encoding="utf-8") as f:
            sys.stderr.write(f.read()[-3000:])
        return 1
    print(json.dumps(summary, indent=2))
    if bad:
        print(f"skein_launch: processes that exited with an error: {', '.join(bad)} (see {logs})", file=sys.stderr)
    if args.plots:
        csv_dir = os.path.join(out, "csv")
        subprocess.run([find_binary(build, "skein_ground"), "export", "--db", db, "--out", csv_dir], check=True)
        plot = os.path.join(HERE, "plot_recording.py")
        subprocess.run(["/usr/bin/python3", plot, "--dir", csv_dir, "--out", os.path.join(out, "plots")], check=True)
    return 0 if not bad else 1


if __name__ == "__main__":
    sys.exit(main())
