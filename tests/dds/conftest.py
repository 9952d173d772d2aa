"""Fixtures for the real-process DDS tests: the build dir (SKEIN_BUILD_DIR, else build/), a DDS
Security PKI for the whole session (`pki`, automatic: skein-pki into <build>/pki, and SKEIN_PKI_DIR
pointing at it, so every process, the launcher's and a test's own, finds its certificate), one DDS
domain per test, and `swarm`, which runs a whole swarm with the skein_launch package into the test's
tmp dir and fails the test, with every process's end, unless the run went well."""
import os

import pytest

from swarm_checks import QOS, repo_path
from skein_launch import SwarmOptions, commands, pki as launch_pki, run_swarm

# Identities the session's PKI starts with; a swarm with more agents gets them from the launcher.
PKI_AGENTS = 16

# One DDS domain per test, so that what one test leaves behind cannot disturb the next.
DOMAINS = {
    "test_lockstep_bitexact::test_equals_skein_sim[paper_4]": 71,
    "test_realtime::test_reaches_the_formation": 72,
    "test_realtime::test_reaches_the_formation_with_the_link_draws_applied_by_the_agents": 76,
    "test_bad_samples::test_bad_samples_are_rejected_and_never_used": 73,
    "test_stale_and_dead::test_samples_older_than_t_m_are_dropped_and_counted": 74,
    "test_stale_and_dead::test_the_survivors_of_a_killed_agent_converge": 75,
    "test_lockstep_bitexact::test_equals_skein_sim[ring_16]": 77,
    "test_uplink::test_deployment_lands_the_drones_at_the_scaled_targets[case1]": 78,
    "test_uplink::test_deployment_lands_the_drones_at_the_scaled_targets[case2]": 79,
    "test_uplink::test_the_circle_is_streamed_and_tracked": 80,
    "test_uplink::test_an_uploaded_trajectory_is_flown": 81,
    "test_uplink::test_a_plan_outside_the_geofence_is_refused_before_anything_is_sent": 82,
    "test_security::test_a_participant_without_credentials_reads_and_writes_nothing": 90,
    "test_security::test_agent_3s_certificate_cannot_publish_as_agent_2": 91,
    "test_security::test_spoof_checks_still_hold_with_security_off": 92,
    "test_interop::test_a_cyclone_reader_reads_the_swarm_and_a_cyclone_forger_is_refused": 93,
    "test_interop::test_with_security_only_a_cyclone_reader_with_a_skein_certificate_reads": 94,
}


@pytest.fixture(scope="session")
def build_dir():
    build = os.path.abspath(os.environ.get("SKEIN_BUILD_DIR", repo_path("build")))
    for role in ("agent", "netem", "ground", "sim", "inject", "cfsim"):
        try:
            commands.binary(build, role)
        except commands.LaunchError as e:
            pytest.fail(f"{e} (set SKEIN_BUILD_DIR)")
    return build


@pytest.fixture(scope="session", autouse=True)
def pki(build_dir):
    """The session's PKI directory (made or completed by skein-pki; also $SKEIN_PKI_DIR)."""
    try:
        return launch_pki.session_pki(build_dir, PKI_AGENTS)
    except commands.LaunchError as e:
        pytest.fail(f"skein-pki failed: {e}")


@pytest.fixture
def domain(request):
    key = f"{request.node.module.__name__}::{request.node.name}"
    if key not in DOMAINS:
        pytest.fail(f"give {key} a DDS domain of its own in tests/dds/conftest.py DOMAINS")
    return DOMAINS[key]


@pytest.fixture
def swarm(build_dir, domain, tmp_path):
    """run(config, name="swarm", actions=(), **SwarmOptions fields) -> SwarmResult, asserted ok. The QoS
    file is config/qos.yaml (secured) unless qos= says otherwise."""
    def run(config, name="swarm", actions=(), **options):
        options.setdefault("qos", QOS)
        result = run_swarm(SwarmOptions(config=config, build=build_dir, domain=domain,
                                        out=str(tmp_path / name), **options), actions=actions)
        if result.interrupted_by is not None:  # Ctrl-C or SIGTERM: end the session, not just this test
            pytest.exit(f"interrupted by signal {result.interrupted_by}", returncode=result.exit_code)
        failed = [e.report() for e in result.failures] + ([result.ground.report()] if result.ground else [])
        assert result.ok, "\n".join(result.report_lines() + failed)
        return result
    return run
