"""ground_station/launch.py over the fake binaries: prints the summary JSON, keeps the kill test
hook, passes a start-up timeout on, exits 2 on a bad scenario, and SIGTERM stops the whole swarm (exit 143)."""
import json
import os
import signal
import subprocess
import sys

import psutil

import children

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), os.pardir, os.pardir))
LAUNCH = os.path.join(REPO, "ground_station", "launch.py")
SWARM_PROCESSES = 5  # netem, 3 agents, ground
EXIT_TIMEOUT_S = 20


def launch(fake_build, scenario, out, *extra, env=None):
    argv = [sys.executable, LAUNCH, "--config", scenario, "--build", fake_build, "--out", str(out), *extra]
    return subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "FAKE_SKEIN_NETEM_S": "0.7", **(env or {})})


def test_prints_the_summary_and_kills_an_agent_on_purpose(fake_build, scenario, tmp_path):
    p = launch(fake_build, scenario, tmp_path / "out", "--domain", "5", "--steps", "100",
               "--kill-agent", "2", "--kill-at-step", "10", env={"FAKE_SKEIN_AGENT_S": "1"})
    out, err = p.communicate(timeout=EXIT_TIMEOUT_S)
    assert p.returncode == 0, err
    assert json.loads(out) == {"steps": 100, "num_agents": 3, "diverged": False}
    assert "killed by SIGKILL (killed on purpose): agent_2" in err


def test_a_startup_timeout_reaches_the_agents_and_zero_is_refused(fake_build, scenario, tmp_path):
    p = launch(fake_build, scenario, tmp_path / "out", "--startup-timeout", "90")
    _, err = p.communicate(timeout=EXIT_TIMEOUT_S)
    assert p.returncode == 0, err
    with open(tmp_path / "out" / "agent_1_stats.json", encoding="utf-8") as f:
        argv = json.load(f)["argv"]
    assert argv[argv.index("--mission-timeout") + 1] == "90"
    p = launch(fake_build, scenario, tmp_path / "out0", "--startup-timeout", "0")
    _, err = p.communicate(timeout=EXIT_TIMEOUT_S)
    assert p.returncode == 2 and "startup timeout must be > 0 s" in err


def test_a_bad_scenario_exits_2_naming_the_file(fake_build, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("sigma: 0.1\n")
    p = launch(fake_build, str(bad), tmp_path / "out")
    _, err = p.communicate(timeout=EXIT_TIMEOUT_S)
    assert p.returncode == 2 and f"{bad}: num_agents: missing" in err


def test_sigterm_stops_the_whole_swarm(fake_build, scenario, tmp_path):
    p = launch(fake_build, scenario, tmp_path / "out", "--steps", "100000", env={"FAKE_SKEIN_AGENT_S": "60"})
    launcher = psutil.Process(p.pid)
    children.wait_for(lambda: len(launcher.children()) == SWARM_PROCESSES)
    pids = [c.pid for c in launcher.children(recursive=True)]
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=EXIT_TIMEOUT_S)
    assert p.returncode == 128 + signal.SIGTERM, err
    assert [pid for pid in pids if not children.gone(pid)] == []
