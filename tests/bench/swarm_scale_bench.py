#!/usr/bin/python3
"""swarm_scale_bench: how a realtime swarm scales on this machine.

For each configuration (default: N = 16 and 64 agents on a ring, at 10 Hz and 50 Hz) it writes a
scenario (sigma = 0.1 s or 0.02 s, t_m = 2 sigma, Bernoulli p = 0.9, uniform internal and channel
delays, ~20 s of flight, `topology: {kind: ring}`), checks that the gains are Jury-stable for the
ring, runs netem + N agents + skein-ground in realtime mode with the skein_launch package
(ground_station/skein_launch), samples every process's /proc/<pid>/stat (utime + stime) and
/proc/<pid>/status (VmRSS, VmHWM) every 0.5 s, and afterwards reads every agent's stats JSON (loop
jitter, late ticks, stale drops, accepted samples) and netem's (samples relayed).

Targets reported against: 64 agents at 50 Hz and 128 agents at 10 Hz (and 64 at 10 Hz) with < 0.1 %
deadline misses (late ticks: an agent woke more than one period after its tick was due) and >= 99 % of
the expected neighbour samples delivered (2 N p per step on a ring: relayed samples the agents accepted,
or with --relay realization the neighbour states the link draws released; a sample older than tau_m
steps on arrival is refused, not delivered); loop jitter p99 < 1 ms at 50 Hz with 16 agents.

--relay realization (the default here) runs netem and the agents with --relay realization: netem
publishes each step's link draws and the agents apply them; --relay samples is the relay of one DDS
sample per link and step.

--discovery server starts a Fast DDS discovery server (fast-discovery-server, package fastdds-tools)
on 127.0.0.1 for each configuration and runs every process as its client, with SHM for the data and
UDPv4 only to reach the server (transport: both). With simple discovery every participant discovers,
matches and keeps alive (SPDP, SEDP heartbeats and ACKNACKs) all N + 1 others; through the server
each learns only the participants it shares a topic with (its ring neighbours, netem and the ground
station), so discovery and its upkeep are O(N) instead of O(N^2). Security must then be off
(README, "Deploying": the server cannot authenticate yet).

CPU per tick: the agents' mean CPU seconds per control tick (utime + stime over the flight from
/proc, divided by the ticks), less sensitive to other load on the host than the misses are.

Run with /usr/bin/python3 (python3-yaml, python3-psutil). Every child is stopped on exit, and on
SIGINT, SIGTERM and SIGHUP.
"""
import argparse
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(SOURCE, "ground_station"))

from skein_launch import Interrupted, SwarmOptions, commands, pki, recording, run_swarm, tools  # noqa: E402
from skein_launch.supervisor import STOP_SIGNALS, signal_name  # noqa: E402

CLK_TCK = os.sysconf("SC_CLK_TCK")
SAMPLE_PERIOD_S = 0.5
DEFAULT_CONFIGS = "16x10,16x50,64x10,64x50,128x10"
MISS_TARGET_PCT = 0.1        # 64 agents at 50 Hz and 128 at 10 Hz (and 64 at 10 Hz)
DELIVERED_TARGET_PCT = 99.0  # of the expected neighbour samples, at those sizes
JITTER_P99_TARGET_US = 1000  # 16 agents at 50 Hz
TAIL_S = 8.0                 # after the flight: agents linger, netem drains, stats are written
ANALYZE_TIMEOUT_S = 60.0
STOP_GRACE_S = 5.0           # SIGTERM -> SIGKILL
RELAY_MIN_FRACTION = 0.9     # of 2 N p rate samples/s, else the relay counts as broken
LAUNCHER = "launcher"        # this script, which supervises the swarm
DISCOVERY_SERVER = "fast-discovery-server"
SERVER_ADDRESS = "127.0.0.1"
SERVER_START_S = 1.0         # for the server to bind its port before the first client starts


def on_signal(signum, frame):
    raise Interrupted(signum)


def log(msg):
    print(f"swarm_scale_bench: {msg}", file=sys.stderr, flush=True)


# ---- scenario ------------------------------------------------------------------------------------

