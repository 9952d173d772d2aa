"""A launcher for test_signals.py: supervises a sleeper, a child whose grandchild ignores SIGTERM
and a child whose grandchild has a session of its own and ignores SIGTERM too, prints "ready" once
all of them run, and waits. A stop signal must end every one of them and exit 128 + signo.

Usage: dummy_launcher.py WORK_DIR"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, os.pardir, os.pardir, "ground_station"))
sys.path.insert(0, HERE)

import children  # noqa: E402
from skein_launch import Interrupted, Supervisor  # noqa: E402

GRACE_S = 0.3


def main(work):
    try:
        with Supervisor(grace_s=GRACE_S) as sup:
            sup.start("sleeper", children.sleeper(), os.path.join(work, "sleeper.log"))
            for name, new_session in (("group", False), ("session", True)):
                pid_file = os.path.join(work, name + ".pid")
                sup.start(name, children.with_grandchild(pid_file, new_session), os.path.join(work, name + ".log"))
                children.read_pid(pid_file)
            print("ready", flush=True)
            sup.wait()
    except Interrupted as e:
        return e.exit_code
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
