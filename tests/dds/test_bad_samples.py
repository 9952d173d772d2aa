"""Spoofed, NaN, unknown-id and future samples are rejected and counted, and never used: a lockstep
run with hostile peers publishing them still equals skein-sim bit for bit. The flood does not flood
the logs either: they are rate-limited, so every log of the run stays small."""
import os

from skein_launch import Supervisor, commands
from swarm_checks import QOS, compare_with_sim, repo_path

STEPS = 200
INJECT_S = 25
LOG_BOUND_BYTES = 2 * 1024 * 1024
# The participant name skein-agent <id> uses; an injector under that name impersonates the agent.
AGENT_PARTICIPANT = "skein_agent_{}"
# The swarm is secured (DDS Security), so each peer presents a real agent's certificate: a
# compromised agent. One (agent 3's certificate) lies about who it is, under a made-up participant
# name, and sends NaN and unknown ids; one has agent 2's certificate and name but sends samples
# from the future, and NaN; one sends NaN as agent 3. (test_security covers peers without one.)
HOSTILE = [  # kind, participant name, certificate identity, claimed agent id
    ("all", "skein_inject", AGENT_PARTICIPANT.format(3), 2),
    ("future", AGENT_PARTICIPANT.format(2), AGENT_PARTICIPANT.format(2), 2),
    ("nan", AGENT_PARTICIPANT.format(3), AGENT_PARTICIPANT.format(3), 3),
]
VERDICTS = ("spoofed", "non_finite", "unknown_id", "future")


def inject_argv(build, domain, kind, name, identity, claim):
    # On the certificate's own state topic: the only one its permissions let it write.
    own_topic = identity.rsplit("_", 1)[1]
    return [commands.binary(build, "inject"), "--qos", QOS, "--domain", str(domain), "--duration", str(INJECT_S),
            "--kind", kind, "--name", name, "--identity", identity, "--claim", str(claim), "--topic-of", own_topic]


def test_bad_samples_are_rejected_and_never_used(swarm, build_dir, domain, tmp_path):
    config = repo_path("config", "paper_switching_tau2.yaml")
    inject_logs = tmp_path / "inject"
    inject_logs.mkdir()
    with Supervisor() as hostile:
        for kind, name, identity, claim in HOSTILE:
            hostile.start(f"inject_{kind}", inject_argv(build_dir, domain, kind, name, identity, claim),
                          inject_logs / f"inject_{kind}.log")
        result = swarm(config, steps=STEPS)
    assert not [e.report() for e in hostile.ends().values() if e.failed]

    verdicts = result.netem_stats["verdicts"]
    for verdict in VERDICTS:
        assert verdicts[verdict] > 0, f"netem rejected and counted {verdict} samples: {verdicts}"
    assert result.ground_stats["rejected"] > 0, "the ground station counted rejections too"

    cmp = compare_with_sim(build_dir, result, config, STEPS, str(tmp_path / "sim"))
    assert len(cmp.states) == len(cmp.ref_states)
    assert cmp.first_state_mismatch() is None, "no bad sample was used: the trajectories equal skein-sim's"

    logs = result.layout.log_files() + [str(p) for p in inject_logs.iterdir()]
    sizes = {os.path.basename(p): os.path.getsize(p) for p in logs}
    assert sum(sizes.values()) < LOG_BOUND_BYTES, f"log sizes despite the flood: {sizes}"