def write_scenario(path, n, rate_hz, flight_s, k1, k2, seed):
    sigma = 1.0 / rate_hz
    steps = int(round(flight_s * rate_hz))
    scenario = {
        "name": f"scale_ring{n}_{rate_hz:g}hz",
        "num_agents": n,
        "sigma": sigma,
        "gains": {"k1": k1, "k2": k2},
        "topology": {"kind": "ring"},
        "link_model": {"kind": "bernoulli", "p": 0.9},
        "delays": {"t_m": 2 * sigma, "internal": {"default": {"kind": "uniform"}},
                   "channel": {"default": {"kind": "uniform"}}},
        "formation": {"kind": "circle_consistent", "radius": 2.0, "period_steps": max(2, int(round(10 * rate_hz)))},
        "initial": {"kind": "random", "position_range": 2.0, "velocity_range": 0.0},
        "seed": seed,
        "steps": steps,
    }
    with open(path, "w", encoding="utf-8") as f:
        f.write("# written by tests/bench/swarm_scale_bench.py\n")
        yaml.safe_dump(scenario, f, sort_keys=False, default_flow_style=None)
    return steps


def check_gains(build, scenario):
    """Jury stability of the ring with skein-analyze (delay-free part only), else a skein-sim run
    that must converge. Returns (ok, how)."""
    analyze = os.path.join(build, commands.BINARIES["analyze"])
    if os.path.exists(analyze):
        try:
            p = subprocess.run([analyze, "--config", scenario, "--json", "--skip-monte-carlo",
                                "--tau-cap", "0", "--mean-square-cap", "0"],
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                               timeout=ANALYZE_TIMEOUT_S)
            d = json.loads(p.stdout)
            return bool(d["jury_stable"]), (f"skein-analyze: jury_stable {d['jury_stable']}, "
                                            f"mode radius {d['mode_spectral_radius_max']:.4f}")
        except (subprocess.TimeoutExpired, ValueError, KeyError) as e:
            log(f"skein-analyze failed ({e!r}); falling back to skein-sim")
    sim = os.path.join(build, commands.BINARIES["sim"])
    if not os.path.exists(sim):
        return True, "not checked (no skein-analyze or skein-sim)"
    p = subprocess.run([sim, "--config", scenario, "--json", "--quiet"], stdout=subprocess.PIPE,
                       stderr=subprocess.DEVNULL, text=True, timeout=ANALYZE_TIMEOUT_S)
    d = json.loads(p.stdout)
    ok = not d["diverged"] and d["final_rms_error_m"] < d["max_error_m"]
    return ok, f"skein-sim: diverged {d['diverged']}, final RMS error {d['final_rms_error_m']:.3f} m"


# ---- /proc sampling ------------------------------------------------------------------------------

