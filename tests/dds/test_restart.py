"""Restarts in a running realtime mission, as systemd's Restart=on-failure does them. (1) An agent
killed (kill -9) and started again rejoins at the mission's current step, from the durable mission
and its neighbours' samples, without touching what its previous process recorded, and its error
to its formation slot converges back. (2) The ground station killed and started again with
--resume goes on recording into the same database: the same mission (published again, unchanged),
no row lost, states from before and after the restart, the gap an event."""
import math
import os
import time

import pytest
import yaml

from fault_support import domain_of, events, integrity, query, timed_action
from skein_launch import Supervisor, commands, recording
from skein_launch.swarm import swarm_commands
from swarm_checks import QOS, recorded_states, repo_path

SCENARIO = repo_path("tests", "data", "realtime_sigma005.yaml")  # 4 agents on a ring, sigma 0.05 s
SIGMA_S = 0.05
AGENT = 3
# (1) 1000 steps (50 s): converged by step 400; agent 3 killed there, restarted 2 s (40 steps) later.
STEPS, KILL_AT, DOWN_STEPS = 1000, 400, 40
WINDOW = 100       # steps: "before the kill" and "the tail"
ERROR_FLOOR_M = 0.02
# (2) 600 steps (30 s): the ground station killed at step 150 and restarted 2 s later.
GROUND_STEPS, GROUND_KILL_AT, GROUND_DOWN_S = 600, 150, 2.0


@pytest.fixture
def domain(request):
    return domain_of(request)


def error_m(r):
    return math.sqrt(float(r["ex"]) ** 2 + float(r["ey"]) ** 2 + float(r["ez"]) ** 2)


def restart_action(name, new_name, at_step):
    """Start child `name` again, the same command line, as `new_name` (a supervisor name is used
    once): what systemd's Restart=on-failure does."""
    def run(r):
        argv, stdout_path = swarm_commands(r.options, r.scenario, r.layout)[name]
        r.start(new_name, argv, stdout_path)
    return timed_action(run, at_step=at_step)


def test_a_restarted_agent_rejoins_the_running_mission(swarm, build_dir):
    kill = timed_action(lambda run: run.kill(f"agent_{AGENT}"), at_step=KILL_AT)
    restart = restart_action(f"agent_{AGENT}", f"agent_{AGENT}_again", at_step=KILL_AT + DOWN_STEPS)
    result = swarm(SCENARIO, mode="realtime", steps=STEPS, actions=[kill, restart])
    assert result.ends[f"agent_{AGENT}"].on_purpose and result.ends[f"agent_{AGENT}_again"].ok
    start_ns = recording.mission_start_ns(result.layout.db)

    rows = recorded_states(build_dir, result)
    # When each of agent 3's recorded states was produced (the CSV has no such column).
    produced = dict(query(result.layout.db, "SELECT step, source_time_ns FROM states WHERE agent = ? AND x IS NOT "
                                            "NULL", (AGENT,)))
    mine = sorted((r for r in rows if r["agent"] == str(AGENT) and r["x"]), key=lambda r: int(r["step"]))
    for r in mine:
        r["source_time_ns"] = produced[int(r["step"])]
    before = [r for r in mine if int(r["source_time_ns"]) < kill.when["t_ns"]]
    after = [r for r in mine if int(r["source_time_ns"]) > restart.when["t_ns"]]
    assert before, f"agent {AGENT}'s states from before the kill are kept (the restart rewrote them all)"
    assert after, f"agent {AGENT} was recorded after its restart"
    last_before = int(before[-1]["step"])
    first_after = int(after[0]["step"])
    # It rejoined at the step the mission's clock was at, and never wrote over its past.
    clock_step = (int(after[0]["source_time_ns"]) - start_ns) / (SIGMA_S * 1e9)
    assert abs(first_after - clock_step) <= 3, f"rejoined at step {first_after}, the clock says {clock_step:.1f}"
    assert first_after > last_before + DOWN_STEPS // 2, (last_before, first_after)
    assert all(int(r["step"]) >= first_after for r in after), "nothing before the rejoin was rewritten"
    assert int(after[-1]["step"]) == STEPS - 1, "it flew the mission to its end (states.csv ends at STEPS - 1)"
    assert result.agent_stats[AGENT]["rejoined_at_step"] == first_after

    # Recovery: back within the band the fault-free swarm keeps. Bound: twice the larger of agent
    # 3's own error before the kill and the survivors' error over the tail (random links and
    # delays keep both above zero), and at least ERROR_FLOOR_M.
    pre = max(error_m(r) for r in before if int(r["step"]) > last_before - WINDOW and r["ex"])
    others = [r for r in rows if r["agent"] != str(AGENT) and int(r["step"]) > STEPS - WINDOW and r["ex"]]
    band = max(error_m(r) for r in others)
    bound = max(2 * pre, 2 * band, ERROR_FLOOR_M)
    peak = max(error_m(r) for r in after)
    tail = max(error_m(r) for r in after if int(r["step"]) > STEPS - WINDOW and r["ex"])
    print(f"agent {AGENT}: error before the kill {pre:.4f} m, at rejoin {error_m(after[0]):.4f} m, "
          f"peak after {peak:.4f} m, tail {tail:.4f} m; survivors' tail {band:.4f} m; bound {bound:.4f} m")
    assert tail < bound, f"agent {AGENT}'s formation error converged back ({tail:.4f} m vs {bound:.4f} m)"
    with open(SCENARIO, encoding="utf-8") as f:
        spread = yaml.safe_load(f)["initial"]["position_range"]
    assert error_m(after[0]) < spread / 2, "it rejoined near its slot, not where it took off"


