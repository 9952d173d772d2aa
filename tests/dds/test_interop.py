"""Another DDS vendor on a skein swarm: Cyclone DDS 0.10 (skein-cyclone-peer, a C program built with
Cyclone's idlc from idl/skein.idl), over UDP, in a realtime swarm.
(a) Without security, its reader gets every agent's states with sane values and the durable mission,
    and a Cyclone writer's forged states of agent 2 (from another identity's partition) are refused
    and counted by netem and the ground station, and never recorded.
(b) With DDS Security, its reader holding skein's tool certificate (read-only permissions) gets the
    states and the mission from every participant; one without credentials gets nothing."""
import json
import os

import pytest

from skein_launch import Supervisor
from swarm_checks import SECURED_SKIP, SECURED_SKIP_REASON, insecure_text, recorded_states, repo_path

CONFIG = repo_path("tests", "data", "realtime_sigma005.yaml")
SIGMA_S = 0.05            # the scenario's step period
STEPS = 400               # its steps
AGENTS = 4
MIN_STATES = 390          # of each agent's 401 (steps 0..400): best effort over loopback UDP
RMS_BOUND_M = 0.1         # as test_realtime: the formation is reached despite the forger
READ_S = 120              # the reader stops when every agent published the last step, or then
FORGE_S = 40              # the forger writes this long: through the whole mission
OUTSIDER_S = 60           # a reader that gets nothing listens this long: the whole mission
# skein-pki's read-only identity for other vendors (why this name: common/tools/skein-pki, TOOL_ID).
TOOL_IDENTITY = "skein_tool_892700"
FORGED_X = 123.456        # skein-cyclone-peer's forged position (kForgedX)
# Offered to skein's timed readers, which request DEADLINE = 3 sigma: a writer offering a longer
# one (or none) is refused at matching, as Fast DDS 2.9 and Cyclone both do.
FORGE_DEADLINE_MS = 1000 * SIGMA_S


def peer():
    path = os.environ.get("SKEIN_CYCLONE_PEER", "")
    if not os.access(path, os.X_OK):
        pytest.fail(f"SKEIN_CYCLONE_PEER={path!r} is not an executable (ctest sets it; cmake/interop.cmake)")
    return path


def udp_qos(tmp_path, secured):
    """config/qos_udp.yaml (Cyclone DDS does not speak Fast DDS's shared memory), security as asked."""
    shipped = repo_path("config", "qos_udp.yaml")
    if secured:
        return shipped
    path = tmp_path / "qos_udp_insecure.yaml"
    path.write_text(insecure_text(shipped), encoding="utf-8")
    return str(path)


def read_argv(domain, out, *security, seconds=READ_S):
    return [peer(), "read", "--domain", str(domain), "--agents", str(AGENTS), "--seconds", str(seconds),
            "--out", str(out), *security]


def read_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def assert_read_the_swarm(seen):
    mission = seen["mission"]
    assert mission is not None, f"the Cyclone reader got the durable mission: {seen}"
    assert mission["num_agents"] == AGENTS and mission["num_steps"] == STEPS, mission
    last = mission["start_step"] + mission["num_steps"]
    for i in range(1, AGENTS + 1):
        s = seen["states"][str(i)]
        assert s["count"] >= MIN_STATES, f"agent {i}: the Cyclone reader got its states: {s}"
        assert s["insane"] == 0 and s["wrong_id"] == 0, f"agent {i}: every value sane: {s}"
        assert s["max_step"] == last, f"agent {i}: up to the last step {last}: {s}"


def test_a_cyclone_reader_reads_the_swarm_and_a_cyclone_forger_is_refused(swarm, domain, build_dir, tmp_path):
    qos = udp_qos(tmp_path, secured=False)
    logs = tmp_path / "cyclone"
    logs.mkdir()
    seen_path = logs / "read.json"
    with Supervisor() as peers:
        peers.start("read", read_argv(domain, seen_path), logs / "read.log")
        peers.start("forge", [peer(), "forge", "--domain", str(domain), "--agent", "2", "--seconds", str(FORGE_S),
                              "--deadline-ms", str(FORGE_DEADLINE_MS), "--partition", "cyclone_forger"],
                    logs / "forge.log", stdout_path=logs / "forge.json")
        result = swarm(CONFIG, qos=qos, mode="realtime")
        peers.wait(timeout=READ_S + FORGE_S)
    assert not [e.report() for e in peers.ends().values() if e.failed]

    seen = read_json(seen_path)
    assert_read_the_swarm(seen)
    assert seen["states"]["2"]["forged"] > 0, "the forged states were on the wire (the control)"
    assert read_json(logs / "forge.json")["written"] > 0

    verdicts = result.netem_stats["verdicts"]
    assert verdicts["spoofed"] > 0, f"netem refused and counted the forged states: {verdicts}"
    assert result.ground_stats["rejected"] > 0, "so did the ground station"
    forged = [r for r in recorded_states(build_dir, result) if float(r["x"]) == FORGED_X]
    assert not forged, f"no forged state was recorded: {forged[:3]}"
    assert result.summary["rms_error_tail_m"] < RMS_BOUND_M


@pytest.mark.skipif(SECURED_SKIP, reason=SECURED_SKIP_REASON)
def test_with_security_only_a_cyclone_reader_with_a_skein_certificate_reads(swarm, domain, pki, tmp_path):
    qos = udp_qos(tmp_path, secured=True)
    logs = tmp_path / "cyclone"
    logs.mkdir()
    with Supervisor() as peers:
        peers.start("observer", read_argv(domain, logs / "observer.json", "--pki", pki, "--identity", TOOL_IDENTITY),
                    logs / "observer.log")
        peers.start("outsider", read_argv(domain, logs / "outsider.json", seconds=OUTSIDER_S), logs / "outsider.log")
        swarm(CONFIG, qos=qos, mode="realtime")
        peers.wait(timeout=READ_S + FORGE_S)
    assert not [e.report() for e in peers.ends().values() if e.failed]

    assert_read_the_swarm(read_json(logs / "observer.json"))
    outsider = read_json(logs / "outsider.json")
    assert outsider["mission"] is None, f"without credentials: no mission: {outsider}"
    for i in range(1, AGENTS + 1):
        assert outsider["states"][str(i)]["count"] == 0, f"without credentials: no state: {outsider}"


if __name__ == "__main__":
    raise SystemExit(pytest.main([__file__, "-q", "-p", "no:cacheprovider"]))
