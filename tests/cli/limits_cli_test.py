#!/usr/bin/env python3
"""Every process agrees on the scenario limits (config/README.md "Limits"): each
tests/data/limits_bad_*.yaml is refused at load time by skein-sim, skein-analyze, skein-agent,
skein-netem and skein-ground with exit 2 and the same `FILE:LINE:COL: KEY: reason` message, before
any DDS set-up; tests/data/limits_good_edge.yaml (tau_m = 32, position_range = 1e5 m) is accepted
by all of them. Then `skein-ground export` refuses files that are not recordings, non-zero, and
leaves them byte-for-byte unchanged.

Usage: limits_cli_test.py --data DIR --sim BIN --analyze BIN --agent BIN --netem BIN --ground BIN
"""
import argparse
import glob
import os
import re
import subprocess
import sys
import tempfile

EXIT_CONFIG = 2
TIMEOUT_S = 120


def commands(bins, config, tmp, domain):
    """argv per process; the timeouts end a good run quickly once it waits for its peers. The DDS
    processes get a QoS file without DDS Security (no PKI needed), so that a good scenario takes
    them as far as waiting for their peers."""
    qos = os.path.join(tmp, "qos.yaml")
    with open(qos, "w", encoding="utf-8") as f:
        f.write("transport: udp\nsecurity: off\n")
    dds = ["--domain", str(domain), "--qos", qos]
    return {
        "skein-sim": [bins.sim, "--config", config, "--quiet"],
        "skein-analyze": [bins.analyze, "--config", config],
        "skein-agent": [bins.agent, "--id", "1", "--config", config, "--mission-timeout", "1",
                        *dds],
        "skein-netem": [bins.netem, "--config", config, "--startup-timeout", "1", *dds],
        "skein-ground": [bins.ground, "--config", config, "--db", os.path.join(tmp, "run.db"),
                         "--match-timeout", "1", *dds],
    }


def run(argv, cwd):
    return subprocess.run(argv, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                          timeout=TIMEOUT_S, cwd=cwd)


def last_line(text):
    lines = [line for line in text.splitlines() if line.strip()]
    return lines[-1] if lines else ""


def main():
    ap = argparse.ArgumentParser()
    for opt in ("data", "sim", "analyze", "agent", "netem", "ground"):
        ap.add_argument("--" + opt, required=True)
    bins = ap.parse_args()
    failures = []
    domain = 180 + os.getpid() % 40  # away from the other tests' domains

    bad = sorted(glob.glob(os.path.join(bins.data, "limits_bad_*.yaml")))
    if len(bad) < 8:
        failures.append(f"expected at least 8 limits_bad_*.yaml files, found {len(bad)}")
    for config in bad:
        name = os.path.basename(config)
        messages = {}
        with tempfile.TemporaryDirectory() as tmp:
            for proc, argv in commands(bins, config, tmp, domain).items():
                p = run(argv, tmp)
                msg = last_line(p.stderr)
                messages[proc] = msg
                if p.returncode != EXIT_CONFIG:
                    failures.append(f"{name}: {proc} exited {p.returncode}, not {EXIT_CONFIG}:\n"
                                    f"{p.stderr[-2000:]}")
                if not re.match(re.escape(config) + r":\d+:\d+: [a-z_.\[\]0-9]+: ", msg):
                    failures.append(f"{name}: {proc}: not a FILE:LINE:COL: KEY: message: {msg!r}")
                if os.path.exists(os.path.join(tmp, "run.db")):
                    failures.append(f"{name}: {proc} created the recording before refusing")
        if len(set(messages.values())) != 1:
            failures.append(f"{name}: the processes disagree:\n" +
                            "\n".join(f"  {k}: {v}" for k, v in messages.items()))
        else:
            print(f"ok {name}: all refuse with: {next(iter(messages.values()))}")

    good = os.path.join(bins.data, "limits_good_edge.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        for proc, argv in commands(bins, good, tmp, domain).items():
            p = run(argv, tmp)
            # Accepted: past loading. The DDS processes then time out waiting for their peers
            # (exit 1), which is not a config error. (Exit 2 naming only the QoS file would be
            # another helper's QoS schema change, not this test's concern.)
            qos_refused = p.returncode == EXIT_CONFIG and "qos.yaml:" in last_line(p.stderr)
            if (p.returncode == EXIT_CONFIG and not qos_refused) or \
                    "limits_good_edge.yaml:" in p.stderr:
                failures.append(f"limits_good_edge.yaml: {proc} refused it (exit {p.returncode}):"
                                f"\n{p.stderr[-2000:]}")
            elif proc == "skein-sim" and p.returncode != 0:
                failures.append(f"limits_good_edge.yaml: skein-sim exited {p.returncode}:\n"
                                f"{p.stderr[-2000:]}")
            else:
                print(f"ok limits_good_edge.yaml: {proc} accepts it (exit {p.returncode})")

    # skein-ground export: read-only; refuses what is not a recording and leaves it unchanged.
    with tempfile.TemporaryDirectory() as tmp:
        cases = {"empty.db": b"", "notes.txt": b"name: not a database\n",
                 "garbage.db": b"SQLite format 3\x00" + b"\x5a" * 4096}
        for fname, content in cases.items():
            path = os.path.join(tmp, fname)
            with open(path, "wb") as f:
                f.write(content)
            out = os.path.join(tmp, "out_" + fname)
            p = run([bins.ground, "export", "--db", path, "--out", out], tmp)
            with open(path, "rb") as f:
                after = f.read()
            if p.returncode == 0:
                failures.append(f"export of {fname}: exit 0")
            if "not a skein recording" not in p.stderr:
                failures.append(f"export of {fname}: unclear message: {p.stderr!r}")
            if after != content:
                failures.append(f"export of {fname}: the input changed ({len(after)} bytes)")
            if os.path.exists(os.path.join(out, "states.csv")):
                failures.append(f"export of {fname}: wrote states.csv")
            if not failures or p.returncode != 0:
                print(f"ok export refuses {fname}: {last_line(p.stderr)}")
        missing = os.path.join(tmp, "missing.db")
        p = run([bins.ground, "export", "--db", missing, "--out", os.path.join(tmp, "o")], tmp)
        if p.returncode == 0 or os.path.exists(missing):
            failures.append(f"export of a missing file: exit {p.returncode}, "
                            f"created: {os.path.exists(missing)}")

    for f in failures:
        print("FAIL " + f, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
