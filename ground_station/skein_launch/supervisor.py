"""Named child processes: start each in a session of its own (a terminal's Ctrl-C reaches only the
launcher), poll for the ones that ended, kill one on purpose, and stop them all: SIGTERM, then
SIGKILL after a grace period, grandchildren included (psutil). As a context manager it also stops
them on an exception, and on SIGTERM, SIGINT or SIGHUP, which then raise Interrupted."""
import contextlib
import dataclasses
import os
import signal
import subprocess
import threading
import time

import psutil

STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)
DEFAULT_GRACE_S = 5.0   # SIGTERM -> SIGKILL
REAP_TIMEOUT_S = 5.0    # after SIGKILL
WAIT_POLL_S = 0.02
LOG_TAIL_CHARS = 2000


def signal_name(signo):
    try:
        return signal.Signals(signo).name
    except ValueError:
        return f"signal {signo}"


class Interrupted(Exception):
    """The launcher got one of STOP_SIGNALS. By the time it leaves the Supervisor's `with` block,
    every child has been stopped."""

    def __init__(self, signo):
        super().__init__(f"interrupted by {signal_name(signo)}")
        self.signo = signo

    @property
    def exit_code(self):
        """128 + the signal number, the shell's convention."""
        return 128 + self.signo


@dataclasses.dataclass(frozen=True)
class ChildEnd:
    """How one child ended."""

    name: str
    pid: int
    returncode: int           # as Popen's: -N when signal N killed it
    log_path: str
    log_tail: str = ""
    on_purpose: bool = False  # killed with Supervisor.kill()
    stopped: bool = False     # still running when Supervisor.stop() ended it
    sigkilled: bool = False   # stop() needed SIGKILL after the grace period

    @property
    def signal(self):
        return -self.returncode if self.returncode < 0 else None

    @property
    def ok(self):
        return self.returncode == 0

    @property
    def failed(self):
        """Ended on its own with an error: not ok, not killed on purpose, not stopped by us."""
        return not self.ok and not self.on_purpose and not self.stopped

    def status(self):
        """'ok', 'exit 3' or 'killed by SIGSEGV', and why if the supervisor ended it."""
        if self.ok:
            how = "ok"
        elif self.signal:
            how = f"killed by {signal_name(self.signal)}"
        else:
            how = f"exit {self.returncode}"
        if self.on_purpose:
            return how + " (killed on purpose)"
        if self.sigkilled:
            return how + " (stopped; needed SIGKILL)"
        return how + " (stopped)" if self.stopped else how

    def report(self):
        """Which child, how it ended, and the last lines of its log."""
        tail = self.log_tail.rstrip()
        text = f"{self.name} (pid {self.pid}): {self.status()}"
        return text + (f"; last lines of {self.log_path}:\n{tail}" if tail else f"; log {self.log_path} is empty")


def format_summary(ends):
    """One line per distinct status, naming the children that ended that way."""
    by_status = {}
    for end in ends:
        by_status.setdefault(end.status(), []).append(end.name)
    return [f"{status}: {', '.join(names)}" for status, names in by_status.items()]


class _Child:
    def __init__(self, name, popen, log_path, files):
        self.name, self.popen, self.log_path, self.files = name, popen, log_path, files
        self.on_purpose = self.stopped = self.sigkilled = False
        self.end = None
        self.reported = False


