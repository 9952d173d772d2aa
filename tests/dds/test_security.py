"""DDS Security in a real swarm (lockstep, compared with skein-sim bit for bit):
(a) a participant without credentials can neither read nor write any skein topic;
(b) agent 3's certificate cannot publish states as agent 2: a writer on agent 2's state topic, or in
    agent 2's partition, is refused by agent 3's own access control, and one moved to agent 2's
    partition behind its back (a patched middleware) is refused by every reader when it joins the
    swarm, so nothing it writes arrives and the run is unaffected;
(c) with `security: off` the old defences still hold (spoofed, non-finite, unknown and future states
    are rejected and never used), and every process says loudly that security is off."""
import json
import subprocess

import pytest

from skein_launch import Supervisor, commands, start_action
from swarm_checks import (SECURED_QOS as QOS, SECURED_SKIP, SECURED_SKIP_REASON, compare_with_sim, insecure_text,
                          repo_path)

CONFIG = repo_path("config", "paper_switching_tau2.yaml")
STEPS = 200
INJECT_S = 30
START_TIMEOUT_S = 60
HOSTILE_VERDICTS = ("spoofed", "non_finite", "unknown_id", "future")
OFF_WARNING = "DDS SECURITY IS OFF"
INTRUDER = "skein_intruder"
# The impostor joins a running swarm: a run long enough to join it mid-way and be discovered. A
# lockstep run of 800 steps lasted 4 s, and once ended before netem had discovered the impostor
# that joined after 1 s (its secured handshake and discovery under ctest's load); 2400 last 12 s.
IMPOSTOR_STEPS = 2400
# The observer, started with the swarm, must finish its secured discovery of netem (the busiest
# peer) while link samples still flow: at 200 steps it once matched netem only at the end, in CI.
OBSERVED_STEPS = 800
# The hostile writers start before the swarm; under load the ground station once discovered them
# only after a 200-step run (1 s) had ended, and rejected nothing.
HOSTILE_STEPS = 800
JOIN_AFTER_S = 1.0
# What Fast DDS's Access-Permissions logs (at its default level, error) when it refuses the writer.
REFUSED = "skein_agent_2 partition not found in rule"


def inject_argv(build, domain, *args, qos=QOS, report=None, duration_s=INJECT_S):
    argv = [commands.binary(build, "inject"), "--qos", qos, "--domain", str(domain), "--duration", str(duration_s),
            *args]
    return argv + (["--report", str(report)] if report else [])


def read_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def assert_unaffected(build_dir, result, tmp_path, steps=STEPS):
    verdicts = result.netem_stats["verdicts"]
    assert all(verdicts[v] == 0 for v in HOSTILE_VERDICTS), f"no hostile state reached netem: {verdicts}"
    assert result.ground_stats["rejected"] == 0, "nor the ground station"
    cmp = compare_with_sim(build_dir, result, CONFIG, steps, str(tmp_path / "sim"))
    assert len(cmp.states) == len(cmp.ref_states)
    assert cmp.first_state_mismatch() is None, "the run equals skein-sim bit for bit"


@pytest.mark.skipif(SECURED_SKIP, reason=SECURED_SKIP_REASON)
def test_a_participant_without_credentials_reads_and_writes_nothing(swarm, build_dir, domain, tmp_path):
    logs = tmp_path / "inject"
    logs.mkdir()
    with Supervisor() as peers:
        peers.start("listen_none", inject_argv(build_dir, domain, "--identity", "none", "--kind", "listen",
                                               report=logs / "listen_none.json"), logs / "listen_none.log")
        # (The two unauthenticated peers do see each other: without security nothing stops them.)
        peers.start("write_none", inject_argv(build_dir, domain, "--identity", "none", "--name", INTRUDER,
                                              "--kind", "all", "--claim", "2", report=logs / "write_none.json"),
                    logs / "write_none.log")
        # The control: the same listener with the observer's certificate reads the swarm.
        peers.start("listen_observer", inject_argv(build_dir, domain, "--identity", "skein_observer", "--kind",
                                                   "listen", report=logs / "listen_observer.json"),
                    logs / "listen_observer.log")
        result = swarm(CONFIG, steps=OBSERVED_STEPS, qos=QOS)
    assert not [e.report() for e in peers.ends().values() if e.failed]

    unauthenticated = read_json(logs / "listen_none.json")["received_by_writer"]
    from_swarm = {k: n for k, n in unauthenticated.items() if not k.endswith(f" <- {INTRUDER}")}
    assert from_swarm == {}, f"the unauthenticated listener read nothing of the swarm: {unauthenticated}"
    assert unauthenticated.get(f"skein/state <- {INTRUDER}", 0) > 0, "(it can read: it read the other intruder)"
    observed = read_json(logs / "listen_observer.json")["received"]
    for topic in ("skein/state", "skein/link_sample", "skein/link_status", "skein/mission", "skein/clock"):
        assert observed.get(topic, 0) > 0, f"the observer read {topic}: {observed}"
    written = read_json(logs / "write_none.json")
    assert written["sent"] > 0
    assert OFF_WARNING in (logs / "write_none.log").read_text(), "the unsecured peer said so"
    assert_unaffected(build_dir, result, tmp_path, steps=OBSERVED_STEPS)


