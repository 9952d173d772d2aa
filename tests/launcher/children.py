"""Small child processes for the supervisor tests (Python one-liners run with this interpreter),
and helpers to wait for them and to check that pids are gone."""
import os
import sys
import textwrap
import time

import psutil

WAIT_S = 5.0


def py(code, *args):
    """argv running a Python snippet with this interpreter; args become sys.argv[1:]."""
    return [sys.executable, "-c", textwrap.dedent(code), *map(str, args)]


def sleeper():
    return py("import time; time.sleep(60)")


def exits(code, message):
    return py(f"import sys; print({message!r}, file=sys.stderr); sys.exit({code})")


def kills_itself(signo):
    return py(f"import os; os.kill(os.getpid(), {int(signo)})")


def ignores_term(ready):
    """Ignores SIGTERM (so only SIGKILL ends it); touches `ready` once it does."""
    return py("""
        import signal, sys, time
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        open(sys.argv[1], "w").close()
        time.sleep(60)
    """, ready)


def with_grandchild(pid_file, new_session=False, parent_exits=False):
    """Starts a grandchild that ignores SIGTERM (in a session of its own if new_session), writes its
    pid to pid_file once it ignores SIGTERM, then sleeps or (parent_exits) exits at once."""
    return py("""
        import subprocess, sys, time
        code = ("import signal, sys, time; signal.signal(signal.SIGTERM, signal.SIG_IGN); "
                "open(sys.argv[1] + '.tmp', 'w').write('ok'); time.sleep(60)")
        g = subprocess.Popen([sys.executable, "-c", code, sys.argv[1]], start_new_session=sys.argv[2] == "1")
        while True:
            try:
                open(sys.argv[1] + ".tmp").read()
                break
            except OSError:
                time.sleep(0.01)
        with open(sys.argv[1], "w") as f:
            f.write(str(g.pid))
        if sys.argv[3] != "1":
            time.sleep(60)
    """, pid_file, int(new_session), int(parent_exits))


def appends_on_term(path, tag):
    """On SIGTERM appends `tag` to `path` and exits 0; touches path + '.' + tag when ready."""
    return py("""
        import signal, sys, time
        def done(*_):
            with open(sys.argv[1], "a") as f:
                f.write(sys.argv[2])
            sys.exit(0)
        signal.signal(signal.SIGTERM, done)
        open(sys.argv[1] + "." + sys.argv[2], "w").close()
        time.sleep(60)
    """, path, tag)


def wait_for(predicate, timeout=WAIT_S):
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {predicate}")
        time.sleep(0.01)


def wait_for_file(path, timeout=WAIT_S):
    wait_for(lambda: os.path.exists(path) and os.path.getsize(path) >= 0, timeout)


def read_pid(path, timeout=WAIT_S):
    wait_for(lambda: os.path.exists(path) and open(path).read().strip(), timeout)
    return int(open(path).read())


def gone(pid):
    """True if pid no longer runs (a zombie waiting for a reaper that is not us counts as gone)."""
    try:
        return psutil.Process(pid).status() == psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return True
