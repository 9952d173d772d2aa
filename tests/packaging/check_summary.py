#!/usr/bin/python3
"""Checks the outcome of a packaging test's mission (deb_chroot.sh, arm64_qemu.sh): the ground
station's summary JSON and --stats-json, and each agent's --stats-json. Exit 0 if all pass."""
import argparse
import json
import math
import sys


def load(path):
    try:
        with open(path) as f:
            return json.loads(f.read())
    except (OSError, ValueError) as e:
        raise SystemExit(f"check_summary.py: cannot read {path}: {e}")


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("summary", help="skein-ground --json output")
    parser.add_argument("--agents", type=int, required=True, help="the scenario's N")
    parser.add_argument("--steps", type=int, required=True, help="the mission's steps")
    parser.add_argument("--ground-stats", help="skein-ground --stats-json file")
    parser.add_argument("--agent-stats", nargs="*", default=[], help="skein-agent --stats-json files")
    args = parser.parse_args()

    problems = []
    summary = load(args.summary)
    if summary.get("num_agents") != args.agents:
        problems.append(f"num_agents {summary.get('num_agents')}, expected {args.agents}")
    if summary.get("steps") != args.steps:
        problems.append(f"steps {summary.get('steps')}, expected {args.steps}")
    if summary.get("diverged") is not False:
        problems.append(f"diverged: {summary.get('diverged')}")
    rms = summary.get("final_rms_error_m")
    if not isinstance(rms, (int, float)) or not math.isfinite(rms):
        problems.append(f"final_rms_error_m not a finite number: {rms}")
    if args.ground_stats:
        ground = load(args.ground_stats)
        if ground.get("end") != "finished":
            problems.append(f"ground end {ground.get('end')}, expected finished")
        for key in ("lost_agents", "unfinished_agents"):
            if ground.get(key):
                problems.append(f"ground {key}: {ground.get(key)}")
        if ground.get("missing_agent_steps") != 0:
            problems.append(f"ground missing_agent_steps {ground.get('missing_agent_steps')}")
    for path in args.agent_stats:
        agent = load(path)
        if agent.get("steps_done") != args.steps:
            problems.append(f"{path}: steps_done {agent.get('steps_done')}, expected {args.steps}")
    if problems:
        print("check_summary.py: " + "; ".join(problems), file=sys.stderr)
        return 1
    print(f"mission ok: {args.agents} agents, {args.steps} steps, final RMS error {rms:.4g} m, "
          f"{len(args.agent_stats)} agent stats checked")
    return 0


if __name__ == "__main__":
    sys.exit(main())
