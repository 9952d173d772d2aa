#!/usr/bin/python3
"""Writes a docker-compose file for one skein swarm: the PKI (when the QoS file has security on),
netem, one service per agent (ids 1..N, N = the scenario's num_agents) and the ground station.
docker/docker-compose.yml is this script's output for config/paper_switching_tau2.yaml."""
import argparse
import difflib
import os
import sys

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
DEFAULT_CONFIG = os.path.join(REPO, "config", "paper_switching_tau2.yaml")
CONFIG_DIR = os.path.join(REPO, "config")
IMAGE = "${SKEIN_IMAGE:-skein:latest}"  # compose substitutes it: SKEIN_IMAGE=skein:test docker-compose ...
IN_CONFIG = "/opt/skein/config"         # where the image has config/, and the mount replaces it
IN_SCENARIO = "/opt/skein/scenario"     # a scenario or QoS file from outside config/ is mounted here
PKI = "/var/lib/skein/pki"
RECORDINGS = "/var/lib/skein/recordings"
STOP_GRACE = "20s"                      # the processes finish their stats and recording on SIGTERM


class Flow(list):
    """A list written on one line (the commands)."""


def _flow(dumper, data):
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=True)


yaml.SafeDumper.add_representer(Flow, _flow)


def fail(message):
    print(f"compose-swarm.py: {message}", file=sys.stderr)
    sys.exit(2)


def load_yaml(path, what):
    try:
        with open(path, encoding="utf-8") as f:
            doc = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        fail(f"cannot read the {what} {path}: {e}")
    if not isinstance(doc, dict):
        fail(f"{path}: the {what} is not a YAML mapping")
    return doc


def num_agents(config):
    n = load_yaml(config, "scenario").get("num_agents")
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        fail(f"{config}: num_agents must be an integer >= 1, not {n!r}")
    return n


def security_on(qos):
    """As skein::config reads it: `security: off|false`, or security.enabled: false, turns it off."""
    sec = load_yaml(qos, "QoS file").get("security", True)
    if isinstance(sec, bool):
        return sec
    return not (isinstance(sec, dict) and sec.get("enabled", True) is False)


def rel(path, base):
    """A host path as the compose file spells it: relative to the file's directory."""
    r = os.path.relpath(os.path.abspath(path), base)
    return r if r.startswith(".") else "./" + r


def inside(path, mounts, out_dir):
    """Where a host file is seen in the containers: under config/'s mount, else mounted by itself."""
    if os.path.dirname(path) == CONFIG_DIR:
        return f"{IN_CONFIG}/{os.path.basename(path)}"
    target = f"{IN_SCENARIO}/{os.path.basename(path)}"
    mounts.append(f"{rel(path, out_dir)}:{target}:ro")
    return target


def build(args):
    config, out_dir = os.path.abspath(args.config), os.path.abspath(args.base_dir)
    n = args.agents if args.agents is not None else num_agents(config)
    if args.agents is not None and args.agents != num_agents(config):
        fail(f"--agents {args.agents}, but {args.config} has num_agents {num_agents(config)}: the ids "
             "1..N must be the scenario's agents (write a scenario with num_agents: N)")
    # A name in config/, or a path: a QoS file outside config/ is mounted on its own, as a scenario.
    qos_host = os.path.join(CONFIG_DIR, args.qos) if os.sep not in args.qos else os.path.abspath(args.qos)
    if not os.path.isfile(qos_host):
        fail(f"--qos {args.qos}: no such file" + ("" if os.sep in args.qos else f" in {CONFIG_DIR}"))
    secured = security_on(qos_host)
    mounts = [f"{rel(CONFIG_DIR, out_dir)}:{IN_CONFIG}:ro"]
    scenario, qos = inside(config, mounts, out_dir), inside(qos_host, mounts, out_dir)
    shared = ["--config", scenario, "--qos", qos, "--mode", args.mode]
    if args.domain is not None:
        shared += ["--domain", str(args.domain)]

    def service(command, pki_rw=False, recordings=True):
        s = {"image": args.image, "command": Flow(command)}
        volumes = list(mounts)
        if secured:
            volumes.append(f"pki:{PKI}" + ("" if pki_rw else ":ro"))
        if recordings:
            volumes.append(f"recordings:{RECORDINGS}")
        s["volumes"] = volumes
        if pki_rw:
            s["network_mode"] = "none"  # skein-pki only writes files
        elif args.host_network:
            s["network_mode"] = "host"
            s["ipc"] = "host"  # the host's /dev/shm: Fast DDS's shared-memory transport works
        else:
            s["networks"] = ["swarm"]
        if secured and not pki_rw:
            s["depends_on"] = {"pki": {"condition": "service_completed_successfully"}}
        s["stop_grace_period"] = STOP_GRACE
        return s

    services = {}
    if secured:
        # Once per PKI volume (idempotent: identities are only added, never replaced).
        services["pki"] = service(["skein-pki", "--dir", PKI, "--agents", str(n), "--quiet"], pki_rw=True,
                                  recordings=False)
    services["netem"] = service(["skein-netem", *shared, "--stats-json", f"{RECORDINGS}/netem.json"])
    for i in range(1, n + 1):
        services[f"agent_{i}"] = service(["skein-agent", *shared, "--id", str(i),
                                          "--stats-json", f"{RECORDINGS}/agent_{i}.json"])
    ground = ["skein-ground", *shared, "--json", "--stats-json", f"{RECORDINGS}/ground.json",
              "--expect-readers", str(n + 1)]
    if args.steps is not None:
        ground += ["--steps", str(args.steps)]
    services["ground"] = service(ground)  # --db: skein_<scenario>_<UTC time>.db in its workdir
    doc = {"services": services, "volumes": {"recordings": {}, **({"pki": {}} if secured else {})}}
    if not args.host_network:
        doc["networks"] = {"swarm": {}}
    return doc, n, secured


