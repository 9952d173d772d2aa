#!/usr/bin/python3
"""soak: a long realtime flight of N agents through the launcher, watched for slow failures.

    /usr/bin/python3 tests/soak/soak.py --agents 16 --minutes 30 [--plot] [--json out.json]

Flies netem + N agents + skein-ground in realtime mode with the skein_launch package (as
tests/bench/swarm_scale_bench.py does): a ring of N, 10 Hz by default, Bernoulli p = 0.9, uniform
delays, t_m = 2 sigma, for --minutes of mission time. While it flies, every process's RSS is sampled
with psutil every --sample-s seconds. Afterwards it reads the SQLite recording and the stats JSON of
every process and reports, as JSON (--json) and a readable summary:

  * RSS growth per process after warm-up: the median RSS of the last --window-s of the flight
    against that of the first --window-s after --warmup-s, in %, and the least-squares slope in
    MB per minute over the whole post-warm-up part;
  * late ticks (deadline misses) per minute of flight: a state is late when it was published more
    than one period after its tick was due (source_time_ns in the recording against the mission's
    start time + step sigma), the same definition as the agents' own `late_ticks`, whose totals,
    and the DDS DEADLINE misses they count, are reported too; and the slope of misses/minute over
    the minutes with its standard error (a trend is a slope more than 3 standard errors and more
    than --max-miss-slope from 0);
  * samples lost: states the recorder never got (ground missing_agent_steps), samples netem dropped
    as older than t_m, the agents' stale drops and the writes DDS refused;
  * the recording's size, and per agent the steps recorded, the first and last step and every gap
    (missing steps between them). A live agent (not reported lost by the ground station) must have
    every step.

Exit 0 when every target is met (RSS growth < --max-rss-growth-pct for every process, no miss
trend, no gap for any live agent, the flight completed), 1 otherwise; with --no-check the targets
are reported but the exit code is the flight's only. --plot writes rss_and_misses.png to the work
dir (matplotlib): RSS of every process over time and late ticks per minute.

Run with /usr/bin/python3 (python3-yaml, python3-psutil; python3-matplotlib for --plot). Every child
is stopped on exit, and on SIGINT, SIGTERM and SIGHUP.
"""
import argparse
import json
import math
import os
import signal
import sqlite3
import statistics
import sys
import tempfile
import time
import urllib.request

import psutil
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(SOURCE, "ground_station"))

from skein_launch import Interrupted, SwarmOptions, recording, run_swarm, tools  # noqa: E402
from skein_launch.supervisor import STOP_SIGNALS, signal_name  # noqa: E402

STARTUP_S = 60.0   # first process -> mission start (discovery of N + 2 participants, security)
TAIL_S = 15.0      # after the flight: agents linger, netem drains, stats are written
STOP_GRACE_S = 5.0
LAUNCHER = "launcher"
# States republished while an agent lingers after its last tick overwrite that step's
# source_time_ns; the last steps are left out of the lateness count.
END_STEPS_IGNORED = 3


def on_signal(signum, frame):
    raise Interrupted(signum)


def log(msg):
    print(f"soak: {msg}", file=sys.stderr, flush=True)


# ---- scenario ------------------------------------------------------------------------------------

def write_scenario(path, n, rate_hz, minutes, seed):
    """A ring of n at rate_hz for `minutes` of flight; the gains of tests/bench (Jury-stable on the
    ring with these delays, checked there)."""
    sigma = 1.0 / rate_hz
    steps = int(round(minutes * 60.0 * rate_hz))
    scenario = {
        "name": f"soak_ring{n}_{rate_hz:g}hz_{minutes:g}min",
        "num_agents": n,
        "sigma": sigma,
        "gains": {"k1": 1.0, "k2": 1.5},
        "topology": {"kind": "ring"},
        "link_model": {"kind": "bernoulli", "p": 0.9},
        "delays": {"t_m": 2 * sigma, "internal": {"default": {"kind": "uniform"}},
                   "channel": {"default": {"kind": "uniform"}}},
        # A rotating circle: the swarm keeps moving for the whole soak.
        "formation": {"kind": "circle_consistent", "radius": 2.0, "period_steps": max(2, int(round(20 * rate_hz)))},
        "initial": {"kind": "random", "position_range": 2.0, "velocity_range": 0.0},
        "seed": seed,
        "steps": steps,
    }
    with open(path, "w", encoding="utf-8") as f:
        f.write("# written by tests/soak/soak.py\n")
        yaml.safe_dump(scenario, f, sort_keys=False, default_flow_style=None)
    return steps, sigma


