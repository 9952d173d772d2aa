"""netem's faults, against real swarms: (1) lockstep cannot go on without an agent: a killed agent
makes netem abort the mission (ClockTick abort_reason) and exit 1; (2) realtime: a killed agent is
declared dead promptly, its links recorded down from then on, and a restarted one is declared live
and relayed again; (3) netem restarted mid-mission (realtime) resumes from the durable mission's
clock; (4) netem's sample limits come from the scenario (position_range 2e6)."""
import contextlib
import os
import sqlite3
import subprocess
import time

import pytest
import yaml

from skein_launch import Action, SwarmOptions, commands, kill_action, run_swarm, start_action
from swarm_checks import QOS, repo_path

# Away from conftest.py's and fault_support.py's domains.
DOMAINS = {
    "test_a_silent_agent_aborts_the_lockstep_mission": 152,
    "test_a_dead_agents_links_are_down_until_it_is_back": 153,
    "test_a_restarted_netem_resumes_the_relay": 154,
    "test_netem_takes_its_sample_limits_from_the_scenario": 155,
}
REALTIME = repo_path("tests", "data", "realtime_sigma005.yaml")  # 4 agents on a ring, sigma 0.05 s
SIGMA_S = 0.05


@pytest.fixture
def domain(request):
    return DOMAINS[request.node.name]


def run(build, domain, tmp_path, config, actions=(), **options):
    """A swarm run, not asserted ok (each test says what must have happened)."""
    result = run_swarm(SwarmOptions(config=config, build=build, qos=QOS, domain=domain,
                                    out=str(tmp_path / "swarm"), **options), actions=actions)
    if result.interrupted_by is not None:
        pytest.exit(f"interrupted by signal {result.interrupted_by}", returncode=result.exit_code)
    return result


def log_of(result, name):
    with open(result.layout.log(name), encoding="utf-8", errors="replace") as f:
        return f.read()


def query(db, sql, args=()):
    with contextlib.closing(sqlite3.connect(db, timeout=5.0)) as con:
        return con.execute(sql, args).fetchall()


def scenario_with(tmp_path, base, name, **changes):
    with open(base, encoding="utf-8") as f:
        scenario = yaml.safe_load(f)
    scenario.update(changes)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(scenario, sort_keys=False))
    return str(path)


def test_a_silent_agent_aborts_the_lockstep_mission(build_dir, domain, tmp_path):
    # Today netem presumed agent 3 dead and went on; lockstep cannot go on without it.
    config = repo_path("config", "paper_switching_tau2.yaml")
    killed = {}

    def kill(r):
        killed["t"] = time.time()
        r.kill("agent_3")

    result = run(build_dir, domain, tmp_path, config, steps=2500, timeout_s=120,
                 actions=[Action(kill, at_step=300)])
    netem = result.ends["netem"]
    assert netem.returncode == 1, netem.report()
    stats = result.netem_stats
    assert stats is not None and "agent 3" in stats["aborted"], stats
    assert "lockstep mission aborted" in log_of(result, "netem")
    assert stats["steps"] < 2500, stats
    # netem's last words (its log's last write) come --agent-timeout (5 s) after the kill, plus the
    # abort announcements: not at some watchdog.
    took_s = os.path.getmtime(result.layout.log("netem")) - killed["t"]
    assert 4.0 < took_s < 15.0, f"netem stopped {took_s:.1f} s after the kill"


