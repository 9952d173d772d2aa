"""Runs one swarm on this machine: netem (unless no_netem), N agents and the ground station, each a
supervised process. Waits for the ground station, reports any other process that dies unexpectedly,
lets the rest finish, stops what is left and returns a SwarmResult: exit codes, the summary, every
process's stats JSON and the paths of the run."""
import dataclasses
import json
import os
import sys
import time
from typing import Callable, Dict, Optional, Sequence

from . import commands, fleet, pki, recording, tools
from .layout import RunLayout
from .scenario import Scenario, load_scenario
from .supervisor import DEFAULT_GRACE_S, ChildEnd, Interrupted, Supervisor, format_summary

REPO_DIR = os.path.abspath(os.path.join(os.path.dirname(__file__), os.pardir, os.pardir))
DEFAULT_BUILD = os.path.join(REPO_DIR, "build")
MODES = ("lockstep", "realtime")
NETEM, GROUND, CFSIM = "netem", "ground", "cfsim"
POLL_S = 0.1
LINGER_S = 10.0          # after the ground station ends: the others may finish on their own
WATCHDOG_MARGIN_S = 30.0  # beyond the ground station's own --timeout and --match-timeout
FULL_REPORTS = 3         # failures reported with their log's tail; later ones in one line each


def agent_name(agent_id):
    return f"agent_{agent_id}"


def default_qos(config):
    """qos.yaml next to the scenario if there is one, else the repository's config/qos.yaml."""
    beside = os.path.join(os.path.dirname(os.path.abspath(config)), "qos.yaml")
    return beside if os.path.exists(beside) else os.path.join(REPO_DIR, "config", "qos.yaml")


def _stderr(message):
    print(f"skein-launch: {message}", file=sys.stderr, flush=True)


@dataclasses.dataclass
class SwarmOptions:
    """What to run. steps overrides the scenario's step count through skein-ground --steps (the
    scenario file is never rewritten); timeout_s is skein-ground's --timeout."""

    config: str
    build: str = DEFAULT_BUILD
    qos: Optional[str] = None           # None: default_qos(config)
    mode: str = "lockstep"
    no_netem: bool = False
    domain: Optional[int] = None
    out: str = "out/run"
    steps: Optional[int] = None
    timeout_s: float = 600.0            # 0: none
    spread_ticks: bool = False          # realtime only: skein-agent --tick-phase spread
    rt_priority: int = 0                # realtime only: SCHED_FIFO priority of the loop threads
    relay: str = "samples"              # realtime via netem: samples | realization (--relay)
    extra_agent_args: Sequence[str] = ()
    linger_s: float = LINGER_S
    grace_s: float = DEFAULT_GRACE_S
    match_timeout_s: float = commands.MATCH_TIMEOUT_S
    # The agents' --mission-timeout and netem's --startup-timeout (None: theirs, 60 s); a large
    # swarm on one host needs more than 60 s to discover itself.
    startup_timeout_s: Optional[float] = None
    clean_shm: bool = True
    crazyflies: Optional[str] = None    # fleet file: skein-ground flies these Crazyflies (realtime)
    uplink: str = "stream"              # stream | upload
    cfsim: bool = False                 # serve the fleet's udp:// robots with skein-cfsim

    def check(self):
        if self.mode not in MODES:
            raise commands.LaunchError(f"mode must be one of {', '.join(MODES)}, not {self.mode!r}")
        if self.startup_timeout_s is not None and not self.startup_timeout_s > 0:
            raise commands.LaunchError(f"startup timeout must be > 0 s, not {self.startup_timeout_s}")
        if self.steps is not None and self.steps < 1:
            raise commands.LaunchError(f"steps must be >= 1, not {self.steps}")
        if self.crazyflies is not None and self.mode != "realtime":
            raise commands.LaunchError("Crazyflies fly in real time: use mode realtime")
        if self.cfsim and self.crazyflies is None:
            raise commands.LaunchError("cfsim serves the fleet of a crazyflies file: give one")


@dataclasses.dataclass
class Action:
    """Something to do once while the swarm runs: when after_s seconds have passed since the
    processes were started, or when the recording has reached step at_step (exactly one of the two)."""

    run: Callable[["SwarmRun"], None]
    after_s: Optional[float] = None
    at_step: Optional[int] = None

    def __post_init__(self):
        if (self.after_s is None) == (self.at_step is None):
            raise ValueError("an Action needs exactly one of after_s and at_step")

    def due(self, elapsed_s, step):
        if self.after_s is not None:
            return elapsed_s >= self.after_s
        return step is not None and step >= self.at_step