class Supervisor:
    """Owns the children it starts. Use it as a context manager: leaving the block stops every
    child, and SIGTERM, SIGINT or SIGHUP inside it raise Interrupted (signal handlers are installed
    only when entered from the main thread and handle_signals is true)."""

    def __init__(self, grace_s=DEFAULT_GRACE_S, handle_signals=True):
        self.grace_s = grace_s
        self.handle_signals = handle_signals
        self.interrupted_by = None  # the first stop signal received, if any
        self._children = {}         # name -> _Child, in start order
        self._saved_handlers = {}
        self._defer = 0             # > 0: a signal is only recorded, raised when the count drops to 0
        self._raised = False

    # ---- context manager and signals ----------------------------------------------------------

    def __enter__(self):
        if self.handle_signals and threading.current_thread() is threading.main_thread():
            for s in STOP_SIGNALS:
                self._saved_handlers[s] = signal.signal(s, self._on_signal)
        return self

    def __exit__(self, exc_type, exc, tb):
        for _ in range(2):  # a signal may land before stop() starts deferring them
            try:
                self.stop()
                break
            except Interrupted:
                pass
        for s, handler in self._saved_handlers.items():
            signal.signal(s, handler)
        self._saved_handlers = {}
        if exc_type is None and self.interrupted_by is not None:
            self._raised = True
            raise Interrupted(self.interrupted_by)
        return False

    def _on_signal(self, signo, frame):
        if self.interrupted_by is None:
            self.interrupted_by = signo
        if self._defer == 0 and not self._raised:
            self._raised = True
            raise Interrupted(signo)

    @contextlib.contextmanager
    def _signals_deferred(self, raise_after=True):
        """A signal arriving inside the block cannot leave a half-started or half-stopped child."""
        self._defer += 1
        try:
            yield
        finally:
            self._defer -= 1
        if raise_after and self._defer == 0 and self.interrupted_by is not None and not self._raised:
            self._raised = True
            raise Interrupted(self.interrupted_by)

    # ---- children ----------------------------------------------------------------------------

    def start(self, name, argv, log_path, stdout_path=None, env=None):
        """Starts argv as child `name`: stderr (and stdout, unless stdout_path) to log_path, stdin
        from /dev/null, in a new session. Returns its pid."""
        if name in self._children:
            raise ValueError(f"a child named {name} was already started")
        with self._signals_deferred():
            files = [open(log_path, "w", encoding="utf-8")]
            try:
                if stdout_path:
                    files.append(open(stdout_path, "w", encoding="utf-8"))
                popen = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=files[-1], stderr=files[0],
                                         env=env, start_new_session=True)
            except BaseException:
                for f in files:
                    f.close()
                raise
            self._children[name] = _Child(name, popen, log_path, files)
        return popen.pid

    def poll(self):
        """The ChildEnds of the children that ended since the last poll()."""
        self._reap()
        new = [c for c in self._children.values() if c.end is not None and not c.reported]
        for c in new:
            c.reported = True
        return [c.end for c in new]

    def running(self):
        """Names of the children still running, in start order."""
        self._reap()
        return [c.name for c in self._children.values() if c.end is None]

    def pids(self):
        """{name: pid} of the children still running."""
        self._reap()
        return {c.name: c.popen.pid for c in self._children.values() if c.end is None}

    def end(self, name):
        """The ChildEnd of `name`, or None while it runs."""
        self._reap()
        return self._children[name].end

    def ends(self):
        """{name: ChildEnd} of every child that ended, in start order."""
        self._reap()
        return {c.name: c.end for c in self._children.values() if c.end is not None}

    def wait(self, names=None, timeout=None):
        """Waits until the named children (default: all) have ended; False on timeout."""
        names = list(self._children) if names is None else list(names)
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            self._reap()
            if all(self._children[n].end is not None for n in names):
                return True
            if deadline is not None and time.monotonic() >= deadline:
                return False
            time.sleep(WAIT_POLL_S)

    def kill(self, name, sig=signal.SIGKILL):
        """Sends `sig` to child `name` (and its process group) on purpose: its end is no failure."""
        child = self._children[name]
        self._reap()
        if child.end is None:  # not reaped, so its pid (= its group id) cannot have been reused
            child.on_purpose = True
            with contextlib.suppress(ProcessLookupError):
                os.killpg(child.popen.pid, sig)

    def stop(self, first=()):
        """Stops every child still running, and what they started: SIGTERM, SIGKILL after grace_s.
        Children named in `first` get their SIGTERM (and grace period) before the others."""
        with self._signals_deferred(raise_after=False):
            self._reap()
            running = [c for c in self._children.values() if c.end is None]
            ended = [c for c in self._children.values() if c.end is not None]
            waves = [[c for c in running if c.name in first], [c for c in running if c.name not in first] + ended]
            signalled = {}
            for wave in waves:
                for c in wave:
                    c.stopped = c.stopped or c.end is None
                procs = self._processes(wave)
                _send(procs.values(), signal.SIGTERM)
                signalled.update(procs)
                self._wait_gone(procs.values(), self.grace_s)
            signalled.update(self._processes(self._children.values()))  # started since the SIGTERM
            left = [p for p in signalled.values() if _alive(p)]
            for c in running:
                c.sigkilled = any(p.pid == c.popen.pid for p in left)
            _send(left, signal.SIGKILL)
            self._wait_gone(left, REAP_TIMEOUT_S)
            for c in running:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    c.popen.wait(timeout=REAP_TIMEOUT_S)
            self._reap()

    # ---- internals ---------------------------------------------------------------------------

    def _reap(self):
        for c in self._children.values():
            if c.end is None and c.popen.poll() is not None:
                for f in c.files:
                    f.close()
                c.end = ChildEnd(name=c.name, pid=c.popen.pid, returncode=c.popen.returncode, log_path=c.log_path,
                                 log_tail=_tail(c.log_path), on_purpose=c.on_purpose, stopped=c.stopped,
                                 sigkilled=c.sigkilled)

    def _processes(self, children):
        """{pid: psutil.Process} of the running children and their descendants, and of whatever is
        left in the process group of any of them (a grandchild whose parent already exited)."""
        roots = [c.popen.pid for c in children if c.end is None]
        groups = {c.popen.pid: c.end is None for c in children}  # a child's group id is its pid
        if not groups:
            return {}
        table, kids = {}, {}
        for p in psutil.process_iter(["ppid"]):
            with contextlib.suppress(ProcessLookupError, PermissionError):
                table[p.pid] = (p, os.getpgid(p.pid))
                kids.setdefault(p.info["ppid"], []).append(p.pid)
        procs = {}
        frontier = [pid for pid in roots if pid in table]
        while frontier:
            pid = frontier.pop()
            if pid not in procs:
                procs[pid] = table[pid][0]
                frontier += [k for k in kids.get(pid, []) if k in table]
        for pid, (p, group) in table.items():
            # The id of an ended child's group can only have been reused by a new leader of that id.
            if group in groups and pid != os.getpid() and (groups[group] or pid != group):
                procs.setdefault(pid, p)
        return procs

    def _wait_gone(self, procs, timeout):
        deadline = time.monotonic() + timeout
        procs = list(procs)
        while any(_alive(p) for p in procs) and time.monotonic() < deadline:
            self._reap()
            time.sleep(WAIT_POLL_S)
        self._reap()


def _alive(proc):
    try:
        return proc.is_running() and proc.status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def _send(procs, sig):
    for p in procs:
        with contextlib.suppress(psutil.NoSuchProcess, psutil.AccessDenied):
            p.send_signal(sig)


def _tail(path, chars=LOG_TAIL_CHARS):
    """The last `chars` characters of a log, from a line start."""
    try:
        with open(path, "rb") as f:
            f.seek(0, os.SEEK_END)
            size = f.tell()
            f.seek(max(0, size - chars))
            text = f.read().decode("utf-8", errors="replace")
    except OSError:
        return ""
    if size > chars and "\n" in text:
        text = text[text.index("\n") + 1:]
    return text