def read_proc(pid):
    """(utime + stime ticks, VmRSS kB, VmHWM kB), or None if the process is gone."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as f:
            stat = f.read()
        with open(f"/proc/{pid}/status", encoding="ascii") as f:
            status = f.read()
    except OSError:
        return None
    fields = stat[stat.rindex(")") + 2:].split()  # after "pid (comm) "
    if fields[0] == "Z":
        return None
    ticks = int(fields[11]) + int(fields[12])     # utime, stime (fields 14, 15)
    rss = re.search(r"^VmRSS:\s+(\d+)", status, re.M)
    hwm = re.search(r"^VmHWM:\s+(\d+)", status, re.M)
    return ticks, int(rss.group(1)) if rss else 0, int(hwm.group(1)) if hwm else 0


def machine_ticks():
    """(busy, total) jiffies of all CPUs from /proc/stat."""
    with open("/proc/stat", encoding="ascii") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    idle = v[3] + (v[4] if len(v) > 4 else 0)
    return sum(v) - idle, sum(v)


class Sampler:
    def __init__(self):
        self.samples = []  # (realtime ns, machine (busy, total), {role: (ticks, rss kB, hwm kB)})

    def sample(self, pids):
        now = time.time_ns()
        row = {}
        for pid, role in pids.items():
            if role is None:
                continue
            v = read_proc(pid)
            if v is not None:
                row[role] = v
        self.samples.append((now, machine_ticks(), row))

    def window(self, t0, t1):
        return [s for s in self.samples if t0 <= s[0] <= t1]

    def process_stats(self, role, t0, t1):
        """CPU % (mean over the window, max over 0.5 s intervals), RSS MB (mean, peak VmHWM)."""
        pts = [(t, row[role]) for t, _, row in self.window(t0, t1) if role in row]
        hwm = max((row[role][2] for _, _, row in self.samples if role in row), default=0)
        if len(pts) < 2:
            return None
        cpu = [(b[1][0] - a[1][0]) / CLK_TCK / ((b[0] - a[0]) * 1e-9) * 100 for a, b in zip(pts, pts[1:])]
        mean = (pts[-1][1][0] - pts[0][1][0]) / CLK_TCK / ((pts[-1][0] - pts[0][0]) * 1e-9) * 100
        rss = [p[1][1] / 1024 for p in pts]
        return {"cpu_pct_mean": mean, "cpu_pct_max": max(cpu), "rss_mb_mean": sum(rss) / len(rss),
                "rss_mb_max": hwm / 1024}

    def machine_busy_pct(self, t0, t1):
        w = self.window(t0, t1)
        if len(w) < 2:
            return None
        (b0, a0), (b1, a1) = w[0][1], w[-1][1]
        return 100.0 * (b1 - b0) / max(1, a1 - a0) * os.cpu_count()


# ---- discovery server ----------------------------------------------------------------------------

def free_udp_port():
    """A UDP port nothing is bound to now (the server binds it a moment later)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind((SERVER_ADDRESS, 0))
        return sock.getsockname()[1]


def server_qos(qos_path, port, out_path):
    """A copy of the QoS file whose processes are clients of the server at SERVER_ADDRESS:port."""
    if pki.security_of(qos_path)[0]:
        sys.exit("swarm_scale_bench: --discovery server needs --security off (the server cannot "
                 "authenticate yet; README, 'Deploying')")
    with open(qos_path, encoding="utf-8") as f:
        qos = yaml.safe_load(f) or {}
    qos["discovery"] = {"mode": "server", "server": SERVER_ADDRESS, "port": port, "server_id": 0}
    if qos.get("transport", "shm") == "shm":
        qos["transport"] = "both"  # SHM for the data, UDPv4 to reach the server
    with open(out_path, "w", encoding="utf-8") as f:
        yaml.safe_dump(qos, f, sort_keys=False)
    return out_path


class DiscoveryServer:
    """fast-discovery-server -i 0 on SERVER_ADDRESS for one configuration; stopped on exit."""

    def __init__(self, out):
        self.port = free_udp_port()
        self.log_path = os.path.join(out, "discovery_server.log")
        self.proc = None

    def __enter__(self):
        exe = shutil.which(DISCOVERY_SERVER)
        if exe is None:
            raise RuntimeError(f"{DISCOVERY_SERVER} not found (Debian package fastdds-tools)")
        with open(self.log_path, "w", encoding="utf-8") as logf:
            self.proc = subprocess.Popen([exe, "-i", "0", "-l", SERVER_ADDRESS, "-p", str(self.port)],
                                         stdout=logf, stderr=subprocess.STDOUT, start_new_session=True)
        time.sleep(SERVER_START_S)
        if self.proc.poll() is not None:
            raise RuntimeError(f"{DISCOVERY_SERVER} exited ({self.proc.returncode}); see {self.log_path}")
        return self

    def __exit__(self, *exc):
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=STOP_GRACE_S)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        return False


# ---- one configuration ---------------------------------------------------------------------------

