"""tests/bench/swarm_scale_bench.py runs its swarm through skein_launch: over the fake binaries one
short configuration goes through start, sampling, stats and report without errors."""
import json
import os
import subprocess
import sys

import yaml

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), os.pardir, os.pardir))
BENCH = os.path.join(REPO, "tests", "bench", "swarm_scale_bench.py")
TIMEOUT_S = 30


def test_one_configuration_end_to_end(fake_build, tmp_path):
    report = tmp_path / "scale.json"
    p = subprocess.run([sys.executable, BENCH, "--build", fake_build, "--configs", "3x10", "--flight-s", "1",
                        "--work", str(tmp_path / "work"), "--json", str(report)],
                       capture_output=True, text=True, timeout=TIMEOUT_S,
                       env={**os.environ, "FAKE_SKEIN_NETEM_S": "0.8"})
    assert p.returncode == 0, p.stderr
    (config,) = json.loads(report.read_text())["configs"]
    assert config["errors"] == []
    assert config["agents"]["ticks"] == 30 and config["agents"]["accepted_samples"] == 60
    assert config["mission_start_time_ns"] > 0 and config["samples_taken"] > 0
    scenario = yaml.safe_load(open(config["scenario"]))
    assert scenario["topology"] == {"kind": "ring"} and "edges" not in scenario
    assert "== summary ==" in p.stdout
