"""What the fault tests (test_lockstep_abort.py, test_restart.py, test_flood.py) share: their DDS
domains (set in each module, so that conftest.py need not know them), when a child stopped, and
read-only queries on the recording."""
import contextlib
import os
import sqlite3
import time
import urllib.request

from skein_launch import Action, commands

# One DDS domain per test, away from conftest.py's.
DOMAINS = {
    "test_a_killed_netem_stops_the_lockstep_swarm_and_keeps_the_recording": 140,
    "test_an_abort_tick_stops_the_lockstep_swarm_at_once": 141,
    "test_realtime_flies_on_without_netem": 142,
    "test_a_restarted_agent_rejoins_the_running_mission": 143,
    "test_a_restarted_ground_station_goes_on_recording_into_the_same_database": 144,
    "test_a_flood_is_counted_and_costs_the_recorder_no_state": 145,
}


def domain_of(request):
    name = request.node.name
    assert name in DOMAINS, f"give {name} a DDS domain of its own in tests/dds/fault_support.py"
    return DOMAINS[name]


def stopped_after_s(result, name, t_ns):
    """Seconds from CLOCK_REALTIME t_ns to child `name`'s last log line (written as it stops)."""
    return os.path.getmtime(result.layout.log(name)) - t_ns / 1e9


def timed_action(action, at_step=None, after_s=None):
    """An Action that runs action(run) and remembers when: .t_mono, .t_ns (CLOCK_REALTIME) and the
    recorded step then (.step)."""
    holder = {}

    def run(r):
        holder["t_mono"], holder["t_ns"], holder["step"] = time.monotonic(), time.time_ns(), r.recorded_step()
        action(r)

    a = Action(run, at_step=at_step, after_s=after_s)
    a.when = holder
    return a


def fault_clock_argv(build, qos, domain, reason, duration_s=10.0):
    """skein-fault-clock: forged ClockTicks with `reason` as abort_reason, as skein_netem."""
    path = commands.binary(build, "agent").replace("skein-agent", "skein-fault-clock")
    return [path, "--qos", qos, "--domain", str(domain), "--reason", reason, "--duration", f"{duration_s:g}"]


def query(db, sql, args=()):
    uri = "file:" + urllib.request.pathname2url(db) + "?mode=ro"
    with contextlib.closing(sqlite3.connect(uri, uri=True, timeout=5.0)) as con:
        return con.execute(sql, args).fetchall()


def integrity(db):
    return query(db, "PRAGMA integrity_check")[0][0]


def events(db, kind=None):
    rows = query(db, "SELECT t_ns, kind, detail FROM events ORDER BY rowid")
    return [r for r in rows if kind is None or r[1] == kind]


def read_log(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        return f.read()
