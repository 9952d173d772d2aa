"""Supervisor: children's ends are reported with name and exit code or signal; stop() ends every
child and grandchild (SIGTERM, then SIGKILL); leaving the `with` block by an exception stops them."""
import os
import signal

import pytest

import children
from skein_launch import Supervisor
from skein_launch.supervisor import format_summary

GRACE_S = 0.3


@pytest.fixture
def sup():
    with Supervisor(grace_s=GRACE_S, handle_signals=False) as s:
        yield s


def test_a_clean_exit_is_reported_ok(sup, tmp_path):
    sup.start("quick", children.py("pass"), tmp_path / "quick.log")
    assert sup.wait(timeout=5)
    (end,) = sup.poll()
    assert (end.name, end.returncode, end.ok, end.failed, end.status()) == ("quick", 0, True, False, "ok")
    assert sup.poll() == []  # each end is reported once


def test_an_exit_code_is_reported_with_name_code_and_log_tail(sup, tmp_path):
    sup.start("agent_3", children.exits(3, "bad gains"), tmp_path / "agent_3.log")
    sup.wait(timeout=5)
    end = sup.end("agent_3")
    assert end.returncode == 3 and end.failed and end.status() == "exit 3"
    assert "bad gains" in end.log_tail
    assert end.report().startswith("agent_3 (pid ") and "exit 3" in end.report() and "bad gains" in end.report()


def test_a_death_by_signal_is_reported_with_the_signal_name(sup, tmp_path):
    sup.start("netem", children.kills_itself(signal.SIGUSR1), tmp_path / "netem.log")
    sup.wait(timeout=5)
    end = sup.end("netem")
    assert end.signal == signal.SIGUSR1 and end.failed
    assert end.status() == "killed by SIGUSR1"


def test_a_child_killed_on_purpose_is_no_failure(sup, tmp_path):
    sup.start("agent_3", children.sleeper(), tmp_path / "a.log")
    sup.kill("agent_3")
    sup.wait(timeout=5)
    end = sup.end("agent_3")
    assert end.signal == signal.SIGKILL and end.on_purpose and not end.failed
    assert end.status() == "killed by SIGKILL (killed on purpose)"


def test_each_child_has_a_session_of_its_own(sup, tmp_path):
    pid = sup.start("s", children.sleeper(), tmp_path / "s.log")
    assert os.getsid(pid) == pid != os.getsid(0)


def test_stdout_can_go_to_a_file_of_its_own(sup, tmp_path):
    code = "import sys; print('{\"a\": 1}'); print('a warning', file=sys.stderr)"
    sup.start("ground", children.py(code), tmp_path / "ground.log", stdout_path=tmp_path / "summary.json")
    sup.wait(timeout=5)
    assert (tmp_path / "summary.json").read_text() == '{"a": 1}\n'
    assert (tmp_path / "ground.log").read_text() == "a warning\n"


def test_stop_sends_sigterm_then_sigkill_to_who_ignores_it(sup, tmp_path):
    ready = tmp_path / "ready"
    polite = sup.start("polite", children.sleeper(), tmp_path / "p.log")
    stubborn = sup.start("stubborn", children.ignores_term(ready), tmp_path / "s.log")
    children.wait_for_file(ready)
    sup.stop()
    ends = sup.ends()
    assert ends["polite"].signal == signal.SIGTERM and ends["polite"].stopped and not ends["polite"].sigkilled
    assert ends["stubborn"].signal == signal.SIGKILL and ends["stubborn"].sigkilled
    assert not any(e.failed for e in ends.values())
    assert children.gone(polite) and children.gone(stubborn)


@pytest.mark.parametrize("new_session, parent_exits", [(False, False), (True, False), (False, True)],
                         ids=["same-group", "own-session", "orphaned"])
def test_stop_ends_grandchildren_that_ignore_sigterm(sup, tmp_path, new_session, parent_exits):
    pid_file = tmp_path / "grandchild.pid"
    sup.start("parent", children.with_grandchild(pid_file, new_session, parent_exits), tmp_path / "parent.log")
    grandchild = children.read_pid(pid_file)
    if parent_exits:
        sup.wait(["parent"], timeout=5)
    assert not children.gone(grandchild)
    sup.stop()
    children.wait_for(lambda: children.gone(grandchild))


def test_stop_signals_the_first_ones_first(sup, tmp_path):
    order = tmp_path / "order"
    for tag in ("b", "a"):
        sup.start(tag, children.appends_on_term(order, tag), tmp_path / f"{tag}.log")
        children.wait_for_file(f"{order}.{tag}")
    sup.stop(first=("a",))
    assert order.read_text() == "ab"
    assert all(e.ok and e.stopped for e in sup.ends().values())


def test_an_exception_in_the_block_stops_every_child(tmp_path):
    with pytest.raises(RuntimeError):
        with Supervisor(grace_s=GRACE_S, handle_signals=False) as s:
            pids = [s.start(f"c{i}", children.sleeper(), tmp_path / f"c{i}.log") for i in range(3)]
            raise RuntimeError("boom")
    assert all(children.gone(p) for p in pids)
    assert [e.status() for e in s.ends().values()] == ["killed by SIGTERM (stopped)"] * 3


def test_names_are_unique(sup, tmp_path):
    sup.start("x", children.sleeper(), tmp_path / "x.log")
    with pytest.raises(ValueError, match="x"):
        sup.start("x", children.sleeper(), tmp_path / "x2.log")


def test_the_summary_groups_children_by_how_they_ended(sup, tmp_path):
    for name, argv in (("a1", children.py("pass")), ("a2", children.exits(2, "")), ("a3", children.py("pass"))):
        sup.start(name, argv, tmp_path / f"{name}.log")
    sup.wait(timeout=5)
    assert format_summary(sup.ends().values()) == ["ok: a1, a3", "exit 2: a2"]
