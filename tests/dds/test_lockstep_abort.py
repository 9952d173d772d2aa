"""Lockstep without its clock. netem is the clock of a lockstep run: (1) when it is killed (kill -9)
the agents and the ground station must not hang; each stops on its own with a clear message and
exit 1 once netem has been silent for --netem-timeout (default: the QoS lease, 3 s, + 5 s), and the
ground station keeps everything recorded so far (a sound database, the abort an event). (2) A clock
tick with an abort_reason stops them at once. (3) In realtime the swarm flies on without netem,
its links down, as before."""
import pytest

from fault_support import domain_of, events, fault_clock_argv, integrity, read_log, stopped_after_s, timed_action
from skein_launch import SwarmOptions, kill_action, run_swarm
from swarm_checks import QOS, recorded_states, repo_path

AGENTS = range(1, 5)
LONG_STEPS = 20000           # more than the run gets through before the fault
FAULT_AT_STEP = 200
NETEM_TIMEOUT_S = 8.0        # the default: lease_duration 3 s (config/qos.yaml) + 5 s
STOP_SLACK_S = 6.0           # polling, the lease, and a loaded machine
ABORT_WITHIN_S = 6.0         # discovery of the aborting clock, then at once
GROUND_TIMEOUT_S = 120       # skein-ground --timeout: what ended the run before


@pytest.fixture
def domain(request):
    return domain_of(request)


def ended_on_their_own(result, names):
    return {n: result.ends[n].status() for n in names if n not in result.ends or result.ends[n].stopped}


def test_a_killed_netem_stops_the_lockstep_swarm_and_keeps_the_recording(build_dir, domain, tmp_path):
    kill = timed_action(lambda run: run.kill("netem"), at_step=FAULT_AT_STEP)
    result = run_swarm(SwarmOptions(config=repo_path("config", "paper_switching_tau2.yaml"), build=build_dir,
                                    qos=QOS, domain=domain, out=str(tmp_path / "run"), steps=LONG_STEPS,
                                    timeout_s=GROUND_TIMEOUT_S, linger_s=STOP_SLACK_S + NETEM_TIMEOUT_S),
                       actions=[kill])
    assert kill.when, "netem was killed"
    agents = [f"agent_{i}" for i in AGENTS]
    assert not ended_on_their_own(result, agents + ["ground"]), \
        f"every agent and the ground station stopped on its own: {result.report_lines()}"
    for name in agents + ["ground"]:
        end = result.ends[name]
        assert end.returncode == 1, f"{name} exits 1 without netem: {end.report()}"
        waited = stopped_after_s(result, name, kill.when["t_ns"])
        assert waited < NETEM_TIMEOUT_S + STOP_SLACK_S, f"{name} stopped {waited:.1f} s after netem died"
        assert waited > NETEM_TIMEOUT_S - 1.0, f"{name} waited for the netem timeout ({waited:.1f} s)"
    for i in AGENTS:
        log = read_log(result.layout.log(f"agent_{i}"))
        assert "netem (the lockstep clock) is gone" in log, log[-2000:]
    assert "netem (the lockstep clock) is gone" in read_log(result.layout.log("ground"))

    db = result.layout.db
    assert integrity(db) == "ok"
    aborted = events(db, "aborted")
    assert len(aborted) == 1 and "netem" in aborted[0][2], events(db)
    assert result.ground_stats["end"] == "aborted", result.ground_stats
    rows = recorded_states(build_dir, result)
    # kill.when["step"] is the highest step recorded for any agent at the kill; netem released that
    # step only once every agent had published the one before, but an agent whose tick was still on
    # its way when netem died never computes it (seen: agent 1 at 323, the kill at 324).
    for i in AGENTS:
        last = max(int(r["step"]) for r in rows if r["agent"] == str(i))
        assert last >= kill.when["step"] - 1, f"agent {i}'s states up to the kill are kept (last {last})"


def test_an_abort_tick_stops_the_lockstep_swarm_at_once(build_dir, domain, tmp_path):
    reason = "agent 3 is gone (test)"
    argv = fault_clock_argv(build_dir, QOS, domain, reason)
    abort = timed_action(lambda run: run.start("abort_clock", argv), at_step=FAULT_AT_STEP)
    result = run_swarm(SwarmOptions(config=repo_path("config", "paper_switching_tau2.yaml"), build=build_dir,
                                    qos=QOS, domain=domain, out=str(tmp_path / "run"), steps=LONG_STEPS,
                                    timeout_s=GROUND_TIMEOUT_S, linger_s=STOP_SLACK_S),
                       actions=[abort])
    assert abort.when, "the aborting clock was started"
    for name in [f"agent_{i}" for i in AGENTS] + ["ground"]:
        end = result.ends[name]
        assert end.returncode == 1 and not end.stopped, f"{name} stops with exit 1: {end.report()}"
        waited = stopped_after_s(result, name, abort.when["t_ns"])
        assert waited < ABORT_WITHIN_S, f"{name} stopped {waited:.1f} s after the abort"
        assert f"netem aborted the mission at step 0: {reason}" in read_log(result.layout.log(name))
    db = result.layout.db
    assert integrity(db) == "ok"
    aborted = events(db, "aborted")
    assert len(aborted) == 1 and reason in aborted[0][2], events(db)
    assert result.ground_stats["abort_reason"].endswith(reason)


def test_realtime_flies_on_without_netem(swarm, build_dir, tmp_path):
    steps = 400
    result = swarm(repo_path("tests", "data", "realtime_sigma005.yaml"), mode="realtime",
                   actions=[kill_action("netem", at_step=100)])
    assert result.ends["netem"].on_purpose
    assert result.ground_stats["end"] == "finished" and result.ground_stats["unfinished_agents"] == []
    rows = recorded_states(build_dir, result)
    for i in AGENTS:
        # states.csv, like skein-sim's, ends at step steps - 1
        assert max(int(r["step"]) for r in rows if r["agent"] == str(i)) == steps - 1, f"agent {i} flew on"
        used = result.agent_stats[i]["neighbour_steps"]
        assert all(n < steps - 150 for n in used.values()), f"agent {i}'s links went down with netem: {used}"
