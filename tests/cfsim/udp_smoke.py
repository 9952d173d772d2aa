#!/usr/bin/env python3
"""Starts the real skein-cfsim with two drones and talks raw CRTP over UDP to it, as cflib's
udpdriver does (a connected socket, one packet per datagram): link source, protocol version, a log
block, a high-level take-off, malformed datagrams; then SIGTERM and the stats JSON.

    udp_smoke.py BUILD/skein-cfsim
"""
import json
import os
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time


def hdr(port, channel):
    return (port << 4) | 0x0C | channel  # cflib crtpstack.py


def free_port_pair():
    for _ in range(50):
        a = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        a.bind(('127.0.0.1', 0))
        port = a.getsockname()[1]
        b = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            b.bind(('127.0.0.1', port + 1))
        except OSError:
            continue
        finally:
            a.close()
            b.close()
        return port
    raise RuntimeError('no two consecutive free UDP ports')


def main():
    binary = sys.argv[1]
    base = free_port_pair()
    stats = os.path.join(tempfile.mkdtemp(prefix='cfsim-smoke-'), 'stats.json')
    proc = subprocess.Popen([binary, '--count', '2', '--base-port', str(base),
                             '--initial-positions', '0,0,0;1,2,0', '--stats-json', stats])
    failures = []

    def check(ok, what):
        print(('PASS ' if ok else 'FAIL ') + what, flush=True)
        if not ok:
            failures.append(what)

    try:
        time.sleep(0.3)
        socks = []
        for i in range(2):
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.settimeout(1.0)
            s.connect(('127.0.0.1', base + i))
            socks.append(s)

        def ask(s, data, want_port=None):
            s.send(bytes(data))
            while True:
                reply = s.recv(64)
                if want_port is None or reply[0] >> 4 == want_port:
                    return reply

        # Link source (platformservice.py): reply b'Bitcraze Crazyflie' padded to 30 bytes.
        r = ask(socks[0], [hdr(15, 1), 0])
        check(r == bytes([hdr(15, 1)]) + b'Bitcraze Crazyflie'.ljust(30, b'\0'), 'link source')
        # Protocol version on drone 1: struct.pack('<Bi', 0, 12).
        r = ask(socks[1], [hdr(13, 1), 0])
        check(r == bytes([hdr(13, 1)]) + struct.pack('<Bi', 0, 12), 'protocol version 12')
        # Scan probe: a lone 0xFF gets an answer.
        check(len(ask(socks[0], [0xFF])) >= 1, 'null-packet probe answered')
        # Log TOC info: '<HI' after the command byte.
        r = ask(socks[1], [hdr(5, 0), 3])
        count, crc = struct.unpack('<HI', r[2:8])
        check(r[1] == 3 and count > 10, 'log TOC info: %d items, crc 0x%08X' % (count, crc))
        # Find stateEstimate.z by TOC item v2, then a 20 ms block of it on drone 1.
        xid = None
        for i in range(count):
            r = ask(socks[1], [hdr(5, 0), 2, i & 0xFF, i >> 8])
            group, name = r[5:].split(b'\0')[:2]
            if (group, name) == (b'stateEstimate', b'x'):
                xid = i
                break
        check(xid is not None, 'stateEstimate.x in the TOC')
        r = ask(socks[1], [hdr(5, 1), 6, 1, 0x77, xid & 0xFF, xid >> 8], want_port=5)
        check(r == bytes([hdr(5, 1), 6, 1, 0]), 'log block created')
        r = ask(socks[1], [hdr(5, 1), 3, 1, 2], want_port=5)
        check(r == bytes([hdr(5, 1), 3, 1, 0]), 'log block started, 20 ms')
        xs = []
        t_end = time.time() + 0.5
        while time.time() < t_end:
            r = socks[1].recv(64)
            if r[0] == hdr(5, 2):
                xs.append(struct.unpack('<f', r[5:9])[0])
        check(15 <= len(xs) <= 30 and all(abs(x - 1.0) < 1e-6 for x in xs),
              '%d log packets in 0.5 s, stateEstimate.x = %s (initial position 1)' %
              (len(xs), xs[:1]))
        # High-level take-off on drone 0: struct.pack('<BBff?f', 7, 0, 0.5, 0.0, False, 1.0).
        r = ask(socks[0], [hdr(8, 0)] + list(struct.pack('<BBff?f', 7, 0, 0.5, 0.0, False, 1.0)),
                want_port=8)
        check(r == bytes([hdr(8, 0), 7, 0, 0, 0]), 'takeoff accepted')
        # Malformed: empty, oversize, truncated take-off. No answer, and the drone keeps going.
        socks[0].send(b'')
        socks[0].send(bytes(40))
        socks[0].send(bytes([hdr(8, 0), 7, 0]))
        time.sleep(1.5)
        r = ask(socks[0], [hdr(15, 1), 0], want_port=15)
        check(r[1:19] == b'Bitcraze Crazyflie', 'still answering after malformed datagrams')
    finally:
        proc.send_signal(signal.SIGTERM)
        rc = proc.wait(timeout=10)
    check(rc == 0, 'exit code %d on SIGTERM' % rc)
    with open(stats) as f:
        drones = json.load(f)['drones']
    check(len(drones) == 2 and drones[1]['port'] == base + 1, 'stats for 2 drones')
    check(drones[0]['malformed'] == 3, 'drone 0 malformed = %d' % drones[0]['malformed'])
    check(drones[0]['hl_commands'] == 1, 'drone 0 hl_commands = %d' % drones[0]['hl_commands'])
    check(abs(drones[0]['final_pose']['z_m'] - 0.5) < 0.05,
          'drone 0 hovers at %.3f m' % drones[0]['final_pose']['z_m'])
    check(drones[1]['final_pose']['x_m'] == 1.0 and drones[1]['final_pose']['y_m'] == 2.0,
          'drone 1 stayed at its initial position')
    print('%d failure(s)' % len(failures))
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