def regenerate_command(args):
    """The options that shape the file (not where it is written), as one would type them."""
    cmd = ["docker/compose-swarm.py", "--config", os.path.relpath(os.path.abspath(args.config), REPO)]
    if args.qos != ("qos.yaml" if args.host_network else "qos_udp.yaml"):
        cmd += ["--qos", args.qos if os.sep not in args.qos else os.path.relpath(os.path.abspath(args.qos), REPO)]
    if args.mode != "realtime":
        cmd += ["--mode", args.mode]
    if args.steps is not None:
        cmd += ["--steps", str(args.steps)]
    if args.domain is not None:
        cmd += ["--domain", str(args.domain)]
    if args.image != IMAGE:
        cmd += ["--image", args.image]
    if args.host_network:
        cmd.append("--host-network")
    return " ".join(cmd) + " -o FILE"


def header(args, n, secured):
    security = ("DDS Security on: the pki service makes the PKI once into the volume pki" if secured
                else "DDS Security OFF (the QoS file says so): any container on the network can join")
    transport = ("host network and IPC: every transport of the QoS file, shared memory included" if args.host_network
                 else "one bridge network: UDP (shared memory does not cross containers)")
    return (f"# skein swarm of {n} agents for docker-compose (1.29+), written by docker/compose-swarm.py;\n"
            f"# regenerate, do not edit: {regenerate_command(args)}\n"
            f"# {security};\n# {transport}.\n"
            "# Run: SKEIN_IMAGE=skein:latest docker-compose -f THIS up; the summary JSON is the last line of\n"
            "# `docker logs $(docker-compose -f THIS ps -q ground) 2>/dev/null`; recordings: volume recordings.\n")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0] + " " + " ".join(__doc__.splitlines()[1:]))
    p.add_argument("--config", default=DEFAULT_CONFIG,
                   help="scenario YAML (default config/paper_switching_tau2.yaml); outside config/ it is "
                   "mounted on its own")
    p.add_argument("--agents", type=int, help="check that the scenario has this many agents")
    p.add_argument("--qos", default=None, help="QoS file: a name in config/ (default qos_udp.yaml; with "
                   "--host-network qos.yaml) or a path")
    p.add_argument("--mode", choices=("realtime", "lockstep"), default="realtime")
    p.add_argument("--steps", type=int, help="skein-ground --steps: override the scenario's step count")
    p.add_argument("--domain", type=int, help="DDS domain of every process (default: the QoS file's); with "
                   "--host-network, one no other swarm on the host uses")
    p.add_argument("--image", default=IMAGE, help=f"image of every service (default {IMAGE})")
    p.add_argument("--host-network", action="store_true",
                   help="network_mode: host and ipc: host (shared memory between containers)")
    p.add_argument("-o", "--output", help="file to write (default stdout)")
    p.add_argument("--check", metavar="FILE", help="write nothing; exit 1 (with a diff) unless FILE is exactly "
                   "what would be written")
    p.add_argument("--base-dir", help="directory the file's relative paths start from (default: the output's "
                   "directory, else the current one)")
    args = p.parse_args(argv)
    if args.qos is None:
        args.qos = "qos.yaml" if args.host_network else "qos_udp.yaml"
    if args.steps is not None and args.steps < 1:
        fail(f"--steps must be >= 1, not {args.steps}")
    if args.domain is not None and not 0 <= args.domain <= 232:
        fail(f"--domain must be in 0..232, not {args.domain}")
    if args.output and args.check:
        fail("--output and --check exclude each other")
    target = args.output or args.check
    if args.base_dir is None:
        args.base_dir = os.path.dirname(os.path.abspath(target)) if target else os.getcwd()
    doc, n, secured = build(args)
    text = header(args, n, secured) + yaml.safe_dump(doc, sort_keys=False, width=110)
    if args.check:
        try:
            with open(args.check, encoding="utf-8") as f:
                old = f.read()
        except OSError as e:
            fail(f"--check: {e}")
        if old != text:
            sys.stdout.writelines(difflib.unified_diff(old.splitlines(True), text.splitlines(True), args.check,
                                                       "generated"))
            print(f"compose-swarm.py: {args.check} is not what it generates; regenerate it with: "
                  f"{regenerate_command(args).replace('FILE', args.check)}", file=sys.stderr)
            return 1
        print(f"compose-swarm.py: {args.check} is up to date")
        return 0
    if args.output:
        with open(args.output, "w", encoding="utf-8") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
