#!/usr/bin/env python3
"""Flies skein-cfsim with Bitcraze's own Python library (cflib), run from its source tree.

    /usr/bin/python3 tests/cfsim/cflib_check.py --cflib DIR [--cfsim BUILD/skein-cfsim | --uri URI]

DIR is a crazyflie-lib-python checkout (or $SKEIN_CFLIB_DIR). With --cfsim the script starts the
simulator itself on a free UDP port and stops it with SIGINT at the end; with --uri it talks to one
that is already running (default udp://127.0.0.1:19850). Without a cflib directory it exits 77
(ctest: skipped).

Steps, each checked against the simulated pose that cflib logs:
  1. connect (SyncCrazyflie: link service, protocol version, log TOC, memories, param TOC, values)
  2. a log block of stateEstimate.x/y/z and pm.vbat (SyncLogger)
  3. set params (stabilizer.estimator, commander.enHighLevel) and read them back; cflib's
     reset_estimator (kalman.resetEstimation + kalman.varP* logging)
  4. upload a poly4d trajectory through cf.mem (TrajectoryMemory.write_data_sync), define it,
     take off, fly it with high_level_commander, check where it ends
  5. stream send_position_setpoint, then send_full_state_setpoint with send_extpos, then
     send_notify_setpoint_stop and land with the high-level commander
Needs Debian's python3-numpy, python3-scipy, python3-usb and python3-yaml; cflib's libusb_package
(not in Debian) is only used for USB radios and is stubbed when missing.
"""
import argparse
import json
import math
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import types

SKIP = 77


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def import_cflib(cflib_dir):
    sys.path.insert(0, os.path.abspath(cflib_dir))
    try:
        import libusb_package  # noqa: F401
    except ImportError:
        stub = types.ModuleType('libusb_package')
        stub.get_libusb1_backend = lambda: None
        stub.find = lambda *a, **k: None if not k.get('find_all') else iter(())
        sys.modules['libusb_package'] = stub
    import cflib.crtp
    cflib.crtp.init_drivers()


class Pose:
    """The latest stateEstimate.x/y/z and pm.vbat from a log block cflib runs."""

    def __init__(self):
        self.lock = threading.Lock()
        self.values = {}
        self.samples = 0
        self.timestamps = []

    def callback(self, timestamp, data, logconf):
        with self.lock:
            self.values = dict(data)
            self.samples += 1
            self.timestamps.append(timestamp)

    def xyz(self):
        with self.lock:
            v = self.values
            return (v.get('stateEstimate.x', math.nan), v.get('stateEstimate.y', math.nan),
                    v.get('stateEstimate.z', math.nan))


class Checker:
    def __init__(self):
        self.failures = []

    def check(self, ok, what):
        print(('PASS ' if ok else 'FAIL ') + what, flush=True)
        if not ok:
            self.failures.append(what)

    def near(self, actual, expected, tol, what):
        ok = all(abs(a - e) <= tol for a, e in zip(actual, expected))
        self.check(ok, '%s: at (%.3f, %.3f, %.3f), want (%.3f, %.3f, %.3f) +- %.2f' %
                   ((what,) + tuple(actual) + tuple(expected) + (tol,)))


def smooth_piece(p0, p1, duration):
    """7th-order rest-to-rest piece from p0 to p1 (ascending coefficients), cflib's Poly4D."""
    from cflib.crazyflie.mem import Poly4D
    axes = []
    for a, b in zip(p0, p1):
        d = b - a
        T = duration
        # p(t) = a + d (35 s^4 - 84 s^5 + 70 s^6 - 20 s^7), s = t / T
        axes.append(Poly4D.Poly([a, 0, 0, 0, 35 * d / T ** 4, -84 * d / T ** 5, 70 * d / T ** 6,
                                 -20 * d / T ** 7]))
    return Poly4D(duration, axes[0], axes[1], axes[2], Poly4D.Poly([0.0] * 8))