def kill_action(name, after_s=None, at_step=None):
    """Kill child `name` with SIGKILL, on purpose (a test hook: its death is not a failure)."""
    return Action(lambda run: run.kill(name), after_s=after_s, at_step=at_step)


def start_action(name, argv, after_s=None, at_step=None):
    """Start one more supervised child (e.g. `skein-netem set CHANGE`); its exit code is reported."""
    return Action(lambda run: run.start(name, argv), after_s=after_s, at_step=at_step)


class SwarmRun:
    """The running swarm, as actions and on_poll callbacks see it."""

    def __init__(self, options, scenario, layout, supervisor, log):
        self.options, self.scenario, self.layout, self.supervisor = options, scenario, layout, supervisor
        self.log = log
        self.t0 = time.monotonic()
        self.timed_out = False
        self.aborted = False
        self.reported = 0

    @property
    def elapsed_s(self):
        return time.monotonic() - self.t0

    def kill(self, name):
        self.supervisor.kill(name)
        self.log(f"killed {name} on purpose")

    def start(self, name, argv, stdout_path=None):
        self.supervisor.start(name, argv, self.layout.log(name), stdout_path)

    def pids(self):
        return self.supervisor.pids()

    def recorded_step(self):
        return recording.max_step(self.layout.db)

    def on_end(self, end):
        """Reports a child that ended: the ground station if it failed, any other if it died."""
        if end.name == GROUND and not end.ok and not end.stopped:
            self.log(f"the ground station failed: {end.report()}")
        elif end.name != GROUND and end.failed:
            self.log(f"died unexpectedly: {self._describe(end)}")
            if end.name == NETEM:
                self.log("without netem the swarm cannot go on; stopping it")
                self.aborted = True

    def _describe(self, end):
        self.reported += 1
        return end.report() if self.reported <= FULL_REPORTS else f"{end.name}: {end.status()}"


@dataclasses.dataclass
class SwarmResult:
    scenario: Scenario
    layout: RunLayout
    ends: Dict[str, ChildEnd]
    summary: Optional[dict]
    netem_stats: Optional[dict]
    ground_stats: Optional[dict]
    agent_stats: Dict[int, Optional[dict]]
    cfsim_stats: Optional[dict] = None
    timed_out: bool = False
    aborted: bool = False               # netem died, so the run was stopped early
    interrupted_by: Optional[int] = None  # the stop signal the launcher got

    @property
    def ground(self):
        return self.ends.get(GROUND)

    @property
    def failures(self):
        """Every process but the ground station that died on its own with an error."""
        return [e for e in self.ends.values() if e.failed and e.name != GROUND]

    @property
    def sigkilled(self):
        return [e.name for e in self.ends.values() if e.sigkilled]

    @property
    def ground_ok(self):
        return self.ground is not None and self.ground.ok and self.summary is not None

    @property
    def ok(self):
        return (self.ground_ok and not self.failures and not self.timed_out and not self.aborted
                and self.interrupted_by is None)

    @property
    def exit_code(self):
        if self.interrupted_by is not None:
            return 128 + self.interrupted_by
        return 0 if self.ok else 1

    def report_lines(self):
        """How every process ended, one line per distinct status."""
        return format_summary(self.ends.values())


def swarm_commands(options, scenario, layout):
    """{child name: (argv, stdout path or None)} of the whole swarm, in start order."""
    config = os.path.abspath(options.config)
    qos = os.path.abspath(options.qos) if options.qos else default_qos(config)
    shared = commands.shared_options(config, qos, options.domain)
    realtime = options.mode == "realtime"
    rt = options.rt_priority if realtime else 0
    n = scenario.num_agents
    out = {}
    if not options.no_netem:
        out[NETEM] = (commands.netem_argv(options.build, shared, options.mode, layout.netem_stats, rt,
                                          relay=options.relay if realtime else "samples",
                                          startup_timeout_s=options.startup_timeout_s), None)
    for i in range(1, n + 1):
        out[agent_name(i)] = (commands.agent_argv(
            options.build, shared, i, options.mode, layout.agent_stats(i), no_netem=options.no_netem,
            spread_ticks=options.spread_ticks and realtime, rt_priority=rt, extra=options.extra_agent_args,
            relay=options.relay if realtime and not options.no_netem else "samples",
            mission_timeout_s=options.startup_timeout_s), None)
    crazyflies = os.path.abspath(options.crazyflies) if options.crazyflies else None
    if options.cfsim:
        out[CFSIM] = (commands.cfsim_argv(options.build, fleet.load_simulated_fleet(crazyflies),
                                          layout.cfsim_stats), None)
    out[GROUND] = (commands.ground_argv(
        options.build, shared, options.mode, layout.db, layout.ground_stats,
        expect_readers=n if options.no_netem else n + 1, timeout_s=options.timeout_s, steps=options.steps,
        match_timeout_s=options.match_timeout_s, crazyflies=crazyflies, uplink=options.uplink), layout.summary)
    return out