def run_config(args, n, rate_hz, index, work):
    name = f"N{n}@{rate_hz:g}Hz"
    out = os.path.join(work, f"ring{n}_{rate_hz:g}hz")
    os.makedirs(out, exist_ok=True)
    scenario = os.path.join(out, "scenario.yaml")
    sigma = 1.0 / rate_hz
    steps = write_scenario(scenario, n, rate_hz, args.flight_s, args.k1, args.k2, seed=1000 + index)
    result = {"name": name, "num_agents": n, "rate_hz": rate_hz, "sigma_s": sigma, "t_m_s": 2 * sigma,
              "p": 0.9, "steps": steps, "flight_s": steps * sigma, "scenario": scenario, "errors": []}
    ok, how = check_gains(args.build, scenario)
    result["gain_check"] = how
    log(f"{name}: gains k1 = {args.k1}, k2 = {args.k2}: {how}")
    if not ok:
        result["errors"].append("gains not stable for this ring: " + how)
        return result

    result["loop_rt_priority"] = args.rt_priority
    result["spread_ticks"] = args.spread_ticks
    result["relay"] = args.relay
    result["security"] = args.security
    result["discovery"] = args.discovery
    if args.discovery == "server":
        try:
            with DiscoveryServer(out) as server:
                qos = server_qos(args.qos, server.port, os.path.join(out, "qos_server.yaml"))
                log(f"{name}: discovery server on {SERVER_ADDRESS}:{server.port}")
                return fly(args, result, n, rate_hz, index, out, scenario, steps, sigma, qos)
        except RuntimeError as e:
            result["errors"].append(str(e))
            return result
    return fly(args, result, n, rate_hz, index, out, scenario, steps, sigma, args.qos)


def fly(args, result, n, rate_hz, index, out, scenario, steps, sigma, qos):
    """Runs the swarm of one configuration with the DDS settings `qos` and fills in `result`."""
    with open("/proc/loadavg", encoding="ascii") as f:
        result["loadavg_before"] = f.read().split()[:3]
    budget_s = args.startup_s + steps * sigma + TAIL_S
    options = SwarmOptions(config=scenario, build=args.build, qos=qos, mode="realtime",
                           domain=args.domain + index, out=out, timeout_s=budget_s, spread_ticks=args.spread_ticks,
                           rt_priority=args.rt_priority, grace_s=STOP_GRACE_S, relay=args.relay,
                           # The whole start-up budget for discovery, for every process.
                           match_timeout_s=args.startup_s, startup_timeout_s=args.startup_s)
    sampler = Sampler()
    next_sample = [time.monotonic()]

    def sample(run):
        if time.monotonic() >= next_sample[0]:
            sampler.sample({**{pid: role for role, pid in run.pids().items()}, os.getpid(): LAUNCHER})
            next_sample[0] += SAMPLE_PERIOD_S

    t_begin = time.monotonic()
    swarm = run_swarm(options, on_poll=sample, log=log)
    result["wall_s"] = time.monotonic() - t_begin
    result["errors"] += swarm_errors(swarm, budget_s)
    start_ns = recording.mission_start_ns(swarm.layout.db)
    if swarm.summary:
        result["ground_summary"] = swarm.summary
    result["mission_start_time_ns"] = start_ns
    with open("/proc/loadavg", encoding="ascii") as f:
        result["loadavg_after"] = f.read().split()[:3]
    summarize(result, sampler, swarm, start_ns, steps * sigma)
    if swarm.interrupted_by is not None:
        result["interrupted_by"] = swarm.interrupted_by
    return result


def swarm_errors(swarm, budget_s):
    """What went wrong with the processes themselves, from the launcher's result."""
    errors = []
    if swarm.interrupted_by is not None:
        errors.append(f"interrupted by {signal_name(swarm.interrupted_by)}")
    elif swarm.timed_out:
        errors.append(f"not finished within {budget_s:.0f} s; stopped")
    elif not swarm.ground_ok:
        status = swarm.ground.status() if swarm.ground else "did not run"
        errors.append(f"the ground station failed ({status}; see {swarm.layout.log('ground')})")
    if swarm.failures:
        errors.append("died: " + ", ".join(f"{e.name} ({e.status()})" for e in swarm.failures[:10]))
    if swarm.sigkilled:
        # A process killed inside Fast DDS may leave an SHM port lock held (see README).
        errors.append(f"needed SIGKILL: {', '.join(swarm.sigkilled[:10])}")
    return errors