def fly(uri, c):
    from cflib.crazyflie import Crazyflie
    from cflib.crazyflie.log import LogConfig
    from cflib.crazyflie.mem import MemoryElement
    from cflib.crazyflie.syncCrazyflie import SyncCrazyflie
    from cflib.crazyflie.syncLogger import SyncLogger
    from cflib.utils.reset_estimator import reset_estimator

    cf = Crazyflie(rw_cache=tempfile.mkdtemp(prefix='cflib-cache-'))
    t0 = time.time()
    with SyncCrazyflie(uri, cf=cf) as scf:
        c.check(True, 'connected to %s in %.2f s (fully connected: params %s)' %
                (uri, time.time() - t0, scf.is_params_updated()))
        c.check(cf.platform.get_protocol_version() == 12,
                'protocol version %d' % cf.platform.get_protocol_version())
        n_log = sum(len(g) for g in cf.log.toc.toc.values())
        n_param = sum(len(g) for g in cf.param.toc.toc.values())
        c.check(n_log > 10 and n_param > 5, 'log TOC %d variables, param TOC %d' % (n_log, n_param))
        mems = cf.mem.get_mems(MemoryElement.TYPE_TRAJ)
        c.check(len(mems) == 1 and mems[0].size == 4096,
                'trajectory memory: %s' % [(m.id, m.size) for m in mems])

        # 2. A log block through SyncLogger.
        conf = LogConfig(name='pose', period_in_ms=100)
        for name in ('stateEstimate.x', 'stateEstimate.y', 'stateEstimate.z', 'pm.vbat'):
            conf.add_variable(name, 'float')
        with SyncLogger(scf, conf) as logger:
            entries = []
            for entry in logger:
                entries.append(entry)
                if len(entries) == 3:
                    break
        ts = [e[0] for e in entries]
        c.check(len(entries) == 3 and all(abs((b - a) - 100) <= 10 for a, b in zip(ts, ts[1:])),
                'SyncLogger: 3 entries %s, timestamps %s ms' % ([e[1] for e in entries], ts))
        c.check(abs(entries[-1][1]['pm.vbat'] - 4.15) < 0.05 and
                entries[-1][1]['stateEstimate.z'] == 0.0, 'on the ground, pm.vbat %.3f V' %
                entries[-1][1]['pm.vbat'])

        # 3. Params.
        updated = threading.Event()
        cf.param.add_update_callback(group='stabilizer', name='estimator',
                                     cb=lambda name, value: updated.set())
        cf.param.set_value('stabilizer.estimator', '2')
        c.check(updated.wait(2.0) and cf.param.get_value('stabilizer.estimator') == '2',
                'param stabilizer.estimator set to 2, read back %s' %
                cf.param.get_value('stabilizer.estimator'))
        cf.param.set_value('commander.enHighLevel', '1')
        time.sleep(0.2)
        c.check(cf.param.get_value('commander.enHighLevel') == '1',
                'param commander.enHighLevel = %s' % cf.param.get_value('commander.enHighLevel'))
        t = time.time()
        reset_estimator(cf)
        c.check(True, "cflib reset_estimator returned in %.2f s" % (time.time() - t))

        # A pose log for the flight.
        pose = Pose()
        flight = LogConfig(name='flight', period_in_ms=50)
        for name in ('stateEstimate.x', 'stateEstimate.y', 'stateEstimate.z', 'pm.vbat'):
            flight.add_variable(name, 'float')
        cf.log.add_config(flight)
        flight.data_received_cb.add_callback(pose.callback)
        flight.start()

        # 4. Upload a trajectory through the memory subsystem and fly it.
        traj = mems[0]
        traj.trajectory = [smooth_piece((0, 0, 1), (1, 0.5, 1.2), 2.0),
                           smooth_piece((1, 0.5, 1.2), (0.5, -0.5, 1.0), 2.0)]
        ok = traj.write_data_sync()
        c.check(ok, 'trajectory memory write_data_sync (%d bytes)' % (132 * len(traj.trajectory)))
        hl = cf.high_level_commander
        hl.define_trajectory(1, 0, len(traj.trajectory))
        hl.takeoff(1.0, 2.0)
        time.sleep(3.0)
        c.near(pose.xyz(), (0, 0, 1.0), 0.05, 'after takeoff(1.0, 2.0)')
        hl.start_trajectory(1, 1.0, relative_position=False)
        time.sleep(2.0)
        c.near(pose.xyz(), (1, 0.5, 1.2), 0.1, 'trajectory half way (t = 2 s)')
        time.sleep(2.5)
        c.near(pose.xyz(), (0.5, -0.5, 1.0), 0.05, 'trajectory end')
        hl.go_to(0.0, 0.0, 1.0, 0.0, 2.0)
        time.sleep(2.5)
        c.near(pose.xyz(), (0, 0, 1.0), 0.05, 'after go_to(0, 0, 1)')

        # 5. Streamed position setpoints, then hand back and land.
        for _ in range(200):
            cf.commander.send_position_setpoint(0.5, 0.5, 0.8, 0.0)
            time.sleep(0.01)
        c.near(pose.xyz(), (0.5, 0.5, 0.8), 0.05, 'after 2 s of send_position_setpoint(0.5, 0.5, 0.8)')
        for _ in range(150):
            cf.commander.send_full_state_setpoint((0.5, 0.0, 0.8), (0, 0, 0), (0, 0, 0),
                                                  (0, 0, 0, 1), 0, 0, 0)
            cf.extpos.send_extpos(0.5, 0.0, 0.8)
            time.sleep(0.01)
        c.near(pose.xyz(), (0.5, 0.0, 0.8), 0.05, 'after 1.5 s of send_full_state_setpoint')
        cf.commander.send_notify_setpoint_stop()
        hl.land(0.0, 2.0)
        time.sleep(2.5)
        c.near(pose.xyz(), (0.5, 0.0, 0.0), 0.05, 'after land(0.0, 2.0)')
        hl.stop()
        flight.stop()
        c.check(pose.samples > 200, 'flight log: %d samples at 50 ms' % pose.samples)
    c.check(True, 'disconnected')


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--cflib', default=os.environ.get('SKEIN_CFLIB_DIR', ''),
                        help='crazyflie-lib-python source dir (default: $SKEIN_CFLIB_DIR)')
    parser.add_argument('--cfsim', help='skein-cfsim binary to start on a free port')
    parser.add_argument('--uri', default='udp://127.0.0.1:19850',
                        help='a running simulator (without --cfsim)')
    args = parser.parse_args()
    if not args.cflib or not os.path.isdir(os.path.join(args.cflib, 'cflib')):
        print('SKIP: no cflib source dir (--cflib DIR or SKEIN_CFLIB_DIR)')
        return SKIP
    import_cflib(args.cflib)

    proc = None
    stats_path = None
    uri = args.uri
    if args.cfsim:
        port = free_udp_port()
        stats_path = os.path.join(tempfile.mkdtemp(prefix='cfsim-'), 'stats.json')
        proc = subprocess.Popen([args.cfsim, '--base-port', str(port), '--stats-json', stats_path,
                                 '--log-level', 'warn'])
        uri = 'udp://127.0.0.1:%d' % port
        time.sleep(0.3)
    c = Checker()
    try:
        fly(uri, c)
    except Exception as e:  # a cflib timeout or exception is a failure, reported as such
        import traceback
        traceback.print_exc()
        c.check(False, 'cflib raised %s: %s' % (type(e).__name__, e))
    finally:
        if proc:
            proc.send_signal(signal.SIGINT)
            c.check(proc.wait(timeout=10) == 0, 'skein-cfsim stopped on SIGINT with exit code 0')
    if stats_path:
        with open(stats_path) as f:
            drone = json.load(f)['drones'][0]
        print('stats:', json.dumps(drone))
        c.check(drone['malformed'] == 0 and drone['unsupported'] == 0,
                'no malformed or unsupported packets from cflib')
        c.check(drone['external_positions'] >= 100,
                '%d external positions' % drone['external_positions'])
    print('%d failure(s)' % len(c.failures))
    return 1 if c.failures else 0


if __name__ == '__main__':
    sys.exit(main())