def run_swarm(options, actions=(), on_poll=None, log=_stderr):
    """Runs the swarm to its end and returns a SwarmResult. A stop signal (SIGTERM, SIGINT, SIGHUP)
    stops every process and shows up as result.interrupted_by. Raises ScenarioError or LaunchError
    before starting anything if the scenario, an option or a binary is wrong."""
    options.check()
    scenario = load_scenario(options.config)
    layout = RunLayout(options.out)
    argvs = swarm_commands(options, scenario, layout)
    layout.prepare()
    # DDS Security: the PKI must hold every identity of the run (made on first use).
    config = os.path.abspath(options.config)
    pki.ensure_pki(options.build, os.path.abspath(options.qos) if options.qos else default_qos(config),
                   scenario.num_agents, log)
    if options.clean_shm:
        tools.clean_shm()
    log(f"{scenario.num_agents} agents, mode {options.mode}{', no netem' if options.no_netem else ''}; "
        f"logs in {layout.logs}")
    supervisor = Supervisor(grace_s=options.grace_s)
    run = SwarmRun(options, scenario, layout, supervisor, log)
    interrupted_by = None
    try:
        with supervisor:
            for name, (argv, stdout_path) in argvs.items():
                run.start(name, argv, stdout_path)
            run.t0 = time.monotonic()
            _watch(run, list(actions), on_poll)
            _linger(run, on_poll)
            supervisor.stop(first=(NETEM,))
            for end in supervisor.poll():
                run.on_end(end)
    except Interrupted as e:
        interrupted_by = e.signo
        log(f"{e}; every process has been stopped")
    return _result(run, interrupted_by)


def _watch(run, pending, on_poll):
    """Until the ground station ends (or netem dies, or the watchdog fires), reporting ends and
    running the actions that fall due."""
    o = run.options
    # timeout_s 0 means none, for skein-ground and for this watchdog alike.
    deadline = run.t0 + o.timeout_s + o.match_timeout_s + WATCHDOG_MARGIN_S if o.timeout_s > 0 else float("inf")
    while True:
        for end in run.supervisor.poll():
            run.on_end(end)
        if run.supervisor.end(GROUND) is not None or run.aborted:
            return
        if time.monotonic() > deadline:
            run.timed_out = True
            run.log(f"the ground station has not finished after {deadline - run.t0:.0f} s; stopping the swarm")
            return
        step = run.recorded_step() if any(a.at_step is not None for a in pending) else None
        for action in [a for a in pending if a.due(run.elapsed_s, step)]:
            pending.remove(action)
            action.run(run)
        if on_poll:
            on_poll(run)
        time.sleep(POLL_S)


def _linger(run, on_poll):
    """After the ground station: give the others linger_s to finish on their own."""
    if run.aborted or run.timed_out:
        return
    deadline = time.monotonic() + run.options.linger_s
    while run.supervisor.running() and time.monotonic() < deadline:
        for end in run.supervisor.poll():
            run.on_end(end)
        if on_poll:
            on_poll(run)
        time.sleep(POLL_S)


def _read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def _result(run, interrupted_by):
    layout = run.layout
    return SwarmResult(
        scenario=run.scenario, layout=layout, ends=run.supervisor.ends(), summary=_read_json(layout.summary),
        netem_stats=_read_json(layout.netem_stats), ground_stats=_read_json(layout.ground_stats),
        agent_stats={i: _read_json(layout.agent_stats(i)) for i in range(1, run.scenario.num_agents + 1)},
        cfsim_stats=_read_json(layout.cfsim_stats),
        timed_out=run.timed_out, aborted=run.aborted, interrupted_by=interrupted_by)