# ---- RSS sampling --------------------------------------------------------------------------------

class RssSampler:
    """RSS of every child (and the launcher) every period_s, with psutil."""

    def __init__(self, period_s):
        self.period_s = period_s
        self.next = time.monotonic()
        self.procs = {}    # pid -> psutil.Process (kept, so its identity is checked once)
        self.series = {}   # role -> [(realtime s, rss bytes)]

    def poll(self, run):
        if time.monotonic() < self.next:
            return
        self.next += self.period_s
        now = time.time()
        pids = {**{pid: role for role, pid in run.pids().items()}, os.getpid(): LAUNCHER}
        for pid, role in pids.items():
            if role is None:
                continue
            try:
                p = self.procs.get(pid) or self.procs.setdefault(pid, psutil.Process(pid))
                if p.status() == psutil.STATUS_ZOMBIE:
                    continue
                rss = p.memory_info().rss
            except psutil.Error:
                continue
            self.series.setdefault(role, []).append((now, rss))


def slope(xs, ys):
    """Least-squares slope and its standard error; (None, None) with fewer than 3 points."""
    n = len(xs)
    if n < 3:
        return None, None
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    if sxx == 0:
        return None, None
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    resid = sum((y - my - b * (x - mx)) ** 2 for x, y in zip(xs, ys))
    se = math.sqrt(resid / (n - 2) / sxx)
    return b, se


def rss_growth(series, t_warm, t_end, window_s):
    """Growth of one process's RSS after warm-up: median of the last window vs the first."""
    pts = [(t, r) for t, r in series if t_warm <= t <= t_end]
    if len(pts) < 4:
        return None
    first = [r for t, r in pts if t <= pts[0][0] + window_s]
    last = [r for t, r in pts if t >= pts[-1][0] - window_s]
    base, final = statistics.median(first), statistics.median(last)
    b, se = slope([(t - pts[0][0]) / 60.0 for t, _ in pts], [r / 2**20 for _, r in pts])
    return {"rss_mb_after_warmup": base / 2**20, "rss_mb_end": final / 2**20,
            "rss_mb_max": max(r for _, r in pts) / 2**20,
            "growth_pct": 100.0 * (final - base) / base if base else None,
            "slope_mb_per_min": b, "slope_se_mb_per_min": se, "samples": len(pts)}


# ---- the recording -------------------------------------------------------------------------------

def connect_ro(db):
    return sqlite3.connect("file:" + urllib.request.pathname2url(db) + "?mode=ro", uri=True, timeout=10.0)


