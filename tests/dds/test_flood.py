"""A flood of rejected samples ("18 MB of log in 15 s, and the recorder lost real states"): every
rejection is counted per reason, the logs stay small (cli::LogThrottled), and the recorder misses
no real state. test_bad_samples.py sends about 240 bad samples a second; here two injectors send 8
to 17 times as many (RATE_HZ), in lockstep via netem: the run still equals skein-sim bit for bit
(no state lost, none used). The injectors hold agent 3's and agent 4's certificates (DDS Security
keeps anyone without one off the domain) and claim agent 2, a real agent, on their own state topics:
the only ones their permissions let them write (test_security.py). Each agent's states have a topic,
and so a reader history, of their own: a flood under agent 2's key from another certificate lands in
agent 3's or 4's history, where the identity check rejects it, and cannot push agent 2's real states
out of theirs (with one shared topic it did: KEEP_LAST per key, whoever wrote the sample).
(skein-inject's writer is untimed, so it never matches a realtime agent's timed reader: a flood
of the agents' own inputs is covered by AgentCore's unit tests, which count every verdict.)"""
import os
import re

import pytest

from fault_support import domain_of, read_log
from skein_launch import Supervisor, commands
from swarm_checks import QOS, SECURED_QOS, compare_with_sim, repo_path

FLOOD_S = 20
# Rounds a second, 4 bad samples each ("all"). Secured, every sample costs the receivers DDS
# Security's per-message work: at 500 rounds (about 3,400 samples/s) the ground station's receive
# thread fell behind a 4-agent lockstep run and lost 334-1,681 of its 6,004 states, at 250 none. A
# flood from a certificate holder at that rate is a denial of service by load (README, "Not
# protected"); the test floods as hard as the receivers can absorb.
RATE_HZ = 250 if QOS == SECURED_QOS else 500
LOG_BOUND_BYTES = 1024 * 1024     # every log of the run together
STEPS = 1500                      # the paper's run; the flood covers all of it
CLAIM = 2                         # a real agent: the flood shares its key (spoofed, unknown_id, ...)


@pytest.fixture
def domain(request):
    return domain_of(request)


def flood(build, domain, name, identity, claim):
    own_topic = identity.rsplit("_", 1)[1]  # skein_agent_3 writes on skein/state/3
    return [commands.binary(build, "inject"), "--qos", QOS, "--domain", str(domain), "--duration", str(FLOOD_S),
            "--kind", "all", "--name", name, "--identity", identity, "--claim", str(claim), "--topic-of", own_topic,
            "--rate", str(RATE_HZ)]


def sent(log_path):
    m = re.search(r"sent (\d+) bad samples", read_log(log_path))
    return int(m.group(1)) if m else 0


def run_flooded(swarm, build_dir, domain, tmp_path, config, **options):
    logs = tmp_path / "inject"
    logs.mkdir()
    with Supervisor() as hostile:
        hostile.start("flood_a", flood(build_dir, domain, "skein_inject", "skein_agent_3", CLAIM), logs / "flood_a.log")
        hostile.start("flood_b", flood(build_dir, domain, "skein_flood", "skein_agent_4", CLAIM), logs / "flood_b.log")
        result = swarm(config, **options)
        hostile.wait(timeout=FLOOD_S + 30)
    total = sent(logs / "flood_a.log") + sent(logs / "flood_b.log")
    sizes = {os.path.basename(p): os.path.getsize(p) for p in result.layout.log_files()}
    return result, total, sizes


def test_a_flood_is_counted_and_costs_the_recorder_no_state(swarm, build_dir, domain, tmp_path):
    config = repo_path("config", "paper_switching_tau2.yaml")
    result, total, sizes = run_flooded(swarm, build_dir, domain, tmp_path, config, steps=STEPS)
    print(f"{total} bad samples sent; ground rejected {result.ground_stats['rejected']}; logs {sizes}")
    assert total > 4 * RATE_HZ * FLOOD_S, f"it was a flood: {total} samples"
    verdicts = result.netem_stats["verdicts"]
    assert result.ground_stats["rejected"] > 0 and verdicts["spoofed"] > 0 and verdicts["unknown_id"] > 0
    assert sum(sizes.values()) < LOG_BOUND_BYTES, f"log sizes despite the flood: {sizes}"
    cmp = compare_with_sim(build_dir, result, config, STEPS, str(tmp_path / "sim"))
    lost = len(cmp.ref_states) - len(cmp.states)
    assert lost == 0, f"the recorder lost {lost} real states to the flood"
    assert cmp.first_state_mismatch() is None, "and recorded none of the flood"
