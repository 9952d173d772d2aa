"""A realtime swarm across network namespaces (netem, the ground station and each agent on a host
of its own, one bridge between them), DDS over UDPv4 with multicast (simple) discovery: every
agent is matched and the mission reaches the formation."""
from conftest import NUM_AGENTS, SECURITY, check_mission
import netns_lab


def test_swarm_across_namespaces_with_multicast_discovery(lab_swarm, tmp_path):
    with netns_lab.Lab(netns_lab.swarm_hosts(NUM_AGENTS), subnet=1, multicast=True) as lab:
        for host in lab.hosts:  # lo and the veth only: nothing else for Fast DDS to pick
            links = lab.interfaces(host)
            assert links.count("\n") == 2 and " lo:" in links and " eth0@" in links, links
        assert lab.multicast_passes("agent_1", "ground")
        qos = netns_lab.write_qos(str(tmp_path / "qos_udp.yaml"), "simple", SECURITY)
        result = lab_swarm(lab, qos)
    check_mission(result)