def test_a_restarted_ground_station_goes_on_recording_into_the_same_database(build_dir, domain, tmp_path):
    out = tmp_path / "run"
    logs = out / "logs"
    logs.mkdir(parents=True)
    db = str(out / "recording.sqlite")
    n = 4
    shared = commands.shared_options(SCENARIO, QOS, domain)
    ground = commands.ground_argv(build_dir, shared, "realtime", db, str(out / "ground_stats.json"),
                                  expect_readers=n + 1, timeout_s=120, steps=GROUND_STEPS) + ["--resume"]
    with Supervisor() as sup:
        sup.start("netem", commands.netem_argv(build_dir, shared, "realtime", str(out / "netem_stats.json")),
                  str(logs / "netem.log"))
        for i in range(1, n + 1):
            sup.start(f"agent_{i}", commands.agent_argv(build_dir, shared, i, "realtime",
                                                        str(out / f"agent_{i}_stats.json")),
                      str(logs / f"agent_{i}.log"))
        sup.start("ground", ground, str(logs / "ground.log"), str(out / "summary_1.json"))
        deadline = time.monotonic() + 90
        while (recording.max_step(db) or -1) < GROUND_KILL_AT:
            assert sup.end("ground") is None, sup.end("ground").report()
            assert time.monotonic() < deadline, "the mission reached the kill step"
            time.sleep(0.05)
        sup.kill("ground")
        assert sup.wait(["ground"], timeout=10)
        snapshot = query(db, "SELECT step, agent, x, y, z, vx, vy, vz FROM states WHERE x IS NOT NULL")
        meta_before = dict(query(db, "SELECT key, value FROM meta"))
        time.sleep(GROUND_DOWN_S)
        sup.start("ground_again", ground, str(logs / "ground_again.log"), str(out / "summary_2.json"))
        assert sup.wait(["ground_again"], timeout=120), "the restarted ground station finished"
        again = sup.end("ground_again")
        assert again.ok, again.report()
        assert sup.wait([f"agent_{i}" for i in range(1, n + 1)], timeout=30)
        ends = sup.ends()
    for i in range(1, n + 1):
        assert ends[f"agent_{i}"].ok, ends[f"agent_{i}"].report()

    assert integrity(db) == "ok"
    meta = dict(query(db, "SELECT key, value FROM meta"))
    for key in ("mission_revision", "mission_start_time_ns", "started_at", "steps"):
        assert meta[key] == meta_before[key], f"{key}: one mission, {meta_before[key]} -> {meta[key]}"
    kinds = [e[1] for e in events(db)]
    assert kinds.count("mission") == 1 and kinds.count("start") == 1, kinds
    assert kinds.count("resume") == 1 and kinds.count("gap") == 1, kinds
    assert kinds[-1] == "finished", kinds
    gap = events(db, "gap")[0][2]
    print(f"gap event: {gap}")

    now = {(s, a): v for s, a, *v in query(db, "SELECT step, agent, x, y, z, vx, vy, vz FROM states")}
    lost = [(s, a) for s, a, *v in snapshot if now.get((s, a)) != v]
    assert not lost, f"rows recorded before the restart are kept unchanged: {lost[:5]}"
    kill_step = max(s for s, *_ in snapshot)
    for i in range(1, n + 1):
        steps = {s for (s, a), v in now.items() if a == i and v[0] is not None}
        assert max(steps) == GROUND_STEPS, f"agent {i} recorded to the end"
        assert any(s <= kill_step for s in steps) and any(s > kill_step + 40 for s in steps)
    missing = GROUND_STEPS + 1 - len({s for (s, a), v in now.items() if v[0] is not None and a == 1})
    print(f"{len(snapshot)} rows before the kill at step {kill_step}; {len(now)} rows at the end; "
          f"agent 1 misses {missing} of {GROUND_STEPS + 1} steps")
    assert missing < (GROUND_DOWN_S + 5.0) / SIGMA_S, "only the steps while it was down are missing"
    with open(out / "summary_2.json", encoding="utf-8") as f:
        assert f.read().strip(), "the restarted ground station printed the mission's summary"
    assert os.path.exists(out / "ground_stats.json")
