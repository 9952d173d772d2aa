"""A throw-away "LAN" of Linux network namespaces: one namespace per host, each joined by a veth pair
to a bridge inside a dedicated "switch" namespace, and a way to run skein swarms across it (each
process in the namespace of its own host). Used by tests/netns and bench/discovery_time_bench.py."""
import contextlib
import os
import re
import secrets
import shutil
import signal
import subprocess
import sys
import time

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), os.pardir, os.pardir))
sys.path.insert(0, os.path.join(REPO, "ground_station"))

from skein_launch import swarm as swarm_module  # noqa: E402

SWITCH = "sw"
BRIDGE = "br0"
HOST_IF = "eth0"
IP_TIMEOUT_S = 20
SKIP_RETURN_CODE = 77
DISCOVERY_SERVER = "/usr/bin/fast-discovery-server"
NEIGH_SYSCTL = "/proc/sys/net/ipv4/neigh/default/"


class LabError(RuntimeError):
    """A namespace, link or address could not be set up."""


def unavailable_reason():
    """Why namespaces cannot be used here (not root, no `ip netns`), or None if they can."""
    if os.geteuid() != 0:
        return "network namespaces need root (euid is %d)" % os.geteuid()
    if shutil.which("ip") is None:
        return "iproute2's `ip` is not installed"
    name = "skein-probe-%d-%s" % (os.getpid(), secrets.token_hex(2))
    p = subprocess.run(["ip", "netns", "add", name], capture_output=True, text=True)
    if p.returncode != 0:
        return "`ip netns add` fails: " + p.stderr.strip()
    subprocess.run(["ip", "netns", "del", name], capture_output=True)
    return None


STALE = re.compile(r"^sk(\d+)[0-9a-f]{4}-")


def remove_stale():
    """Deletes the namespaces a lab left behind when its process was killed (SIGKILL, e.g. a ctest
    timeout): those named sk<pid>... whose pid no longer runs."""
    p = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True, timeout=IP_TIMEOUT_S)
    for line in p.stdout.splitlines():
        name = line.split(" ")[0]
        m = STALE.match(name)
        if m and not os.path.exists(f"/proc/{m.group(1)}"):
            subprocess.run(["ip", "netns", "del", name], capture_output=True, timeout=IP_TIMEOUT_S)


def _ip(*args):
    p = subprocess.run(["ip", *args], capture_output=True, text=True, timeout=IP_TIMEOUT_S)
    if p.returncode != 0:
        raise LabError(f"ip {' '.join(args)}: {p.stderr.strip()}")
    return p.stdout


