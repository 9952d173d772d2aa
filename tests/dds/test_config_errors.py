"""Malformed scenario and QoS files make every process exit 2 before touching the network, with an
error that starts with the file's location and the key path (file:line:col: key.path, the form every
config error has, see STYLE.md section 5); the wording of the reason is not checked."""
import re
import subprocess

import pytest
import yaml

from skein_launch import commands
from swarm_checks import QOS, repo_path

GOOD = repo_path("config", "paper_switching_tau2.yaml")
EXIT_CONFIG = 2
TIMEOUT_S = 30
SCENARIO_AT = r"bad\.yaml:\d+:\d+: link_model\.p\b"
QOS_AT = r"bad_qos\.yaml:\d+:\d+: topics\.mission\.durability\b"
CASES = {  # id: (role, own options, scenario, qos, what stderr must contain)
    "agent_scenario": ("agent", ["--id", "1"], "bad", "good", SCENARIO_AT),
    "netem_scenario": ("netem", [], "bad", "good", SCENARIO_AT),
    "ground_scenario": ("ground", [], "bad", "good", SCENARIO_AT),
    "agent_qos": ("agent", ["--id", "1"], "good", "bad", QOS_AT),
    "netem_qos": ("netem", [], "good", "bad", QOS_AT),
    "agent_id": ("agent", ["--id", "9"], "good", "good", r"--id\b"),
}


@pytest.fixture
def files(tmp_path):
    with open(GOOD, encoding="utf-8") as f:
        scenario = yaml.safe_load(f)
    scenario["link_model"]["p"] = 1.7
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(scenario, sort_keys=False))
    bad_qos = tmp_path / "bad_qos.yaml"
    bad_qos.write_text("domain_id: 42\ntopics:\n  mission: {durability: volatile}\n")
    return {"scenario": {"good": GOOD, "bad": str(bad)}, "qos": {"good": QOS, "bad": str(bad_qos)}}


@pytest.mark.parametrize("case", list(CASES))
def test_exits_2_naming_file_and_key(case, files, build_dir):
    role, own, scenario, qos, expected = CASES[case]
    argv = [commands.binary(build_dir, role), *own, "--config", files["scenario"][scenario],
            "--qos", files["qos"][qos]]
    p = subprocess.run(argv, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=TIMEOUT_S)
    assert p.returncode == EXIT_CONFIG, p.stderr
    assert re.search(expected, p.stderr), p.stderr
