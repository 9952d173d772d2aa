"""A flood of rejected samples ("18 MB of log in 15 s, and the recorder lost real states"): every
rejection is counted per reason, the logs stay small (cli::LogThrottled), and the recorder misses
no real state. test_bad_samples.py sends about 240 bad samples a second; here two injectors send
about a hundred times as many, in lockstep via netem: the run still equals skein-sim bit for bit
(no state lost, none used). The injectors do not take an agent's participant name: an
impersonation with plausible content is what DDS Security's certificate-bound names stop.
(skein-inject's writer is untimed, so it never matches a realtime agent's timed reader: a flood
of the agents' own inputs is covered by AgentCore's unit tests, which count every verdict.)"""
import os
import re

import pytest

from fault_support import domain_of, read_log
from skein_launch import Supervisor, commands
from swarm_checks import QOS, compare_with_sim, repo_path

FLOOD_S = 20
RATE_HZ = 5000                    # rounds a second, 4 bad samples each ("all")
LOG_BOUND_BYTES = 1024 * 1024     # every log of the run together
STEPS = 300                       # a 3000-step run loses states even unflooded (see the H3 report)


@pytest.fixture
def domain(request):
    return domain_of(request)


def flood(build, domain, name, claim):
    return [commands.binary(build, "inject"), "--qos", QOS, "--domain", str(domain), "--duration", str(FLOOD_S),
            "--kind", "all", "--name", name, "--claim", str(claim), "--rate", str(RATE_HZ)]


def sent(log_path):
    m = re.search(r"sent (\d+) bad samples", read_log(log_path))
    return int(m.group(1)) if m else 0


def run_flooded(swarm, build_dir, domain, tmp_path, config, **options):
    logs = tmp_path / "inject"
    logs.mkdir()
    with Supervisor() as hostile:
        hostile.start("flood_a", flood(build_dir, domain, "skein_inject", 2), logs / "flood_a.log")
        hostile.start("flood_b", flood(build_dir, domain, "skein_flood", 2), logs / "flood_b.log")
        result = swarm(config, **options)
        hostile.wait(timeout=FLOOD_S + 30)
    total = sent(logs / "flood_a.log") + sent(logs / "flood_b.log")
    sizes = {os.path.basename(p): os.path.getsize(p) for p in result.layout.log_files()}
    return result, total, sizes


def test_a_flood_is_counted_and_costs_the_recorder_no_state(swarm, build_dir, domain, tmp_path):
    config = repo_path("config", "paper_switching_tau2.yaml")
    result, total, sizes = run_flooded(swarm, build_dir, domain, tmp_path, config, steps=STEPS)
    print(f"{total} bad samples sent; ground rejected {result.ground_stats['rejected']}; logs {sizes}")
    assert total > 20 * 240 * FLOOD_S / 4, f"it was a flood: {total} samples"
    assert result.ground_stats["rejected"] > 0 and result.netem_stats["verdicts"]["spoofed"] > 0
    assert sum(sizes.values()) < LOG_BOUND_BYTES, f"log sizes despite the flood: {sizes}"
    cmp = compare_with_sim(build_dir, result, config, STEPS, str(tmp_path / "sim"))
    assert len(cmp.states) == len(cmp.ref_states), "the recorder kept every real state"
    assert cmp.first_state_mismatch() is None, "and recorded none of the flood"
