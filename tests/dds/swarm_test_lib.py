"""Helpers for the real-process DDS tests: run the launcher, skein-sim and the exporter, read CSVs."""
import csv
import json
import os
import subprocess
import sys

BUILD = os.environ.get("SKEIN_BUILD_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "build"))
SOURCE = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
LAUNCH = os.path.join(SOURCE, "ground_station", "launch.py")


def run(argv, timeout=600, check=True):
    print("+", " ".join(argv), flush=True)
    p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=timeout)
    if check and p.returncode != 0:
        sys.stdout.write(p.stdout[-4000:])
        sys.stderr.write(p.stderr[-4000:])
        raise SystemExit(f"command failed with exit {p.returncode}: {' '.join(argv)}")
    return p


def launch(config, out, domain, mode="lockstep", steps=None, extra=()):
    argv = [sys.executable, LAUNCH, "--config", config, "--build", BUILD, "--out", out, "--mode", mode,
            "--domain", str(domain), "--qos", os.path.join(SOURCE, "config", "qos.yaml")]
    if steps:
        argv += ["--steps", str(steps)]
    p = run(argv + list(extra))
    return json.loads(p.stdout)


def export(out):
    csv_dir = os.path.join(out, "csv")
    run([os.path.join(BUILD, "skein_ground"), "export", "--db", os.path.join(out, "recording.sqlite"),
         "--out", csv_dir])
    return csv_dir


def read_rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def log_text(out, name):
    with open(os.path.join(out, "logs", name + ".log"), encoding="utf-8") as f:
        return f.read()


def check(cond, message):
    if not cond:
        raise SystemExit("FAILED: " + message)
    print("ok:", message, flush=True)
