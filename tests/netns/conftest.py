"""Fixtures for the network-namespace tests: exit 77 (ctest's skip) unless root with `ip netns`, the
build dir (SKEIN_BUILD_DIR), a PKI when SKEIN_TEST_SECURITY is not off, and `lab_swarm`, which runs a
whole realtime swarm with each process in a namespace of its own and checks how it went."""
import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))

import netns_lab  # noqa: E402
from skein_launch import SwarmOptions, commands, pki as launch_pki, run_swarm  # noqa: E402

SECURITY = os.environ.get("SKEIN_TEST_SECURITY", "on") != "off"
SCENARIO = os.path.join(netns_lab.REPO, "tests", "data", "realtime_sigma005.yaml")
# As tests/dds/test_realtime.py: 4 agents, 400 steps of 0.05 s, from up to 2 m away.
RMS_BOUND_M = 0.1
START_ERROR_M = 0.5
MIN_TICKS = 390
NUM_AGENTS = 4
MIN_NEIGHBOUR_STEPS = 200  # of 400, each link up with p = 0.7 (measured ~350)


def pytest_configure(config):
    reason = netns_lab.unavailable_reason()
    if reason is not None:
        print(f"SKIPPED: {reason}", file=sys.stderr)
        pytest.exit(f"skipped: {reason}", returncode=netns_lab.SKIP_RETURN_CODE)


@pytest.fixture(scope="session")
def build_dir():
    build = os.path.abspath(os.environ.get("SKEIN_BUILD_DIR", os.path.join(netns_lab.REPO, "build")))
    for role in ("agent", "netem", "ground"):
        try:
            commands.binary(build, role)
        except commands.LaunchError as e:
            pytest.fail(f"{e} (set SKEIN_BUILD_DIR)")
    return build


@pytest.fixture(scope="session")
def pki(build_dir):
    """The PKI (skein-pki into <build>/pki, also $SKEIN_PKI_DIR), or None with security off."""
    if not SECURITY:
        return None
    try:
        return launch_pki.session_pki(build_dir, NUM_AGENTS)
    except commands.LaunchError as e:
        pytest.fail(f"skein-pki failed: {e}")


@pytest.fixture
def lab_swarm(build_dir, pki, tmp_path):
    """run(lab, qos) -> SwarmResult of SCENARIO in realtime mode across `lab`, asserted ok."""
    def run(lab, qos, name="swarm"):
        with netns_lab.processes_in_namespaces(lab):
            result = run_swarm(SwarmOptions(config=SCENARIO, build=build_dir, qos=qos, mode="realtime",
                                            out=str(tmp_path / name), match_timeout_s=30.0,
                                            clean_shm=False))
        if result.interrupted_by is not None:
            pytest.exit(f"interrupted by signal {result.interrupted_by}", returncode=result.exit_code)
        failed = [e.report() for e in result.failures] + ([result.ground.report()] if result.ground else [])
        assert result.ok, "\n".join(result.report_lines() + failed)
        return result
    return run


def ground_log(result):
    with open(result.layout.log("ground"), encoding="utf-8") as f:
        return f.read()


def check_mission(result):
    """Every agent matched before the mission went out, flew it to the end, and the swarm reached
    the formation (the bounds of tests/dds/test_realtime.py)."""
    log = ground_log(result)
    want = (f"mission readers {NUM_AGENTS + 1}/{NUM_AGENTS + 1}, state writers {NUM_AGENTS}/{NUM_AGENTS}, "
            "link-status writers 1/1 matched after")
    assert want in log, f"the ground station did not see the whole swarm before publishing:\n{log[-3000:]}"
    summary = result.summary
    assert not summary["diverged"]
    assert summary["max_error_m"] > START_ERROR_M, "the run started away from the formation"
    assert summary["rms_error_tail_m"] < RMS_BOUND_M
    ground = result.ground_stats
    assert ground["end"] == "finished" and summary["num_agents"] == NUM_AGENTS
    assert ground["lost_agents"] == [] and ground["unfinished_agents"] == [], ground
    for i in range(1, NUM_AGENTS + 1):
        stats = result.agent_stats[i]
        assert stats is not None, f"agent {i} wrote no stats"
        assert stats["mode"] == "realtime" and stats["ticks"] >= MIN_TICKS, f"agent {i}: {stats}"
        # Its two ring neighbours' states reached it through netem, across the bridge (p = 0.7).
        ring = {str(i % NUM_AGENTS + 1), str((i - 2) % NUM_AGENTS + 1)}
        heard = {j: n for j, n in stats["neighbour_steps"].items() if n >= MIN_NEIGHBOUR_STEPS}
        assert set(heard) == ring, f"agent {i} heard {stats['neighbour_steps']}, wants {sorted(ring)}"