class Lab:
    """Namespaces <prefix>-sw (the bridge) and <prefix>-<host> per host, host k at 10.231.<subnet>.<k+1>
    on its eth0. multicast=False leaves out the multicast route and makes the bridge drop multicast
    frames (mcast_flood off on every port, snooping off), as Wi-Fi access points that filter it do.
    A context manager: every namespace it made is deleted on leaving, whatever happened."""

    def __init__(self, hosts, subnet=1, multicast=True, tag=None):
        if len(hosts) > 250:
            raise LabError("at most 250 hosts in one /24")
        remove_stale()
        self.prefix = "sk%d%s" % (os.getpid(), tag or secrets.token_hex(2))
        self.hosts = list(hosts)
        self.subnet = subnet
        self.multicast = multicast
        self.made = []
        self.sysctl_saved = {}

    def ns(self, host):
        return f"{self.prefix}-{host}"

    def address(self, host):
        return f"10.231.{self.subnet}.{self.hosts.index(host) + 1}"

    def __enter__(self):
        try:
            self._make()
        except BaseException:
            self.remove()
            raise
        return self

    def __exit__(self, *exc):
        self.remove()
        return False

    def _add_ns(self, name):
        _ip("netns", "add", name)
        self.made.append(name)
        _ip("-n", name, "link", "set", "lo", "up")

    def _make_neighbour_room(self):
        """The kernel's ARP table is one for all namespaces (gc_thresh3, 1024 by default, set in the
        root namespace): n hosts that all talk fill n*(n-1) entries, and past it packets are dropped
        silently ("neighbor table overflow"), 64 agents' swarms then never match. Raised for the
        lab's life, restored by remove()."""
        need = len(self.hosts) * (len(self.hosts) - 1)
        with open(NEIGH_SYSCTL + "gc_thresh3", encoding="utf-8") as f:
            if int(f.read()) >= 2 * need:
                return
        for key, want in (("gc_thresh2", need + 512), ("gc_thresh3", 2 * need + 1024)):
            path = NEIGH_SYSCTL + key
            with open(path, encoding="utf-8") as f:
                old = int(f.read())
            if old < want:
                with open(path, "w", encoding="utf-8") as f:
                    f.write(str(want))
                self.sysctl_saved[path] = old

    def _make(self):
        self._make_neighbour_room()
        sw = self.ns(SWITCH)
        self._add_ns(sw)
        # Snooping off: with it the bridge would forward groups that hosts joined (IGMP) to them.
        _ip("-n", sw, "link", "add", BRIDGE, "type", "bridge", "mcast_snooping", "0")
        _ip("-n", sw, "link", "set", BRIDGE, "up")
        for k, host in enumerate(self.hosts):
            ns, port = self.ns(host), f"p{k}"
            self._add_ns(ns)
            # Both ends made straight in their namespaces: no names in the root namespace to clash.
            _ip("link", "add", HOST_IF, "netns", ns, "type", "veth", "peer", "name", port, "netns", sw)
            _ip("-n", sw, "link", "set", port, "master", BRIDGE)
            if not self.multicast:
                _run_checked(["bridge", "-n", sw, "link", "set", "dev", port, "mcast_flood", "off"])
            _ip("-n", sw, "link", "set", port, "up")
            _ip("-n", ns, "addr", "add", f"{self.address(host)}/24", "dev", HOST_IF)
            _ip("-n", ns, "link", "set", HOST_IF, "up")
            if self.multicast:
                _ip("-n", ns, "route", "add", "224.0.0.0/4", "dev", HOST_IF)

    def remove(self):
        """Deletes every namespace made (their veths go with them); safe to call twice."""
        errors = []
        for name in reversed(self.made):
            p = subprocess.run(["ip", "netns", "del", name], capture_output=True, text=True)
            if p.returncode != 0:
                errors.append(f"{name}: {p.stderr.strip()}")
        self.made = []
        for path, old in self.sysctl_saved.items():
            try:
                with open(path, "w", encoding="utf-8") as f:
                    f.write(str(old))
            except OSError as e:
                errors.append(f"{path}: cannot restore {old}: {e}")
        self.sysctl_saved = {}
        if errors:
            print("netns_lab: could not clean up " + "; ".join(errors), file=sys.stderr)

    def exec_prefix(self, host):
        return ["ip", "netns", "exec", self.ns(host)]

    def interfaces(self, host):
        return _ip("-n", self.ns(host), "-o", "link", "show")

    def multicast_passes(self, sender, receiver, group="239.255.0.1", port=7400, timeout_s=1.5):
        """Whether a UDP datagram sent by `sender` to the group (out of its eth0) reaches `receiver`,
        which joined it on its eth0 (what SPDP does)."""
        recv_code = (
            "import socket,struct,sys\n"
            "s=socket.socket(socket.AF_INET,socket.SOCK_DGRAM)\n"
            "s.setsockopt(socket.SOL_SOCKET,socket.SO_REUSEADDR,1)\n"
            f"s.bind(('',{port}))\n"
            f"s.setsockopt(socket.IPPROTO_IP,socket.IP_ADD_MEMBERSHIP,"
            f"socket.inet_aton('{group}')+socket.inet_aton('{self.address(receiver)}'))\n"
            f"s.settimeout({timeout_s})\n"
            "print('ready',flush=True)\n"
            "try:\n    s.recvfrom(100); print('got')\nexcept socket.timeout:\n    print('none')\n")
        rx = subprocess.Popen(self.exec_prefix(receiver) + [sys.executable, "-c", recv_code],
                              stdout=subprocess.PIPE, text=True)
        try:
            if rx.stdout.readline().strip() != "ready":
                raise LabError("multicast probe receiver did not start")
            send_code = (
                "import socket\n"
                "s=socket.socket(socket.AF_INET,socket.SOCK_DGRAM)\n"
                f"s.setsockopt(socket.IPPROTO_IP,socket.IP_MULTICAST_IF,socket.inet_aton('{self.address(sender)}'))\n"
                "for _ in range(5):\n"
                f"    s.sendto(b'probe',('{group}',{port}))\n")
            subprocess.run(self.exec_prefix(sender) + [sys.executable, "-c", send_code], check=False,
                           capture_output=True, timeout=IP_TIMEOUT_S)
            out, _ = rx.communicate(timeout=timeout_s + IP_TIMEOUT_S)
        finally:
            with contextlib.suppress(ProcessLookupError):
                rx.kill()
            rx.wait()
        return out.strip().endswith("got")


def _run_checked(argv):
    p = subprocess.run(argv, capture_output=True, text=True, timeout=IP_TIMEOUT_S)
    if p.returncode != 0:
        raise LabError(f"{' '.join(argv)}: {p.stderr.strip()}")


def swarm_hosts(num_agents, extra=()):
    return ["netem", "ground"] + [swarm_module.agent_name(i) for i in range(1, num_agents + 1)] + list(extra)


