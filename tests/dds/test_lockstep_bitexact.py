"""Lockstep runs over real Fast DDS processes equal skein-sim bit for bit: every agent's position
and velocity at every step, and every link state and delay. Two cases: the paper's 4-agent
tau_m = 2 scenario, and 16 agents (more than Fast DDS's default of 10 keyed instances per topic,
which once silently cut netem's relay and the recording at 10 agents)."""
import pytest

from swarm_checks import compare_with_sim, repo_path

CASES = {  # scenario, agents, steps
    "paper_4": (repo_path("config", "paper_switching_tau2.yaml"), 4, 300),
    "ring_16": (repo_path("tests", "data", "lockstep_16_agents.yaml"), 16, 200),
}
MOVED_M = 0.5


@pytest.mark.parametrize("case", list(CASES))
def test_equals_skein_sim(case, swarm, build_dir, tmp_path):
    config, num_agents, steps = CASES[case]
    result = swarm(config, steps=steps)
    assert result.ground_stats["end"] == "finished"
    assert result.ground_stats["lost_agents"] == [] and result.ground_stats["unfinished_agents"] == []

    cmp = compare_with_sim(build_dir, result, config, steps, str(tmp_path / "sim"))
    assert len(cmp.ref_states) == num_agents * steps
    assert len(cmp.states) == len(cmp.ref_states)
    assert cmp.first_state_mismatch() is None, "recorded vs skein-sim (17 significant digits)"
    start = {r["agent"]: float(r["x"]) for r in cmp.ref_states if r["step"] == "0"}
    moved = max(abs(float(r["x"]) - start[r["agent"]]) for r in cmp.ref_states)
    assert moved > MOVED_M, "the agents actually moved, so the comparison is not trivial"

    assert cmp.links == cmp.ref_links, "every link state and delay equals skein-sim's"
    down = sum(1 for r in cmp.ref_links if r["alive"] == "0")
    assert 0 < down < len(cmp.ref_links), "links failed sometimes, not always"
