"""netem's control plane, against a real realtime swarm: changes go on skein/netem_change, netem
alone answers on skein/netem_config; a change is accepted only from skein_ground or skein_netem_ctl,
is validated exactly as a change file is (out of range: refused, never capped), leaves the running
configuration untouched when refused, and `skein-netem set` reports netem's answer."""
import os
import re

import pytest
import yaml

from skein_launch import SwarmOptions, commands, run_swarm, start_action
from swarm_checks import QOS, SECURED_QOS, SECURED_SKIP, SECURED_SKIP_REASON, repo_path

# Away from conftest.py's and fault_support.py's domains.
DOMAINS = {
    "test_changes_are_authorised_validated_and_answered": 150,
    "test_set_times_out_without_an_answer": 151,
}
SCENARIO = repo_path("tests", "data", "realtime_sigma005.yaml")  # 4 agents, 400 steps of 0.05 s


@pytest.fixture
def domain(request):
    return DOMAINS[request.node.name]


def qos_without_security(tmp_path):
    """config/qos.yaml with DDS Security off: netem's own writer check is what is tested (under
    security the permissions already keep other identities off skein/netem_change)."""
    with open(QOS, encoding="utf-8") as f:
        qos = yaml.safe_load(f)
    qos["security"] = {"enabled": False}
    path = tmp_path / "qos_no_security.yaml"
    path.write_text(yaml.safe_dump(qos, sort_keys=False))
    return str(path)


def poke_argv(build, qos, domain, who, revision, **values):
    """skein-change-poke: one raw, unvalidated NetemChange as participant `who`."""
    argv = [os.path.join(build, "skein-change-poke"), "--qos", qos, "--domain", str(domain), "--as", who,
            "--revision", str(revision)]
    for key, value in values.items():
        argv += [f"--{key.replace('_', '-')}", str(value)]
    return argv


def run(build, qos, domain, tmp_path, actions, check_ground=True, **options):
    """The swarm, not asserted ok: refused changes end their children with exit 1 on purpose."""
    result = run_swarm(SwarmOptions(config=SCENARIO, build=build, qos=qos, domain=domain,
                                    out=str(tmp_path / "swarm"), mode="realtime", **options), actions=actions)
    if result.interrupted_by is not None:
        pytest.exit(f"interrupted by signal {result.interrupted_by}", returncode=result.exit_code)
    if check_ground:
        assert result.ground_ok, "\n".join(result.report_lines())
    return result


def log_of(result, name):
    with open(result.layout.log(name), encoding="utf-8", errors="replace") as f:
        return f.read()


def test_changes_are_authorised_validated_and_answered(build_dir, domain, tmp_path):
    qos = qos_without_security(tmp_path)

    def change_file(name, text):
        path = tmp_path / f"{name}.yaml"
        path.write_text(text)
        return commands.netem_set_argv(build_dir, str(path), qos=qos, domain=domain)

    actions = [
        # An agent's identity took every link down with p = 0.
        start_action("poke_agent_p0", poke_argv(build_dir, qos, domain, "skein_agent_1", 11, p=0), after_s=2.0),
        # The wire applied p = 2, which `skein-netem set` refuses; and tau_max 1000 was capped to 32.
        start_action("poke_p2", poke_argv(build_dir, qos, domain, "skein_netem_ctl", 12, p=2), after_s=3.0),
        start_action("poke_tau1000", poke_argv(build_dir, qos, domain, "skein_netem_ctl", 13, tau_max=1000),
                     after_s=4.0),
        # Refused, but netem kept the bad links, so every later change was refused too.
        start_action("set_bad_links", change_file("bad_links", "links: [[1, 999]]\n"), after_s=5.0),
        # Two sets in the same second (their revisions collided), both valid.
        start_action("set_p", change_file("p", "p: 0.9\n"), after_s=7.0),
        start_action("set_t_m", change_file("t_m", "t_m: 0.1\n"), after_s=7.0),
    ]
    result = run(build_dir, qos, domain, tmp_path, actions)

    agent = log_of(result, "poke_agent_p0")
    assert "applied 0" in agent and "unauthorised" in agent, agent
    for name, why in (("poke_p2", "p: 2 is not a probability"), ("poke_tau1000", "tau_max: 1000 is outside")):
        out = log_of(result, name)
        assert "applied 0" in out and why in out, out

    bad = result.ends["set_bad_links"]
    assert bad.returncode == 1, bad.report()
    assert "agent 999 is not in the swarm of 4" in log_of(result, "set_bad_links")
    revisions = set()
    for name in ("set_p", "set_t_m"):
        assert result.ends[name].returncode == 0, result.ends[name].report()
        m = re.search(r"revision (\d+) applied at step (\d+)", log_of(result, name))
        assert m, log_of(result, name)
        revisions.add(m.group(1))
    assert len(revisions) == 2, "two sets in one second have distinct revisions"

    netem = result.netem_stats
    assert netem["change_rejections"]["unauthorised"] >= 1, netem
    assert netem["change_rejections"]["invalid"] >= 3, netem
    assert netem["changes_applied"] == 2, netem
    running = netem["running_config"]
    assert running["p"] == 0.9 and running["t_m_s"] == 0.1 and running["links"] == 4, running
    assert netem["verdicts"]["future"] == 0, "the step-0 states are not from the future"
    netem_log = log_of(result, "netem")
    assert "from 'skein_agent_1'" in netem_log and "from 'skein_netem_ctl'" in netem_log

    # Nothing was ever applied from the agent's p = 0: links kept going up after it.
    import sqlite3
    con = sqlite3.connect(result.layout.db)
    alive_late = con.execute("SELECT COUNT(*) FROM links WHERE step > 100 AND alive = 1").fetchone()[0]
    assert alive_late > 0, "the unauthorised p = 0 took no link down"


@pytest.mark.skipif(SECURED_SKIP, reason=SECURED_SKIP_REASON)
def test_set_times_out_without_an_answer(build_dir, domain, tmp_path):
    # A change due long after the mission ends is never answered: set says so and exits 1. With
    # DDS Security on (config/qos.yaml): skein_netem_ctl must be allowed to read the answers.
    change = tmp_path / "late.yaml"
    change.write_text("p: 0.5\napply_at_step: 100000\n")
    argv = commands.netem_set_argv(build_dir, str(change), qos=SECURED_QOS, domain=domain) + ["--answer-timeout", "3"]
    result = run(build_dir, SECURED_QOS, domain, tmp_path, [start_action("set_late", argv, after_s=2.0)],
                 check_ground=False)
    end = result.ends["set_late"]
    assert end.returncode == 1, end.report()
    assert "did not answer" in log_of(result, "set_late"), log_of(result, "set_late")
