"""A realtime run (sigma = 0.05 s, agents on their own clocks, netem holding samples for real
durations) reaches the formation. Bound: RMS formation error over the last 20% below 0.1 m, from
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
