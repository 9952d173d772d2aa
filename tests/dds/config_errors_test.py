#!/usr/bin/env python3
"""Malformed scenario and QoS files give clear errors from every process (file, key path, reason)
and exit code 2, before touching the network."""
import os
import re
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from swarm_test_lib import BUILD, SOURCE, check, run  # noqa: E402

work = tempfile.mkdtemp(prefix="skein_cfg_")
bad_scenario = os.path.join(work, "bad.yaml")
with open(os.path.join(SOURCE, "config", "paper_switching_tau2.yaml"), encoding="utf-8") as f:
    text = f.read()
with open(bad_scenario, "w", encoding="utf-8") as f:
    f.write(text.replace("p: 0.7", "p: 1.7"))
bad_qos = os.path.join(work, "bad_qos.yaml")
with open(bad_qos, "w", encoding="utf-8") as f:
    f.write("domain_id: 42\ntopics:\n  mission: {durability: volatile}\n")
good = os.path.join(SOURCE, "config", "paper_switching_tau2.yaml")
qos = os.path.join(SOURCE, "config", "qos.yaml")
cases = [
    (["skein_agent", "--id", "1", "--config", bad_scenario, "--qos", qos], r"bad\.yaml:\d+:\d+: link_model\.p: .*\[0, 1\]"),
    (["skein_netem", "--config", bad_scenario, "--qos", qos], r"bad\.yaml:\d+:\d+: link_model\.p"),
    (["skein_ground", "--config", bad_scenario, "--qos", qos], r"bad\.yaml:\d+:\d+: link_model\.p"),
    (["skein_agent", "--id", "1", "--config", good, "--qos", bad_qos], r"bad_qos\.yaml:\d+:\d+: topics\.mission\.durability: "),
    (["skein_netem", "--config", good, "--qos", bad_qos], r"bad_qos\.yaml:\d+:\d+: topics\.mission\.durability"),
    (["skein_agent", "--id", "9", "--config", good, "--qos", qos], r"--id must be in 1\.\.4"),
]
for argv, pattern in cases:
    p = run([os.path.join(BUILD, argv[0]), *argv[1:]], timeout=30, check=False)
    check(p.returncode == 2, f"{argv[0]} exits 2 (got {p.returncode})")
    check(re.search(pattern, p.stderr) is not None, f"{argv[0]} says /{pattern}/: {p.stderr.strip()[:160]}")
