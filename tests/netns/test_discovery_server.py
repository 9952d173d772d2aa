"""A realtime swarm across network namespaces whose bridge drops multicast (as Wi-Fi access points
that filter it do) and with no multicast route: simple discovery finds nobody there, while with a
Fast DDS discovery server on a host of its own (the QoS of config/qos_discovery_server.yaml with
that host's address) every agent is matched and the mission reaches the formation. With DDS Security
on the swarm test is skipped: a secured server gets a GUID prefix derived from its certificate, not
the one skein's clients derive from `server_id`, and no secured swarm has matched through it yet."""
import os
import subprocess

import pytest

from conftest import NUM_AGENTS, SCENARIO, SECURITY, check_mission
import netns_lab
from skein_launch import commands

SERVER_HOST = "dserver"
NEGATIVE_MATCH_TIMEOUT_S = 4


def test_without_multicast_simple_discovery_finds_nobody(build_dir, pki, tmp_path):
    """The control: across this LAN a ground station and an agent with simple discovery never match."""
    with netns_lab.Lab(["ground", "agent_1"], subnet=2, multicast=False) as lab:
        assert not lab.multicast_passes("agent_1", "ground"), "the bridge let multicast through"
        qos = netns_lab.write_qos(str(tmp_path / "qos_udp.yaml"), "simple", SECURITY)
        shared = commands.shared_options(SCENARIO, qos)
        agent_log = open(tmp_path / "agent_1.log", "w", encoding="utf-8")
        agent = subprocess.Popen(lab.exec_prefix("agent_1") + commands.agent_argv(
            build_dir, shared, 1, "realtime", str(tmp_path / "agent_1.json"), no_netem=True),
            stdin=subprocess.DEVNULL, stdout=agent_log, stderr=subprocess.STDOUT)
        try:
            ground = subprocess.run(lab.exec_prefix("ground") + commands.ground_argv(
                build_dir, shared, "realtime", str(tmp_path / "g.db"), str(tmp_path / "g.json"), expect_readers=1,
                timeout_s=1, steps=1, match_timeout_s=NEGATIVE_MATCH_TIMEOUT_S),
                stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=60)
        finally:
            agent.terminate()
            agent.wait(timeout=10)
            agent_log.close()
    want = f"after {NEGATIVE_MATCH_TIMEOUT_S} s only mission readers 0/1, state writers 0/{NUM_AGENTS}"
    assert want in ground.stderr, ground.stderr[-3000:]


@pytest.mark.skipif(SECURITY, reason="a secured discovery server does not work yet (module docstring); "
                    "run with SKEIN_TEST_SECURITY=off")
def test_swarm_across_namespaces_with_a_discovery_server(lab_swarm, pki, tmp_path):
    hosts = netns_lab.swarm_hosts(NUM_AGENTS, extra=[SERVER_HOST])
    with netns_lab.Lab(hosts, subnet=3, multicast=False) as lab:
        assert not lab.multicast_passes("agent_1", "ground"), "the bridge let multicast through"
        for host in lab.hosts:
            routes = subprocess.run(lab.exec_prefix(host) + ["ip", "route", "show", "table", "all"],
                                    capture_output=True, text=True, check=True).stdout
            assert "224.0.0.0/4" not in routes, routes
        qos = netns_lab.write_qos(str(tmp_path / "qos_discovery_server.yaml"), "server", SECURITY,
                                  server=lab.address(SERVER_HOST))
        server = netns_lab.DiscoveryServer(lab, SERVER_HOST, os.path.join(tmp_path, "server.log"))
        with server:
            result = lab_swarm(lab, qos)
    # Fast DDS 2.9.1's server died (SIGSEGV) on the type objects skein's participants once sent.
    assert not server.crashed(), f"the discovery server ended with {server.proc.returncode}"
    check_mission(result)