def summarize(result, sampler, swarm, start_ns, flight_s):
    n = result["num_agents"]
    # Agents' own statistics.
    stats = [swarm.agent_stats[i] for i in range(1, n + 1)]
    missing = [i + 1 for i, s in enumerate(stats) if s is None]
    stats = [s for s in stats if s is not None]
    if missing:
        result["errors"].append(f"{len(missing)} agents wrote no stats: {missing[:10]}")
    if stats:
        ticks = sum(s["ticks"] for s in stats)
        late = sum(s["late_ticks"] for s in stats)
        p50s = sorted(s["jitter_p50_us"] for s in stats)
        p99s = sorted(s["jitter_p99_us"] for s in stats)
        result["agents"] = {
            "reported": len(stats), "ticks": ticks, "late_ticks": late,
            "deadline_miss_pct": 100.0 * late / ticks if ticks else None,
            "jitter_p50_us_median": p50s[len(p50s) // 2],
            "jitter_p99_us_median": p99s[len(p99s) // 2],
            "jitter_p99_us_worst": p99s[-1],
            "jitter_max_us": max(s["jitter_max_us"] for s in stats),
            "stale_drops": sum(s["stale_drops"] for s in stats),
            "stale_drops_per_agent_max": max(s["stale_drops"] for s in stats),
            "rejected": sum(s["rejected"] for s in stats),
        }
    # Did the relay work? Every agent counts the neighbour samples delivered to it.
    accepted = [s.get("delivered", s["verdicts"]["accepted"]) for s in stats]
    if accepted:
        deaf = sum(1 for a in accepted if a == 0)
        result["agents"]["accepted_samples"] = sum(accepted)
        result["agents"]["agents_without_samples"] = deaf
        if deaf:
            result["errors"].append(f"{deaf} of {len(accepted)} agents accepted no neighbour sample at all")
    expected = 2 * n * result["p"] * result["rate_hz"]  # ring: 2 directed channels per agent
    if accepted:
        result["agents"]["delivered_pct"] = 100.0 * sum(accepted) / (expected * flight_s)
        result["agents"]["stale_on_arrival"] = sum(s.get("stale_on_arrival", 0) for s in stats)
    netem = swarm.netem_stats
    if netem:
        result["netem"] = dict(netem)
        result["netem"]["samples_per_s_flight"] = netem["relayed"] / flight_s
        result["netem"]["samples_per_s_expected"] = expected
        if result["relay"] == "samples" and netem["relayed"] / flight_s < RELAY_MIN_FRACTION * expected:
            result["errors"].append(f"netem relayed {netem['relayed'] / flight_s:.0f} samples/s, expected "
                                    f"~{expected:.0f} (2 N p rate)")
    else:
        result["errors"].append("netem wrote no stats (see logs/netem.log)")
    # Resources over the flight window (or the whole run if the start time is unknown).
    if start_ns is None:
        result["errors"].append("mission start time unknown; resources over the whole run")
        t0, t1 = 0, 1 << 62
    else:
        t0, t1 = start_ns, start_ns + int(flight_s * 1e9)
    per = {}
    roles = set()
    for _, _, row in sampler.samples:
        roles.update(row)
    for role in sorted(roles):
        s = sampler.process_stats(role, t0, t1)
        if s is not None:
            per[role] = s
    agents = [v for k, v in per.items() if k.startswith("agent_")]
    res = {}
    if agents:
        res["agent"] = {
            "count": len(agents),
            "cpu_pct_mean": sum(a["cpu_pct_mean"] for a in agents) / len(agents),
            "cpu_pct_max": max(a["cpu_pct_max"] for a in agents),
            "rss_mb_mean": sum(a["rss_mb_mean"] for a in agents) / len(agents),
            "rss_mb_max": max(a["rss_mb_max"] for a in agents),
        }
        # CPU seconds per control tick: the mean agent's CPU over the flight, per tick it made.
        res["agent"]["cpu_ms_per_tick"] = (res["agent"]["cpu_pct_mean"] / 100.0) / result["rate_hz"] * 1e3
    for role in ("netem", "ground", LAUNCHER):
        if role in per:
            res[role] = per[role]
    total = sum(v["cpu_pct_mean"] for v in per.values())
    res["swarm_cpu_pct_total"] = total
    res["machine_busy_pct"] = sampler.machine_busy_pct(t0, t1)
    res["cpu_pct_available"] = 100.0 * os.cpu_count()
    result["resources"] = res
    result["samples_taken"] = len(sampler.samples)


# ---- report --------------------------------------------------------------------------------------

def fmt(v, spec=".1f"):
    return "-" if v is None else format(v, spec)


def print_config(r):
    print(f"\n== {r['name']}: ring of {r['num_agents']}, sigma {r['sigma_s']:g} s, t_m {r['t_m_s']:g} s, "
          f"p {r['p']}, {r['steps']} steps ({r['flight_s']:.0f} s)"
          f"{', loop threads SCHED_FIFO ' + str(r['loop_rt_priority']) if r.get('loop_rt_priority') else ''}"
          f"{', ticks spread' if r.get('spread_ticks') else ''}, "
          f"wall {r.get('wall_s', 0):.0f} s ==")
    print(f"gains: {r.get('gain_check', '-')}; load average before/after: "
          f"{' '.join(r.get('loadavg_before', []))} / {' '.join(r.get('loadavg_after', []))}")
    a = r.get("agents")
    if a and a.get("ticks"):  # no ticks (e.g. the mission never started): nothing to print
        print(f"deadline misses: {a['late_ticks']} of {a['ticks']} ticks = {a['deadline_miss_pct']:.3f} %"
              f"   (agents reporting {a['reported']}/{r['num_agents']})")
        print(f"loop jitter [us]: p50 {a['jitter_p50_us_median']:.0f} (median agent), "
              f"p99 {a['jitter_p99_us_median']:.0f} (median agent) / {a['jitter_p99_us_worst']:.0f} (worst agent), "
              f"max {a['jitter_max_us']:.0f}")
        print(f"stale drops (age > t_m): {a['stale_drops']} (worst agent {a['stale_drops_per_agent_max']}); "
              f"rejected samples: {a['rejected']}; accepted: {a.get('accepted_samples', '-')} "
              f"({a.get('agents_without_samples', '-')} agents accepted none)")
    res = r.get("resources", {})
    print(f"{'process':<14}{'CPU % mean':>12}{'CPU % max':>12}{'RSS MB mean':>13}{'RSS MB max':>12}")
    if "agent" in res:
        g = res["agent"]
        print(f"{'agent (x' + str(g['count']) + ')':<14}{g['cpu_pct_mean']:>12.1f}{g['cpu_pct_max']:>12.1f}"
              f"{g['rss_mb_mean']:>13.1f}{g['rss_mb_max']:>12.1f}"
              f"   ({g['cpu_ms_per_tick']:.3f} ms CPU per tick)")
    for role in ("netem", "ground", LAUNCHER):
        if role in res:
            g = res[role]
            print(f"{role:<14}{g['cpu_pct_mean']:>12.1f}{g['cpu_pct_max']:>12.1f}{g['rss_mb_mean']:>13.1f}"
                  f"{g['rss_mb_max']:>12.1f}")
    if res:
        print(f"swarm CPU total {fmt(res.get('swarm_cpu_pct_total'))} % of {res['cpu_pct_available']:.0f} %; "
              f"machine busy {fmt(res.get('machine_busy_pct'))} % (the rest is other work on the host)")
    nm = r.get("netem")
    if a and a.get("delivered_pct") is not None:
        print(f"delivered: {a['delivered_pct']:.2f} % of the expected 2 N p samples per step "
              f"({a.get('stale_on_arrival', 0)} refused as stale on arrival)")
    if nm and r.get("relay") == "realization":
        print(f"netem: --relay realization, {nm.get('link_statuses', 0)} link statuses published "
              f"(one per step), {nm['relayed']} samples relayed")
    elif nm:
        print(f"netem: {nm['samples_per_s_flight']:.0f} samples/s over the flight (expected "
              f"~{nm['samples_per_s_expected']:.0f}; {nm['relayed']} relayed; "
              f"netem's own figure {nm['samples_per_s']:.0f}/s), dropped over t_m {nm['dropped_over_t_m']}, "
              f"hold lateness p50 {nm['hold_lateness_p50_us']:.0f} us, p99 {nm['hold_lateness_p99_us']:.0f} us")
    for e in r["errors"]:
        print(f"ERROR: {e}")


def targets(results):
    out = []
    for r in results:
        a = r.get("agents") or {}
        size = (r["num_agents"], r["rate_hz"])
        if size in ((64, 10), (64, 50), (128, 10)):
            v = a.get("deadline_miss_pct")
            out.append({"target": f"{size[0]} agents at {size[1]:g} Hz: deadline misses < {MISS_TARGET_PCT} %",
                        "config": r["name"], "value": v,
                        "met": v is not None and v < MISS_TARGET_PCT and not r["errors"]})
        if size in ((64, 50), (128, 10)):
            v = a.get("delivered_pct")
            out.append({"target": f"{size[0]} agents at {size[1]:g} Hz: >= {DELIVERED_TARGET_PCT:g} % of the "
                        "samples delivered", "config": r["name"], "value": v,
                        "met": v is not None and v >= DELIVERED_TARGET_PCT and not r["errors"]})
        if size == (16, 50):
            v = a.get("jitter_p99_us_worst")
            out.append({"target": "16 agents at 50 Hz: loop jitter p99 < 1 ms (worst agent)", "config": r["name"],
                        "value": v, "met": v is not None and v < JITTER_P99_TARGET_US and not r["errors"]})
    return out


def print_summary(results, tgts):
    print("\n== summary ==")
    print(f"{'config':<12}{'relay':<13}{'disc.':<7}{'miss %':>8}{'deliv %':>9}{'jit p50':>9}{'jit p99':>9}"
          f"{'CPU% agent':>11}{'ms/tick':>8}{'netem':>7}{'ground':>7}{'RSS MB agent':>13}{'netem':>7}{'ground':>7}"
          f"{'load 1m':>9}")
    for r in results:
        a, res = r.get("agents") or {}, r.get("resources", {})
        ag, ne, gr = res.get("agent", {}), res.get("netem", {}), res.get("ground", {})
        print(f"{r['name']:<12}{r.get('relay', '-'):<13}{r.get('discovery', '-'):<7}"
              f"{fmt(a.get('deadline_miss_pct'), '.3f'):>8}"
              f"{fmt(a.get('delivered_pct'), '.2f'):>9}"
              f"{fmt(a.get('jitter_p50_us_median'), '.0f'):>9}{fmt(a.get('jitter_p99_us_worst'), '.0f'):>9}"
              f"{fmt(ag.get('cpu_pct_mean')):>11}{fmt(ag.get('cpu_ms_per_tick'), '.3f'):>8}"
              f"{fmt(ne.get('cpu_pct_mean')):>7}{fmt(gr.get('cpu_pct_mean')):>7}"
              f"{fmt(ag.get('rss_mb_max')):>13}{fmt(ne.get('rss_mb_max')):>7}{fmt(gr.get('rss_mb_max')):>7}"
              f"{' '.join(r.get('loadavg_before', ['-'])[:1]):>9}")
    print("(miss % = ticks woken > 1 period late; deliv % = neighbour samples delivered of 2 N p per step; "
          "jitter in us: p50 of the median agent, p99 of the worst agent; CPU % mean per process over the "
          "flight (agent: mean of the agents); ms/tick = an agent's CPU ms per control tick; RSS MB = peak "
          "VmHWM (agent: the largest); load 1m before the run)")
    for t in tgts:
        print(f"target {t['target']}: {t['config']} = {fmt(t['value'], '.3f')} -> {'met' if t['met'] else 'NOT met'}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.environ.get("SKEIN_BUILD_DIR", os.path.join(SOURCE, "build")),
                    help="build directory with skein-agent, skein-netem and skein-ground (and skein-analyze)")
    ap.add_argument("--qos", default=os.path.join(SOURCE, "config", "qos.yaml"), help="DDS settings YAML")
    ap.add_argument("--configs", default=DEFAULT_CONFIGS, help="comma-separated NxRATE_HZ (default %(default)s)")
    ap.add_argument("--flight-s", type=float, default=20.0, help="seconds of flight per configuration")
    ap.add_argument("--startup-s", type=float, default=25.0,
                    help="seconds allowed from the first process to the mission start (each process's "
                         "start-up timeout: --mission-timeout, --startup-timeout, --match-timeout)")
    ap.add_argument("--domain", type=int, default=95,
                    help="DDS domain of the first configuration (+1 each; the DDS tests use 71-94)")
    ap.add_argument("--k1", type=float, default=1.0, help="gain on the position error [1/s^2]")
    ap.add_argument("--k2", type=float, default=1.5, help="gain on the velocity error [1/s]")
    ap.add_argument("--spread-ticks", action="store_true",
                    help="stagger the agents' ticks over half a period (skein-agent --tick-phase spread)")
    ap.add_argument("--rt-priority", type=int, default=0,
                    help="SCHED_FIFO priority for the agents' and netem's loop threads only (--rt-priority)")
    ap.add_argument("--relay", choices=("realization", "samples"), default="realization",
                    help="netem's realtime relay (skein-netem/skein-agent --relay; default %(default)s)")
    ap.add_argument("--security", choices=("qos", "off"), default="qos",
                    help="'off' runs with a copy of --qos whose DDS Security is off (Fast DDS 2.9's "
                         "handshakes between ~66 participants do not all finish on a loaded 2-core "
                         "host); 'qos' as the file says (default)")
    ap.add_argument("--discovery", choices=("simple", "server"), default="simple",
                    help="'server': a Fast DDS discovery server on 127.0.0.1 per configuration, every "
                         "process its client (needs --security off); 'simple': as the QoS file says "
                         "(default)")
    ap.add_argument("--json", help="write all results as JSON to this file")
    ap.add_argument("--work", help="directory for scenarios, logs and stats (default: a new temp dir)")
    args = ap.parse_args()
    args.build = os.path.abspath(args.build)
    args.qos = os.path.abspath(args.qos)
    for role in ("agent", "netem", "ground"):
        try:
            commands.binary(args.build, role)
        except commands.LaunchError as e:
            sys.exit(f"swarm_scale_bench: {e} (--build)")
    configs = []
    for c in args.configs.split(","):
        m = re.fullmatch(r"\s*(\d+)x(\d+(?:\.\d+)?)\s*", c)
        if not m:
            sys.exit(f"swarm_scale_bench: bad --configs entry '{c}' (want NxRATE_HZ, e.g. 64x10)")
        configs.append((int(m.group(1)), float(m.group(2))))
    work = os.path.abspath(args.work) if args.work else tempfile.mkdtemp(prefix="skein_scale_")
    os.makedirs(work, exist_ok=True)
    log(f"work dir {work}")
    if args.security == "off":
        with open(args.qos, encoding="utf-8") as f:
            text = f.read()
        if "  enabled: true " not in text:
            sys.exit(f"swarm_scale_bench: {args.qos}: no 'security: enabled: true' to turn off")
        args.qos = os.path.join(work, "qos_insecure.yaml")
        with open(args.qos, "w", encoding="utf-8") as f:
            f.write(text.replace("  enabled: true ", "  enabled: false", 1))

    for s in STOP_SIGNALS:
        signal.signal(s, on_signal)
    results = []
    try:
        for k, (n, rate) in enumerate(configs):
            log(f"configuration {k + 1}/{len(configs)}: {n} agents at {rate:g} Hz")
            r = run_config(args, n, rate, k, work)
            results.append(r)
            print_config(r)
            sys.stdout.flush()
            if r.get("interrupted_by"):
                raise Interrupted(r["interrupted_by"])
    except Interrupted as e:
        log(f"interrupted ({e}); every child has been stopped; partial results below")
    tgts = targets(results)
    print_summary(results, tgts)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump({"bench": "swarm_scale_bench", "cpus": os.cpu_count(), "work": work,
                       "configs": results, "targets": tgts}, f, indent=2)
    tools.clean_shm()
    return 0 if results and all(not r["errors"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