def recording_report(db, n, steps, sigma, start_ns, lost_agents, late_start_steps=0):
    """Steps per agent with their gaps, and late states per minute of flight."""
    out = {"agents": {}, "gaps_live": [], "late_per_minute": []}
    with connect_ro(db) as con:
        # A row may hold only the input half (written from the next state); a recorded state has x.
        rows = con.execute("SELECT agent, step, source_time_ns FROM states WHERE x IS NOT NULL "
                           "ORDER BY agent, step").fetchall()
    by_agent = {}  # agent id 1..N, as the recorder stores it
    for a, step, src in rows:
        by_agent.setdefault(a, []).append((step, src))
    lost = set(lost_agents or [])
    for i in range(1, n + 1):
        pts = by_agent.get(i, [])
        st = [s for s, _ in pts]
        gaps = [[a + 1, b - 1] for a, b in zip(st, st[1:]) if b - a > 1]
        missing_tail = steps - st[-1] if st else steps + 1  # the flight's last step is `steps`
        rec = {"steps_recorded": len(st), "first_step": st[0] if st else None,
               "last_step": st[-1] if st else None, "gaps": gaps[:20], "gap_count": len(gaps),
               "missing_steps": sum(b - a + 1 for a, b in gaps), "live": i not in lost}
        out["agents"][str(i)] = rec
        # A live agent must have every step; the first ones may be missing only when allowed
        # (--allow-late-start-s: the recorder matched its writer after the mission started).
        head = st[0] if st else steps + 1
        if rec["live"] and (gaps or head > late_start_steps or missing_tail > 0):
            out["gaps_live"].append({"agent": i, "gaps": gaps[:20], "missing_head_steps": head,
                                     "missing_tail_steps": max(0, missing_tail),
                                     "first_step": rec["first_step"], "last_step": rec["last_step"]})
    # Lateness: source_time_ns against the due time of the tick that produced the state. The step
    # a tick publishes is one past the tick's index; the offset is measured, not assumed.
    if start_ns is None:
        return out
    period_ns = sigma * 1e9
    phases = [(src - start_ns) / period_ns - step for pts in by_agent.values() for step, src in pts
              if src and step > 0]
    if not phases:
        return out
    offset = math.floor(statistics.median(phases))  # e.g. -1: state k+1 comes from tick k
    # Bins of a minute, or an eighth of a short flight, so a trend has points to be fitted to.
    flight_s = steps * sigma
    bin_s = min(60.0, flight_s / 8)
    bins = max(1, int(math.ceil(flight_s / bin_s)))
    late, total = [0] * bins, [0] * bins
    for pts in by_agent.values():
        for step, src in pts:
            if step <= 0 or step > steps - END_STEPS_IGNORED or not src:
                continue
            due = start_ns + (step + offset) * period_ns
            b = min(bins - 1, int((step * sigma) // bin_s))
            total[b] += 1
            if src - due > period_ns:
                late[b] += 1
    out["tick_offset_steps"] = offset
    out["bin_s"] = bin_s
    out["bin_start_min"] = [k * bin_s / 60.0 for k in range(bins)]
    out["late_per_bin"] = late
    out["late_per_minute"] = [v * 60.0 / bin_s for v in late]
    out["states_per_bin"] = total
    return out


# ---- run -----------------------------------------------------------------------------------------

def run(args):
    work = os.path.abspath(args.work) if args.work else tempfile.mkdtemp(prefix="skein_soak_")
    os.makedirs(work, exist_ok=True)
    log(f"work dir {work}")
    scenario = os.path.join(work, "scenario.yaml")
    steps, sigma = write_scenario(scenario, args.agents, args.rate_hz, args.minutes, args.seed)
    flight_s = steps * sigma
    result = {"soak": "tests/soak/soak.py", "agents": args.agents, "rate_hz": args.rate_hz, "minutes": args.minutes,
              "steps": steps, "sigma_s": sigma, "work": work, "scenario": scenario, "cpus": os.cpu_count(),
              "warmup_s": args.warmup_s, "window_s": args.window_s, "sample_s": args.sample_s, "errors": []}
    with open("/proc/loadavg", encoding="ascii") as f:
        result["loadavg_before"] = f.read().split()[:3]
    budget_s = STARTUP_S + flight_s + TAIL_S
    options = SwarmOptions(config=scenario, build=args.build, qos=args.qos, mode="realtime", domain=args.domain,
                           out=os.path.join(work, "run"), timeout_s=budget_s, grace_s=STOP_GRACE_S)
    sampler = RssSampler(args.sample_s)
    t0 = time.monotonic()
    swarm = run_swarm(options, on_poll=sampler.poll, log=log)
    result["wall_s"] = time.monotonic() - t0
    with open("/proc/loadavg", encoding="ascii") as f:
        result["loadavg_after"] = f.read().split()[:3]
    if swarm.interrupted_by is not None:
        result["errors"].append(f"interrupted by {signal_name(swarm.interrupted_by)}")
        result["interrupted_by"] = swarm.interrupted_by
    elif swarm.timed_out:
        result["errors"].append(f"not finished within {budget_s:.0f} s; stopped")
    elif not swarm.ground_ok:
        status = swarm.ground.status() if swarm.ground else "did not run"
        result["errors"].append(f"the ground station failed ({status}; see {swarm.layout.log('ground')})")
    if swarm.failures:
        result["errors"].append("died: " + ", ".join(f"{e.name} ({e.status()})" for e in swarm.failures[:10]))

    db = swarm.layout.db
    start_ns = recording.mission_start_ns(db)
    result["mission_start_time_ns"] = start_ns
    result["recording_bytes"] = sum(os.path.getsize(db + s) for s in ("", "-wal") if os.path.exists(db + s))
    ground = swarm.ground_stats or {}
    lost_agents = ground.get("lost_agents", [])

    # RSS after warm-up, over the flight.
    rss = {}
    if start_ns is not None:
        t_warm = start_ns / 1e9 + args.warmup_s
        t_end = start_ns / 1e9 + flight_s
        for role, series in sorted(sampler.series.items()):
            g = rss_growth(series, t_warm, t_end, args.window_s)
            if g is not None:
                rss[role] = g
    else:
        result["errors"].append("mission start time unknown (no recording?)")
    result["rss"] = rss
    result["rss_series"] = {role: [[round(t - (start_ns or 0) / 1e9, 2), r] for t, r in s]
                            for role, s in sampler.series.items()}

    # Misses, samples lost, gaps.
    late_start = int(args.allow_late_start_s / sigma)
    rec = {}
    if os.path.exists(db):
        rec = recording_report(db, args.agents, steps, sigma, start_ns, lost_agents, late_start)
    result["recording"] = {k: v for k, v in rec.items() if k != "agents"}
    result["recording"]["per_agent"] = rec.get("agents", {})
    lpm = rec.get("late_per_minute", [])
    t_min = rec.get("bin_start_min", [])
    b, se = slope(t_min, lpm)
    if b is None and len(lpm) >= 2:
        b, se = 0.0, 0.0  # the same count in every bin: no trend
    result["misses"] = {"late_per_minute": lpm, "bin_start_min": t_min, "bin_s": rec.get("bin_s"),
                        "slope_per_min2": b, "slope_se": se}
    stats = {i: s for i, s in swarm.agent_stats.items() if s is not None}
    if len(stats) < args.agents:
        result["errors"].append(f"{args.agents - len(stats)} agents wrote no stats")
    result["agents_stats"] = {
        "reported": len(stats),
        "ticks": sum(s.get("ticks", 0) for s in stats.values()),
        "late_ticks": sum(s.get("late_ticks", 0) for s in stats.values()),
        "dds_deadline_misses": sum(s.get("deadline_misses", 0) for s in stats.values()),
        "stale_drops": sum(s.get("stale_drops", 0) for s in stats.values()),
        "rejected": sum(s.get("rejected", 0) for s in stats.values()),
        "writes_refused": sum(s.get("writes_refused", 0) for s in stats.values()),
        "jitter_p99_us_worst": max((s.get("jitter_p99_us", 0) for s in stats.values()), default=None),
        "jitter_max_us": max((s.get("jitter_max_us", 0) for s in stats.values()), default=None),
    }
    netem = swarm.netem_stats or {}
    result["samples_lost"] = {
        "ground_missing_agent_steps": ground.get("missing_agent_steps"),
        "netem_dropped_over_t_m": netem.get("dropped_over_t_m"),
        "netem_relayed": netem.get("relayed"),
        "netem_writes_refused": netem.get("writes_refused"),
        "agent_stale_drops": result["agents_stats"]["stale_drops"],
        "agent_writes_refused": result["agents_stats"]["writes_refused"],
    }
    result["lost_agents"] = lost_agents
    result["targets"] = targets(result, args)
    if args.plot:
        result["plot"] = plot(result, work)
    tools.clean_shm()
    return result


def targets(r, args):
    out = []
    for role, g in sorted(r["rss"].items()):
        if role == LAUNCHER:
            continue  # the Python launcher accumulates its own samples; not a skein process
        v = g["growth_pct"]
        out.append({"target": f"RSS growth after warm-up < {args.max_rss_growth_pct:g} %", "process": role,
                    "value": v, "met": v is not None and v < args.max_rss_growth_pct})
    m = r["misses"]
    b, se = m["slope_per_min2"], m["slope_se"]
    # A trend: significantly non-zero (3 SE) and larger than the tolerated drift.
    trend = b is not None and abs(b) > 3 * (se or 0) and abs(b) > args.max_miss_slope
    out.append({"target": f"no trend in late ticks per minute (|slope| <= 3 SE or <= {args.max_miss_slope:g})",
                "value": b, "met": b is not None and not trend})
    gaps = r["recording"].get("gaps_live", [])
    out.append({"target": "no gap in the recording for any live agent", "value": len(gaps), "met": not gaps})
    out.append({"target": "the flight completed (no process failure, no timeout)", "value": len(r["errors"]),
                "met": not r["errors"]})
    return out


def plot(r, work):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 7))
    for role, s in sorted(r["rss_series"].items()):
        if not s:
            continue
        agent = role.startswith("agent_")
        ax1.plot([t / 60.0 for t, _ in s], [v / 2**20 for _, v in s], lw=0.8 if agent else 1.6,
                 alpha=0.6 if agent else 1.0, label=None if agent else role)
    ax1.axvline(r["warmup_s"] / 60.0, color="grey", ls="--", lw=0.8, label="end of warm-up")
    ax1.set_xlabel("time since mission start [min]")
    ax1.set_ylabel("RSS [MB]")
    ax1.set_title(f"soak: {r['agents']} agents at {r['rate_hz']:g} Hz, {r['minutes']:g} min (thin: agents)")
    ax1.legend(loc="best", fontsize=8)
    m = r["misses"]
    lpm = m["late_per_minute"]
    ax2.bar(m["bin_start_min"], lpm, width=(m["bin_s"] or 60.0) / 60.0, align="edge", color="tab:red")
    if not any(lpm):  # zero-height bars draw nothing: say so
        ax2.set_ylim(0, 1)
        note = f"no late tick in any of the {len(lpm)} bins of {m['bin_s'] or 60.0:g} s"
        ax2.text(0.5, 0.5, note, transform=ax2.transAxes, ha="center", va="center", color="tab:red")
    ax2.set_xlabel("time since mission start [min]")
    ax2.set_ylabel("late ticks per minute (all agents)")
    fig.tight_layout()
    path = os.path.join(work, "rss_and_misses.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def fmt(v, spec=".2f"):
    return "-" if v is None else format(v, spec)


def print_summary(r):
    print(f"== soak: {r['agents']} agents, ring, {r['rate_hz']:g} Hz, {r['minutes']:g} min of flight "
          f"({r['steps']} steps), wall {r.get('wall_s', 0):.0f} s; load {' '.join(r['loadavg_before'])} -> "
          f"{' '.join(r.get('loadavg_after', []))} ==")
    print(f"RSS after a {r['warmup_s']:g} s warm-up (median of the first vs the last {r['window_s']:g} s):")
    print(f"  {'process':<12}{'MB start':>10}{'MB end':>10}{'MB max':>10}{'growth %':>10}{'MB/min':>10}")
    rows = sorted(r["rss"].items(), key=lambda kv: (not kv[0].startswith(("netem", "ground")), kv[0]))
    for role, g in rows:
        print(f"  {role:<12}{g['rss_mb_after_warmup']:>10.1f}{g['rss_mb_end']:>10.1f}{g['rss_mb_max']:>10.1f}"
              f"{fmt(g['growth_pct']):>10}{fmt(g['slope_mb_per_min'], '.3f'):>10}")
    m, a = r["misses"], r["agents_stats"]
    print(f"late ticks per minute (recording, {fmt(m['bin_s'], '.0f')} s bins): "
          f"{[round(v, 1) for v in m['late_per_minute']]}; slope {fmt(m['slope_per_min2'], '.3f')} "
          f"+- {fmt(m['slope_se'], '.3f')} per minute per minute")
    print(f"agents' own figures: {a['late_ticks']} late of {a['ticks']} ticks, DDS deadline misses "
          f"{a['dds_deadline_misses']}, loop jitter p99 worst {fmt(a['jitter_p99_us_worst'], '.0f')} us, "
          f"max {fmt(a['jitter_max_us'], '.0f')} us")
    s = r["samples_lost"]
    print(f"samples lost: recorder missing agent-steps {s['ground_missing_agent_steps']}, netem dropped over "
          f"t_m {s['netem_dropped_over_t_m']} of {s['netem_relayed']} relayed, agents' stale drops "
          f"{s['agent_stale_drops']}, writes refused agents {s['agent_writes_refused']} / netem "
          f"{s['netem_writes_refused']}")
    rec = r["recording"]
    per = rec.get("per_agent", {})
    counts = [v["steps_recorded"] for v in per.values()]
    print(f"recording: {r['recording_bytes'] / 2**20:.1f} MB; steps per agent min {min(counts, default=0)} "
          f"max {max(counts, default=0)} (expected {r['steps'] + 1}); lost agents {r['lost_agents']}")
    for g in rec.get("gaps_live", []):
        print(f"  live agent {g['agent']}: steps {g['first_step']}..{g['last_step']} recorded, missing at the start "
              f"{g['missing_head_steps']}, at the end {g['missing_tail_steps']}, gaps inside {g['gaps']}")
    for e in r["errors"]:
        print(f"ERROR: {e}")
    for t in r["targets"]:
        what = f" [{t['process']}]" if "process" in t else ""
        print(f"target {t['target']}{what}: {fmt(t['value'], '.3f')} -> {'met' if t['met'] else 'NOT met'}")
    if r.get("plot"):
        print(f"plot: {r['plot']}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.environ.get("SKEIN_BUILD_DIR", os.path.join(SOURCE, "build")),
                    help="build directory with skein-agent, skein-netem and skein-ground")
    ap.add_argument("--qos", default=os.path.join(SOURCE, "config", "qos.yaml"), help="DDS settings YAML")
    ap.add_argument("--agents", type=int, default=16)
    ap.add_argument("--minutes", type=float, default=30.0, help="minutes of flight")
    ap.add_argument("--rate-hz", type=float, default=10.0, help="control rate 1/sigma")
    ap.add_argument("--domain", type=int, default=140, help="DDS domain")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--sample-s", type=float, default=5.0, help="RSS sampling period")
    ap.add_argument("--warmup-s", type=float, default=None,
                    help="warm-up after the mission start, excluded from the RSS growth (default: 60 s, or "
                         "a quarter of the flight if shorter)")
    ap.add_argument("--window-s", type=float, default=None,
                    help="the start and end windows whose median RSS are compared (default: 60 s, or a "
                         "sixth of the flight if shorter)")
    ap.add_argument("--max-rss-growth-pct", type=float, default=1.0, help="target (default %(default)s)")
    ap.add_argument("--max-miss-slope", type=float, default=1.0,
                    help="tolerated drift of late ticks per minute, per minute (default %(default)s)")
    ap.add_argument("--allow-late-start-s", type=float, default=0.0,
                    help="tolerate this many seconds of an agent's first states missing from the recording "
                         "(default %(default)s: every step from 0)")
    ap.add_argument("--no-check", action="store_true", help="report the targets, exit 0 if the flight ran")
    ap.add_argument("--plot", action="store_true", help="write rss_and_misses.png to the work dir")
    ap.add_argument("--json", help="write the results as JSON to this file")
    ap.add_argument("--work", help="directory for the scenario, logs, recording (default: a new temp dir)")
    args = ap.parse_args()
    args.build, args.qos = os.path.abspath(args.build), os.path.abspath(args.qos)
    flight_s = args.minutes * 60.0
    if args.warmup_s is None:
        args.warmup_s = min(60.0, flight_s / 4)
    if args.window_s is None:
        args.window_s = min(60.0, flight_s / 6)
    for s in STOP_SIGNALS:
        signal.signal(s, on_signal)
    try:
        r = run(args)
    except Interrupted as e:
        log(f"interrupted ({e}); every child has been stopped")
        return 128 + e.signo
    print_summary(r)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(r, f, indent=1)
    if r["errors"]:
        return 1
    return 0 if args.no_check or all(t["met"] for t in r["targets"]) else 1


if __name__ == "__main__":
    sys.exit(main())
