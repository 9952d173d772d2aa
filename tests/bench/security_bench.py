#!/usr/bin/python3
"""What DDS Security costs: skein-hop-bench (raw hop, agent -> netem -> agent) run with the QoS file's
security on and, from a copy with `security: off`, off, in one invocation, alternating (on, off, on,
off, ... --rounds times) so that a change in the host's load hits both alike. For each run: the hop
latencies skein-hop-bench measures (p50/p99 per case) and the CPU time of the bench and all its
processes (publisher, subscriber, netem; user + system, from wait4's rusage of the whole tree).

  /usr/bin/python3 tests/bench/security_bench.py --build build --json security.json
  /usr/bin/python3 tests/bench/security_bench.py --build build --samples 200 --rounds 1   # quicker

Needs a build with SKEIN_BUILD_BENCHMARKS=ON (skein-hop-bench, skein-netem) and makes the PKI with
skein-pki if needed (SKEIN_PKI_DIR or the default location). Not part of ctest."""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, os.pardir, os.pardir))
sys.path.insert(0, os.path.join(REPO, "ground_station"))

from skein_launch import pki  # noqa: E402


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(REPO, "build"))
    ap.add_argument("--qos", default=os.path.join(REPO, "config", "qos.yaml"), help="the secured QoS file")
    ap.add_argument("--samples", type=int, default=500)
    ap.add_argument("--warmup", type=int, default=50)
    ap.add_argument("--rate", type=float, default=50.0)
    ap.add_argument("--rounds", type=int, default=2, help="on/off pairs")
    ap.add_argument("--domain", type=int, default=89)
    ap.add_argument("--json", help="write the results here")
    return ap.parse_args(argv)


def qos_off(qos, directory):
    """A copy of `qos` with security off (the `security:` key replaced, every other key kept)."""
    import yaml
    with open(qos, encoding="utf-8") as f:
        doc = yaml.safe_load(f) or {}
    doc["security"] = {"enabled": False}
    if doc.get("profiles_file") and not os.path.isabs(doc["profiles_file"]):
        doc["profiles_file"] = os.path.join(os.path.dirname(os.path.abspath(qos)), doc["profiles_file"])
    path = os.path.join(directory, "qos_security_off.yaml")
    with open(path, "w", encoding="utf-8") as f:
        yaml.safe_dump(doc, f, sort_keys=False)
    return path


def run_hop_bench(args, qos, out_json):
    """skein-hop-bench with `qos`; returns (its JSON, CPU seconds of its whole process tree, wall s)."""
    argv = [os.path.join(args.build, "skein-hop-bench"), "--qos", qos, "--domain", str(args.domain),
            "--samples", str(args.samples), "--warmup", str(args.warmup), "--rate", f"{args.rate:g}",
            "--json", out_json]
    t0 = time.monotonic()
    proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.monotonic() - t0
    stderr = proc.stderr.read().decode(errors="replace")
    proc.stderr.close()
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"skein-hop-bench failed ({os.waitstatus_to_exitcode(status)}):\n{stderr[-3000:]}")
    # ru_* of wait4 covers the bench and every descendant it waited for (its children wait for theirs).
    with open(out_json, encoding="utf-8") as f:
        return json.load(f), usage.ru_utime + usage.ru_stime, wall


def summarize(runs):
    """Median over the runs of one setting: per case p50/p99 latency, and CPU per run."""
    cases = {}
    for doc, _, _ in runs:
        for c in doc["cases"]:
            cases.setdefault(c["name"], []).append(c)
    out = {"cpu_s": statistics.median(cpu for _, cpu, _ in runs),
           "wall_s": statistics.median(wall for _, _, wall in runs), "cases": {}}
    for name, cs in cases.items():
        out["cases"][name] = {
            "p50_us": statistics.median(c["latency_us"]["p50"] for c in cs),
            "p99_us": statistics.median(c["latency_us"]["p99"] for c in cs),
            "received": sum(c["received"] for c in cs), "expected": sum(c["expected"] for c in cs)}
    return out


def main(argv=None):
    args = parse_args(argv)
    enabled, _ = pki.security_of(args.qos)
    if not enabled:
        raise SystemExit(f"{args.qos} has security off; give the secured QoS file")
    pki.ensure_pki(args.build, args.qos, 2)
    results = {"on": [], "off": []}
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="skein_security_bench_") as tmp:
        off = qos_off(args.qos, tmp)
        for r in range(args.rounds):
            for setting, qos in (("on", args.qos), ("off", off)):
                print(f"round {r + 1}/{args.rounds}: security {setting}", file=sys.stderr, flush=True)
                results[setting].append(run_hop_bench(args, qos, os.path.join(tmp, f"{setting}_{r}.json")))
    summary = {k: summarize(v) for k, v in results.items()}
    doc = {"bench": "security_bench", "rate_hz": args.rate, "samples": args.samples, "rounds": args.rounds,
           "qos": args.qos, "loadavg_before": load_before, "loadavg_after": os.getloadavg(),
           "cpu_definition": "user+system CPU seconds of skein-hop-bench and all its processes, median per run",
           "latency_definition": "skein-hop-bench's: reception - source time - imposed delay, median of p50/p99",
           "security_on": summary["on"], "security_off": summary["off"]}
    print(f"{'case':<10} {'p50 on':>9} {'p50 off':>9} {'p99 on':>9} {'p99 off':>9}  [us]")
    for name in summary["on"]["cases"]:
        a, b = summary["on"]["cases"][name], summary["off"]["cases"][name]
        print(f"{name:<10} {a['p50_us']:>9.0f} {b['p50_us']:>9.0f} {a['p99_us']:>9.0f} {b['p99_us']:>9.0f}")
    print(f"CPU per hop-bench run: {summary['on']['cpu_s']:.2f} s on, {summary['off']['cpu_s']:.2f} s off; "
          f"wall {summary['on']['wall_s']:.1f} s on, {summary['off']['wall_s']:.1f} s off; "
          f"load {load_before[0]:.1f} -> {os.getloadavg()[0]:.1f}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(doc, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
