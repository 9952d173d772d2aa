"""The skein binaries' names (the only place they are spelled) and the argv of every skein process
the launcher runs, per the process contract: options shared by the DDS processes, then each
binary's own."""
import os

BINARIES = {
    "agent": "skein-agent",
    "netem": "skein-netem",
    "ground": "skein-ground",
    "sim": "skein-sim",
    "analyze": "skein-analyze",
    "inject": "skein-inject",
    "cfsim": "skein-cfsim",
}
MATCH_TIMEOUT_S = 60.0  # how long skein-ground waits for the swarm's readers before publishing


class LaunchError(RuntimeError):
    """The swarm cannot be started or a one-shot tool failed (missing binary, bad option)."""


def binary(build, role):
    """Path of the binary for `role` (a BINARIES key) in the build dir; LaunchError if missing."""
    path = os.path.join(build, BINARIES[role])
    if not os.access(path, os.X_OK):
        raise LaunchError(f"{path} not found; build first (cmake --build --preset default)")
    return path


def shared_options(config, qos, domain=None):
    """--config, --qos and --domain, the same for every DDS process of one run."""
    argv = ["--config", config, "--qos", qos]
    return argv + (["--domain", str(domain)] if domain is not None else [])


def netem_argv(build, shared, mode, stats_json, rt_priority=0, relay="samples", startup_timeout_s=None):
    argv = [binary(build, "netem"), *shared, "--mode", mode, "--stats-json", stats_json]
    if relay != "samples":
        argv += ["--relay", relay]
    if startup_timeout_s is not None:
        argv += ["--startup-timeout", f"{startup_timeout_s:g}"]
    return argv + (["--rt-priority", str(rt_priority)] if rt_priority else [])


def agent_argv(build, shared, agent_id, mode, stats_json, no_netem=False, spread_ticks=False, rt_priority=0,
               extra=(), relay="samples", mission_timeout_s=None):
    argv = [binary(build, "agent"), *shared, "--id", str(agent_id), "--mode", mode, "--stats-json", stats_json]
    if mission_timeout_s is not None:
        argv += ["--mission-timeout", f"{mission_timeout_s:g}"]
    if no_netem:
        argv.append("--no-netem")
    if relay != "samples":
        argv += ["--relay", relay]
    if spread_ticks:
        argv += ["--tick-phase", "spread"]
    if rt_priority:
        argv += ["--rt-priority", str(rt_priority)]
    return argv + list(extra)


def ground_argv(build, shared, mode, db, stats_json, expect_readers, timeout_s, steps=None,
                match_timeout_s=MATCH_TIMEOUT_S, crazyflies=None, uplink="stream"):
    """skein-ground with --json: its stdout is the summary JSON. With `crazyflies` (a fleet file) it
    flies them too (--uplink stream or upload)."""
    argv = [binary(build, "ground"), *shared, "--mode", mode, "--db", db, "--json", "--stats-json", stats_json,
            "--timeout", f"{timeout_s:g}", "--expect-readers", str(expect_readers),
            "--match-timeout", f"{match_timeout_s:g}"]
    if crazyflies is not None:
        argv += ["--crazyflies", crazyflies, "--uplink", uplink]
    return argv + (["--steps", str(steps)] if steps is not None else [])


def cfsim_argv(build, fleet, stats_json):
    """skein-cfsim serving a SimulatedFleet (skein_launch.fleet)."""
    positions = ";".join(",".join(f"{v:g}" for v in p) for p in fleet.positions)
    return [binary(build, "cfsim"), "--count", str(fleet.count), "--base-port", str(fleet.base_port),
            "--host", fleet.host, "--initial-positions", positions, "--stats-json", stats_json]


def export_argv(build, db, out_dir):
    return [binary(build, "ground"), "export", "--db", db, "--out", out_dir]


def netem_set_argv(build, change, qos=None, domain=None):
    """Publishes a runtime change (a YAML file) to a running netem."""
    argv = [binary(build, "netem"), "set", change]
    if qos is not None:
        argv += ["--qos", qos]
    return argv + (["--domain", str(domain)] if domain is not None else [])


def sim_argv(build, config, steps, out_dir):
    return [binary(build, "sim"), "--config", config, "--steps", str(steps), "--out", out_dir, "--quiet"]