def test_a_dead_agents_links_are_down_until_it_is_back(build_dir, domain, tmp_path):
    # Today agent 3's links were recorded alive for 530 of 799 steps after it was killed.
    config = scenario_with(tmp_path, REALTIME, "dead", steps=500)  # 25 s
    restart = commands.agent_argv(build_dir, commands.shared_options(config, QOS, domain), 3, "realtime",
                                  str(tmp_path / "agent_3_again_stats.json"))
    # At recorded steps, not seconds after the start: a start-up that recovers from a stalled
    # discovery (about 10 s more) must not see the agent killed before the mission flies.
    kill_at_step, back_at_step = 20, 20 + int(8.0 / SIGMA_S)
    result = run(build_dir, domain, tmp_path, config, mode="realtime",
                 actions=[kill_action("agent_3", at_step=kill_at_step),
                          start_action("agent_3_again", restart, at_step=back_at_step)])
    assert result.ground_ok, "\n".join(result.report_lines())
    stats = result.netem_stats
    assert stats["presumed_dead"][:1] == [3], stats
    assert stats["verdicts"]["future"] == 0, "the step-0 states are not from the future"
    netem_log = log_of(result, "netem")
    assert "agent 3 sent no state" in netem_log and "declared dead" in netem_log

    # From the declaration (within --dead-after = 1 s, plus the startup) until the restart, agent
    # 3's links are down in the recording.
    db = result.layout.db
    states3 = [s for (s,) in query(db, "SELECT step FROM states WHERE agent = 3 ORDER BY step")]
    assert states3, "agent 3 flew before it was killed"
    # The kill is the largest gap in agent 3's recorded steps (none: the restart never published).
    gaps = [(b - a, a, b) for a, b in zip(states3, states3[1:])]
    _, last_before, restarted_step = max(gaps, default=(0, states3[-1], None))
    if restarted_step is not None and restarted_step - last_before < 10:
        last_before, restarted_step = states3[-1], None
    gap_from = last_before + int(2.0 / SIGMA_S)  # dead after 1 s, with a margin
    rows = query(db, "SELECT step, alive FROM links WHERE (i = 3 OR j = 3) AND step > ? ORDER BY step",
                 (gap_from,))
    dead_rows = [a for (s, a) in rows if restarted_step is None or s < restarted_step]
    assert dead_rows, "links of agent 3 recorded while it was dead"
    assert sum(dead_rows) == 0, f"{sum(dead_rows)} of {len(dead_rows)} links of dead agent 3 recorded alive"

    # Back: declared live and relayed again (its links come up again in the recording).
    assert restarted_step is not None, "the restarted agent 3 published states"
    assert stats["revived"][:1] == [3], stats
    assert "agent 3 is back" in netem_log
    alive_after = sum(a for (s, a) in rows if s > restarted_step + 20)
    assert alive_after > 0, "agent 3's links are up again once it is back"


def test_a_restarted_netem_resumes_the_relay(build_dir, domain, tmp_path):
    config = scenario_with(tmp_path, REALTIME, "restart", steps=500)  # 25 s
    stats2 = tmp_path / "netem_again_stats.json"
    again = commands.netem_argv(build_dir, commands.shared_options(config, QOS, domain), "realtime", str(stats2))
    kill_at_s, back_at_s = 6.0, 10.0
    result = run(build_dir, domain, tmp_path, config, mode="realtime",
                 actions=[kill_action("netem", after_s=kill_at_s),
                          start_action("netem_again", again, after_s=back_at_s)])
    assert result.ground_ok, "\n".join(result.report_lines())
    assert result.ends["netem_again"].ok, result.ends["netem_again"].report()
    log = log_of(result, "netem_again")
    assert "resuming the relay at step" in log, log[-2000:]
    import json
    with open(stats2, encoding="utf-8") as f:
        second = json.load(f)
    assert second["relayed"] > 0, second
    db = result.layout.db
    # Agents flew on meanwhile, and the second netem recorded link status up to the mission's end.
    assert query(db, "SELECT MAX(step) FROM states")[0][0] >= 480
    assert query(db, "SELECT MAX(step) FROM links")[0][0] >= 480
    # It resumed at the clock's step (the link status stops while netem is away, about 4 s = 80
    # steps), not from step 0 again.
    first_step = int(log.split("resuming the relay at step")[1].split()[0])
    before = query(db, "SELECT MAX(step) FROM links WHERE step < ?", (first_step,))[0][0]
    assert before is not None and before < first_step - 40, (before, first_step)
    assert query(db, "SELECT MIN(step) FROM links WHERE step >= ?", (first_step,))[0][0] <= first_step + 5


def test_netem_takes_its_sample_limits_from_the_scenario(build_dir, domain, tmp_path):
    # position_range 2e6 ran in skein-sim while netem rejected every state. If the scenario loader
    # refuses 2e6 (its own limits), the widest range it accepts must work as well.
    for position_range in (2e6, 1e5):
        config = scenario_with(tmp_path, REALTIME, "wide", steps=100,
                               initial={"kind": "random", "position_range": position_range,
                                        "velocity_range": 0.0})
        sim = subprocess.run(commands.sim_argv(build_dir, config, 10, str(tmp_path / "sim")),
                             capture_output=True, text=True)
        if sim.returncode == 0:
            break
    else:
        pytest.skip(f"the scenario loader refuses the wide ranges: {sim.stderr[-300:]}")
    result = run(build_dir, domain, tmp_path, config, mode="realtime", timeout_s=60)
    stats = result.netem_stats
    assert stats is not None, "\n".join(result.report_lines())
    assert stats["verdicts"]["out_of_range"] == 0, stats["verdicts"]
    assert stats["verdicts"]["accepted"] > 0 and stats["relayed"] > 0, stats
    assert stats["sample_limits"]["max_abs_position_m"] >= 4 * position_range, stats["sample_limits"]
