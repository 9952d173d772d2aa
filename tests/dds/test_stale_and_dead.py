"""(1) Samples delayed beyond t_m are dropped and counted: in realtime, netem's delay law is widened
at runtime (skein-netem set) past t_m. (2) An agent killed mid-run in realtime: netem declares it
dead, its neighbours stop using its samples, and the others still reach the formation. (In lockstep
a dead agent now aborts the mission: tests/dds/test_netem_faults.py.)"""

from skein_launch import commands, kill_action, start_action
from swarm_checks import QOS, recorded_states, repo_path

AGENTS = range(1, 5)
# (1) At 5 s netem's delays widen to uniform on {0..6} steps (up to 0.3 s) while t_m stays 0.1 s:
# netem must drop what it would hold beyond t_m. At 11 s netem's own drop bound is raised to 1 s,
# so it now delivers samples older than the agents' t_m, and the agents must drop those themselves.
CHANGES = [(5.0, "widen", "tau_max: 6\n"), (11.0, "unguard", "t_m: 1.0\n")]
# (2) Kill agent 3 (kill -9) at step 150 of 600 in realtime (sigma = 0.05 s): the survivors (now
# the path 4-1-2) must still reach the formation, as test_realtime.py's whole ring does.
KILL_STEPS, KILL_AT = 600, 150
RMS_BOUND_M = 0.1  # test_realtime.py's bound on the tail
TAIL_STEPS = 100


def test_samples_older_than_t_m_are_dropped_and_counted(swarm, build_dir, domain, tmp_path):
    pushes = []
    for at_s, name, text in CHANGES:
        change = tmp_path / f"{name}.yaml"
        change.write_text(text)
        argv = commands.netem_set_argv(build_dir, str(change), qos=QOS, domain=domain)
        pushes.append(start_action(f"netem_set_{name}", argv, after_s=at_s))
    result = swarm(repo_path("tests", "data", "realtime_sigma005.yaml"), mode="realtime", actions=pushes)
    assert all(result.ends[f"netem_set_{name}"].ok for _, name, _ in CHANGES)

    netem = result.netem_stats
    assert netem["changes_applied"] >= len(CHANGES) and netem["changes_rejected"] == 0, netem
    assert netem["dropped_over_t_m"] > 0, "netem dropped samples it would have held beyond t_m"
    agents = [result.agent_stats[i] for i in AGENTS]
    assert sum(a["stale_on_arrival"] for a in agents) > 0, "agents rejected samples older than t_m on arrival"
    assert sum(a["stale_drops"] for a in agents) > 0, "agents dropped held samples that aged past t_m"


def test_the_survivors_of_a_killed_agent_converge(swarm, build_dir):
    result = swarm(repo_path("tests", "data", "realtime_sigma005.yaml"), mode="realtime", steps=KILL_STEPS,
                   actions=[kill_action("agent_3", at_step=KILL_AT)])
    assert result.ends["agent_3"].on_purpose
    assert 3 in result.netem_stats["presumed_dead"], "netem noticed agent 3 died and took its links down"
    assert 3 in result.ground_stats["lost_agents"]

    rows = recorded_states(build_dir, result)
    last = max(int(r["step"]) for r in rows)
    assert last >= KILL_STEPS - 10, "the survivors flew on"
    last3 = max((int(r["step"]) for r in rows if r["agent"] == "3"), default=-1)
    assert 0 <= last3 < KILL_AT + 50, f"agent 3 died mid-run (its last recorded step is {last3})"
    tail = [r for r in rows if int(r["step"]) > last - TAIL_STEPS and r["agent"] in ("1", "2", "4")]
    squares = [float(r["ex"]) ** 2 + float(r["ey"]) ** 2 + float(r["ez"]) ** 2 for r in tail]
    rms = (sum(squares) / len(squares)) ** 0.5
    assert rms < RMS_BOUND_M, f"agents 1, 2 and 4 reach the formation without agent 3 (tail RMS {rms} m)"

    for i in (2, 4):  # ring 1-2-3-4-1: agent 3's neighbours; agent 1 is their other one
        used = result.agent_stats[i]["neighbour_steps"]  # {neighbour: steps at which its sample was used}
        assert used["3"] < KILL_AT + 50, f"agent {i} saw its link to agent 3 go down: {used}"
        assert used["3"] < used["1"], f"agent {i} kept using agent 1's samples: {used}"
