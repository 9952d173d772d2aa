#!/usr/bin/python3
"""launch.py: start a whole swarm on this machine as separate processes -- N agents, netem and the
ground station -- wait for the mission to finish, stop everything cleanly, print the summary JSON,
and (with --plots) export the recording and draw the paper's figures.

Every process is a real Fast DDS participant; they talk only over DDS. SIGTERM, SIGINT and SIGHUP
stop every process and exit with 128 + the signal number. The work is done by the skein_launch
package next to this file; run with /usr/bin/python3 (python3-yaml, python3-psutil).
"""
import argparse
import json
import os
import shlex
import subprocess
import sys

from skein_launch import LaunchError, ScenarioError, SwarmOptions, kill_action, run_swarm, tools
from skein_launch.swarm import DEFAULT_BUILD, agent_name

HERE = os.path.dirname(os.path.abspath(__file__))
EXIT_USAGE = 2


def say(message):
    print(f"skein-launch: {message}", file=sys.stderr, flush=True)


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", required=True, help="swarm scenario YAML")
    ap.add_argument("--qos", help="DDS settings YAML (default: qos.yaml next to the scenario if there is "
                                  "one, else the repository's config/qos.yaml)")
    ap.add_argument("--build", default=DEFAULT_BUILD, help="build directory with the binaries")
    ap.add_argument("--mode", choices=["lockstep", "realtime"], default="lockstep")
    ap.add_argument("--no-netem", action="store_true", help="realtime only: agents read each other directly")
    ap.add_argument("--domain", type=int, help="DDS domain id override (isolates concurrent swarms)")
    ap.add_argument("--out", default="out/run", help="directory for the recording, logs, stats, CSVs and plots")
    ap.add_argument("--steps", type=int, help="override the scenario's number of steps (skein-ground --steps)")
    ap.add_argument("--plots", action="store_true", help="export CSVs and draw the figures")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds before giving up (0: never)")
    ap.add_argument("--startup-timeout", type=float,
                    help="seconds every process waits for the others at start-up (the ground for the swarm's "
                         "readers, agents and netem for the mission; default 60 each). Raise it for "
                         "100 or more agents on one host")
    ap.add_argument("--kill-agent", type=int, help="test hook: kill -9 this agent id after --kill-after s")
    ap.add_argument("--kill-after", type=float, default=2.0)
    ap.add_argument("--kill-at-step", type=int,
                    help="test hook: kill the agent once the recording has reached this step instead")
    ap.add_argument("--spread-ticks", action="store_true",
                    help="realtime: stagger the agents' ticks over half a period (skein-agent --tick-phase spread; "
                         "the default now, kept for old scripts)")
    ap.add_argument("--rt-priority", type=int, default=0,
                    help="realtime: SCHED_FIFO priority for the agents' and netem's loops (needs CAP_SYS_NICE)")
    ap.add_argument("--crazyflies", help="fleet file (crazyswarm2-style crazyflies.yaml): the ground station "
                    "flies these Crazyflies with the swarm (realtime)")
    ap.add_argument("--uplink", choices=["stream", "upload"], default="stream",
                    help="stream setpoints from the agents' live states, or upload each UAV's planned flight")
    ap.add_argument("--cfsim", action="store_true",
                    help="serve the fleet's udp:// robots with skein-cfsim (simulated Crazyflies)")
    ap.add_argument("--extra-agent-args", default="", help="extra arguments for every agent (shell-quoted)")
    return ap.parse_args(argv)


def options_from(args):
    return SwarmOptions(
        config=args.config, build=os.path.abspath(args.build), qos=args.qos, mode=args.mode, no_netem=args.no_netem,
        domain=args.domain, out=args.out, steps=args.steps, timeout_s=args.timeout, spread_ticks=args.spread_ticks,
        rt_priority=args.rt_priority, extra_agent_args=shlex.split(args.extra_agent_args),
        crazyflies=args.crazyflies, uplink=args.uplink, cfsim=args.cfsim,
        **({} if args.startup_timeout is None else
           {"match_timeout_s": args.startup_timeout, "startup_timeout_s": args.startup_timeout}))


def kill_hooks(args):
    if args.kill_agent is None:
        return []
    if args.kill_at_step is not None:
        return [kill_action(agent_name(args.kill_agent), at_step=args.kill_at_step)]
    return [kill_action(agent_name(args.kill_agent), after_s=args.kill_after)]


def plot(result, build):
    """CSVs from the recording, then plot_recording.py with this interpreter."""
    layout = result.layout
    tools.export_csv(build, layout.db, layout.csv)
    subprocess.run([sys.executable, os.path.join(HERE, "plot_recording.py"), "--dir", layout.csv,
                    "--out", layout.plots], check=True)


def main(argv=None):
    args = parse_args(argv)
    options = options_from(args)
    try:
        result = run_swarm(options, actions=kill_hooks(args))
    except (ScenarioError, LaunchError) as e:
        say(str(e))
        return EXIT_USAGE
    for line in result.report_lines():
        say(line)
    if result.interrupted_by is not None or not result.ground_ok:  # run_swarm has said why
        return result.exit_code
    print(json.dumps(result.summary, indent=2))
    if result.failures:
        say(f"processes that failed: {', '.join(e.name for e in result.failures)} (see {result.layout.logs})")
    if args.plots:
        try:
            plot(result, options.build)
        except (LaunchError, subprocess.CalledProcessError) as e:
            say(f"plots failed: {e}")
            return 1
    return result.exit_code


if __name__ == "__main__":
    sys.exit(main())