@contextlib.contextmanager
def processes_in_namespaces(lab, host_of=None):
    """While active, skein_launch.run_swarm starts each child inside the namespace of its host:
    host_of(child name), by default the host named as the child (netem, ground, agent_<i>). The argv
    is prefixed with `ip netns exec`, which execs, so the pid stays the process's."""
    original = swarm_module.swarm_commands
    host_of = host_of or (lambda name: name)

    def wrapped(options, scenario, layout):
        out = original(options, scenario, layout)
        return {name: (lab.exec_prefix(host_of(name)) + argv, stdout) for name, (argv, stdout) in out.items()}

    swarm_module.swarm_commands = wrapped
    try:
        yield
    finally:
        swarm_module.swarm_commands = original


def write_qos(path, mode, security, server=None, port=11811, server_id=0, domain=42):
    """A QoS file over UDPv4 only (shared memory cannot cross namespaces), as config/qos_udp.yaml or
    config/qos_discovery_server.yaml with the server's address of this lab."""
    lines = [f"# Written by tests/netns for one run across network namespaces ({mode} discovery).",
             f"domain_id: {domain}", "transport: udp", "discovery:", f"  mode: {mode}"]
    if mode == "server":
        lines += [f"  server: {server}", f"  port: {port}", f"  server_id: {server_id}"]
    lines += ["security:", f"  enabled: {'true' if security else 'false'}"]
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    return path


SERVER_PROFILE = """<?xml version="1.0" encoding="UTF-8"?>
<!-- Written by tests/netns: a secured Fast DDS discovery server (fast-discovery-server -x). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="skein_discovery_server" is_default_profile="true">
      <rtps>
        <prefix>44.53.{server_id:02x}.5f.45.50.52.4f.53.49.4d.41</prefix>
        <builtin>
          <discovery_config><discoveryProtocol>SERVER</discoveryProtocol></discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>{address}</address><port>{port}</port></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
        <propertiesPolicy><properties>
{properties}
        </properties></propertiesPolicy>
      </rtps>
    </participant>
  </profiles>
</dds>
"""


def server_security_properties(pki_dir, identity):
    """The DDS Security properties skein's participants set (common/src/dds/participant.cc), for
    `identity`'s certificate of the PKI."""
    def file(name):
        path = os.path.join(pki_dir, name)
        if not os.path.isfile(path):
            raise LabError(f"{path} not found: the server's identity must be in the swarm's PKI")
        return "file://" + path
    props = {
        "dds.sec.auth.plugin": "builtin.PKI-DH",
        "dds.sec.auth.builtin.PKI-DH.identity_ca": file("ca.pem"),
        "dds.sec.auth.builtin.PKI-DH.identity_certificate": file(f"{identity}/cert.pem"),
        "dds.sec.auth.builtin.PKI-DH.private_key": file(f"{identity}/key.pem"),
        "dds.sec.access.plugin": "builtin.Access-Permissions",
        "dds.sec.access.builtin.Access-Permissions.permissions_ca": file("ca.pem"),
        "dds.sec.access.builtin.Access-Permissions.governance": file("governance.p7s"),
        "dds.sec.access.builtin.Access-Permissions.permissions": file(f"{identity}/permissions.p7s"),
        "dds.sec.crypto.plugin": "builtin.AES-GCM-GMAC",
    }
    return "\n".join(f"          <property><name>{k}</name><value>{v}</value></property>" for k, v in props.items())


class DiscoveryServer:
    """fast-discovery-server in the lab host `host` (-i ID -l ADDRESS -p PORT, or with security a
    profile, -x, that authenticates as `identity` of the PKI `pki_dir`: it starts, but no secured swarm
    has matched through it yet, see test_discovery_server.py), stopped on leaving."""

    def __init__(self, lab, host, log_path, server_id=0, port=11811, pki_dir=None, identity=None):
        self.lab, self.host, self.log_path = lab, host, log_path
        if pki_dir is None:
            server = [DISCOVERY_SERVER, "-i", str(server_id), "-l", lab.address(host), "-p", str(port)]
        else:
            profile = os.path.splitext(log_path)[0] + "_profile.xml"
            with open(profile, "w", encoding="utf-8") as f:
                f.write(SERVER_PROFILE.format(server_id=server_id, address=lab.address(host), port=port,
                                              properties=server_security_properties(pki_dir, identity)))
            server = [DISCOVERY_SERVER, "-x", profile]
        self.argv = lab.exec_prefix(host) + server
        self.proc = None

    def __enter__(self):
        self.log = open(self.log_path, "w", encoding="utf-8")
        self.proc = subprocess.Popen(self.argv, stdout=self.log, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL, start_new_session=True)
        time.sleep(0.5)
        if self.proc.poll() is not None:
            self.__exit__()
            with open(self.log_path, encoding="utf-8") as f:
                raise LabError(f"{' '.join(self.argv)} exited {self.proc.returncode}: {f.read()[-2000:]}")
        return self

    def __exit__(self, *exc):
        if self.proc is not None and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)  # what it waits for (Ctrl-C)
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()
        return False

    def crashed(self):
        """Whether it died before being stopped (a signal or an exit code of its own)."""
        return self.proc is not None and self.proc.returncode not in (None, 0, -signal.SIGINT)
