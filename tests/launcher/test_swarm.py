"""run_swarm over fake binaries (fake_skein.py, which accept exactly the contract's options): the
argv of every process, a clean run's result, a dying agent or netem reported by name and exit
code, and the test hooks (start a command later, kill on purpose at a recorded step)."""
import os
import signal

import pytest

from skein_launch import Action, SwarmOptions, commands, kill_action, run_swarm, start_action
from skein_launch.layout import RunLayout
from skein_launch.scenario import load_scenario
from skein_launch.swarm import swarm_commands

FAST = dict(linger_s=3.0, grace_s=1.0, clean_shm=False, domain=42)


@pytest.fixture
def options(fake_build, scenario, tmp_path, monkeypatch):
    monkeypatch.setenv("FAKE_SKEIN_NETEM_S", "0.6")  # everyone ends on their own well within linger_s
    return SwarmOptions(config=scenario, build=fake_build, out=str(tmp_path / "out"), **FAST)


def opt_value(argv, option):
    return argv[argv.index(option) + 1]


def test_commands_follow_the_contract(options):
    options.steps, options.rt_priority, options.spread_ticks = 50, 40, True
    layout = RunLayout(options.out)
    argvs = swarm_commands(options, load_scenario(options.config), layout)
    assert list(argvs) == ["netem", "agent_1", "agent_2", "agent_3", "ground"]
    ground, summary = argvs["ground"]
    assert os.path.basename(ground[0]) == commands.BINARIES["ground"] and summary == layout.summary
    assert opt_value(ground, "--steps") == "50" and opt_value(ground, "--expect-readers") == "4"
    assert opt_value(ground, "--config") == options.config  # the scenario itself, never a rewritten copy
    agent, _ = argvs["agent_2"]
    assert opt_value(agent, "--id") == "2" and opt_value(agent, "--stats-json") == layout.agent_stats(2)
    assert "--tick-phase" not in agent and "--rt-priority" not in agent  # realtime only
    assert opt_value(argvs["netem"][0], "--domain") == "42"


def test_a_startup_timeout_reaches_every_process_and_none_is_theirs(options):
    argvs = swarm_commands(options, load_scenario(options.config), RunLayout(options.out))
    assert "--startup-timeout" not in argvs["netem"][0] and "--mission-timeout" not in argvs["agent_1"][0]
    options.startup_timeout_s, options.match_timeout_s = 180.0, 180.0
    argvs = swarm_commands(options, load_scenario(options.config), RunLayout(options.out))
    assert opt_value(argvs["netem"][0], "--startup-timeout") == "180"
    assert all(opt_value(argvs[f"agent_{i}"][0], "--mission-timeout") == "180" for i in (1, 2, 3))
    assert opt_value(argvs["ground"][0], "--match-timeout") == "180"
    options.startup_timeout_s = 0
    with pytest.raises(commands.LaunchError, match="startup timeout must be > 0 s"):
        options.check()


def test_realtime_without_netem(options):
    options.mode, options.no_netem, options.rt_priority, options.spread_ticks = "realtime", True, 40, True
    argvs = swarm_commands(options, load_scenario(options.config), RunLayout(options.out))
    assert "netem" not in argvs and opt_value(argvs["ground"][0], "--expect-readers") == "3"
    agent = argvs["agent_1"][0]
    assert "--no-netem" in agent and opt_value(agent, "--tick-phase") == "spread"
    assert opt_value(agent, "--rt-priority") == "40"


def test_a_missing_binary_is_named_before_anything_starts(options, tmp_path):
    options.build = str(tmp_path / "empty")
    with pytest.raises(commands.LaunchError, match="skein-netem not found"):
        run_swarm(options)
    assert not os.path.exists(options.out)


def test_a_clean_run_with_a_command_started_later(options):
    argv = commands.netem_set_argv(options.build, options.config, qos=options.config, domain=42)
    result = run_swarm(options, actions=[start_action("netem_set", argv, after_s=0.1)], log=lambda m: None)
    assert result.ok and result.exit_code == 0 and result.failures == []
    assert result.summary == {"steps": 40, "num_agents": 3, "diverged": False}
    assert result.ground_stats["end"] == "finished"
    assert [s["agent"] for s in result.agent_stats.values()] == [1, 2, 3]
    assert result.netem_stats["mode"] == "lockstep"
    assert [e.status() for e in result.ends.values()] == ["ok"] * 6  # netem_set too
    assert os.path.exists(result.layout.log("agent_2"))


def test_a_dying_agent_is_reported_by_name_and_exit_code(options, monkeypatch):
    monkeypatch.setenv("FAKE_SKEIN_FAIL", "agent_2:3")
    messages = []
    result = run_swarm(options, log=messages.append)
    assert [(e.name, e.returncode) for e in result.failures] == [("agent_2", 3)]
    assert not result.ok and result.exit_code == 1 and result.ground_ok
    (report,) = [m for m in messages if "agent_2" in m]
    assert "died unexpectedly" in report and "exit 3" in report and "failing with exit 3" in report


def test_a_dying_netem_stops_the_run(options, monkeypatch):
    monkeypatch.setenv("FAKE_SKEIN_FAIL", "netem:1")
    options.steps = 100000
    result = run_swarm(options, log=lambda m: None)
    assert result.aborted and not result.ok
    assert [e.name for e in result.failures] == ["netem"]
    assert result.ends["ground"].stopped and result.ground_stats["end"] == "interrupted"


def test_kill_at_a_recorded_step_is_on_purpose(options, monkeypatch):
    monkeypatch.setenv("FAKE_SKEIN_AGENT_S", "60")  # until stopped after the linger
    options.linger_s, options.steps = 0.3, 100  # 0.5 s: polled every 0.1 s, step 30 is seen in time
    seen = []
    hooks = [Action(lambda run: seen.append(run.recorded_step()), at_step=30), kill_action("agent_2", at_step=30)]
    result = run_swarm(options, actions=hooks, log=lambda m: None)
    assert result.ok, result.report_lines()
    assert seen and seen[0] >= 30
    end = result.ends["agent_2"]
    assert end.on_purpose and end.signal == signal.SIGKILL and result.agent_stats[2] is None
    assert [result.ends[a].status() for a in ("agent_1", "agent_3")] == ["ok (stopped)"] * 2
    assert result.agent_stats[1]["agent"] == 1  # stopped with SIGTERM, it still wrote its stats
