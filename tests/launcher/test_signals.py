"""SIGTERM, SIGINT and SIGHUP sent to a real launcher process stop every child and grandchild
(checked with psutil), and the launcher exits 128 + the signal number."""
import os
import signal
import subprocess
import sys

import psutil
import pytest

import children

HERE = os.path.dirname(os.path.abspath(__file__))
EXIT_TIMEOUT_S = 10
DESCENDANTS = 5  # 3 children, 2 grandchildren


def start_launcher(argv):
    launcher = subprocess.Popen(argv, stdout=subprocess.PIPE, text=True)
    assert launcher.stdout.readline() == "ready\n"
    descendants = psutil.Process(launcher.pid).children(recursive=True)
    return launcher, [p.pid for p in descendants]


@pytest.mark.parametrize("signo", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP], ids=lambda s: s.name)
def test_a_stop_signal_ends_every_child_and_grandchild(tmp_path, signo):
    launcher, pids = start_launcher([sys.executable, os.path.join(HERE, "dummy_launcher.py"), str(tmp_path)])
    assert len(pids) == DESCENDANTS
    launcher.send_signal(signo)
    assert launcher.wait(timeout=EXIT_TIMEOUT_S) == 128 + signo
    assert [pid for pid in pids if not children.gone(pid)] == []
