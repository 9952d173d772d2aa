"""A realtime run (sigma = 0.05 s, agents on their own clocks, netem holding samples for real
durations, or with --relay realization the agents holding each other's states as netem's link draws
say) reaches the formation. Bound: RMS formation error over the last 20% below 0.1 m, from
an initial spread of up to 2 m per axis (generous: timing figures live in the benchmarks)."""
from swarm_checks import repo_path

RMS_BOUND_M = 0.1
START_ERROR_M = 0.5
MIN_TICKS = 390  # of the scenario's 400 steps
AGENTS = range(1, 5)


def test_reaches_the_formation(swarm):
    result = swarm(repo_path("tests", "data", "realtime_sigma005.yaml"), mode="realtime")
    summary = result.summary
    assert not summary["diverged"]
    assert summary["max_error_m"] > START_ERROR_M, "the run started away from the formation"
    assert summary["rms_error_tail_m"] < RMS_BOUND_M
    assert result.ground_stats["end"] == "finished"
    for i in AGENTS:
        stats = result.agent_stats[i]
        assert stats["mode"] == "realtime" and stats["ticks"] >= MIN_TICKS, f"agent {i}: {stats}"


def test_reaches_the_formation_with_the_link_draws_applied_by_the_agents(swarm):
    """--relay realization: netem relays nothing and publishes one link status per step; every agent
    applies them (p = 0.7 in the scenario: some states dropped, the rest released after their
    delay) and the swarm converges as with the relay."""
    result = swarm(repo_path("tests", "data", "realtime_sigma005.yaml"), mode="realtime", relay="realization")
    summary = result.summary
    assert not summary["diverged"]
    assert summary["max_error_m"] > START_ERROR_M, "the run started away from the formation"
    assert summary["rms_error_tail_m"] < RMS_BOUND_M
    netem = result.netem_stats
    assert netem["relay"] == "realization" and netem["relayed"] == 0, netem
    assert netem["link_statuses"] >= MIN_TICKS, netem
    for i in AGENTS:
        stats = result.agent_stats[i]
        assert stats["relay"] == "realization" and stats["ticks"] >= MIN_TICKS, f"agent {i}: {stats}"
        statuses = stats["link_statuses"]
        assert statuses["accepted"] >= MIN_TICKS, f"agent {i}: {statuses}"
        assert sum(statuses.values()) - statuses["accepted"] - statuses["duplicate step"] == 0, statuses
        # Each neighbour's state released or dropped by its link, as the draws said; none waits
        # past its step's draw.
        # p = 0.7 over ~800 states per agent: the dropped fraction is 0.3 +- 0.02 (1 sd).
        dropped = stats["link_down_drops"] / (stats["delivered"] + stats["link_down_drops"])
        assert 0.2 < dropped < 0.4, f"agent {i}: {stats}"