@pytest.mark.skipif(SECURED_SKIP, reason=SECURED_SKIP_REASON)
def test_agent_3s_certificate_cannot_publish_as_agent_2(swarm, build_dir, domain, tmp_path):
    # Agent 3's own access control refuses a writer on agent 2's state topic...
    p = subprocess.run(inject_argv(build_dir, domain, "--identity", "skein_agent_3", "--name", "skein_agent_3",
                                   "--kind", "spoofed", "--claim", "2", duration_s=1),
                       stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=START_TIMEOUT_S)
    assert p.returncode != 0 and "cannot create DDS writer on skein/state/2" in p.stderr, p.stderr
    # ... and one on its own topic in agent 2's partition.
    p = subprocess.run(inject_argv(build_dir, domain, "--identity", "skein_agent_3", "--name", "skein_agent_2",
                                   "--partition", "skein_agent_2", "--kind", "spoofed", "--topic-of", "3",
                                   duration_s=1),
                       stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=START_TIMEOUT_S)
    assert p.returncode != 0 and "cannot create DDS writer on skein/state/3" in p.stderr, p.stderr

    # A patched middleware would skip that check: the impostor creates its writer in agent 3's
    # partition and moves it to agent 2's before anyone discovers it, then joins the running swarm.
    # Every reader checks the partition against the permissions of agent 3's certificate and
    # refuses to match, so none of its samples arrives anywhere.
    report = tmp_path / "impostor.json"
    impostor = inject_argv(build_dir, domain, "--identity", "skein_agent_3", "--name", "skein_agent_2",
                           "--repartition", "skein_agent_2", "--kind", "all", "--claim", "2", "--topic-of", "3",
                           report=report)
    result = swarm(CONFIG, steps=IMPOSTOR_STEPS, qos=QOS,
                   actions=[start_action("impostor", impostor, after_s=JOIN_AFTER_S)])
    assert "impostor" in result.ends, "the impostor was started"
    assert read_json(report)["sent"] > 0, "and it published"
    for reader in ("netem", "ground"):
        with open(result.layout.log(reader), encoding="utf-8", errors="replace") as f:
            assert REFUSED in f.read(), f"{reader} discovered the impostor's writer during the run and refused it"
    assert_unaffected(build_dir, result, tmp_path, steps=IMPOSTOR_STEPS)


def test_spoof_checks_still_hold_with_security_off(swarm, build_dir, domain, tmp_path):
    qos = tmp_path / "qos_off.yaml"
    qos.write_text(insecure_text(QOS), encoding="utf-8")
    logs = tmp_path / "inject"
    logs.mkdir()
    hostile = [("all", "skein_inject", 2), ("future", "skein_agent_2", 2), ("nan", "skein_agent_3", 3)]
    with Supervisor() as peers:
        for kind, name, claim in hostile:
            peers.start(f"inject_{kind}", inject_argv(build_dir, domain, "--kind", kind, "--name", name, "--claim",
                                                      str(claim), qos=str(qos)), logs / f"inject_{kind}.log")
        result = swarm(CONFIG, steps=HOSTILE_STEPS, qos=str(qos))
    assert not [e.report() for e in peers.ends().values() if e.failed]
    verdicts = result.netem_stats["verdicts"]
    for verdict in HOSTILE_VERDICTS:
        assert verdicts[verdict] > 0, f"netem rejected and counted {verdict} samples: {verdicts}"
    assert result.ground_stats["rejected"] > 0
    cmp = compare_with_sim(build_dir, result, CONFIG, HOSTILE_STEPS, str(tmp_path / "sim"))
    assert cmp.first_state_mismatch() is None
    for path in result.layout.log_files():
        assert OFF_WARNING in open(path, encoding="utf-8", errors="replace").read(), f"{path} warns"
