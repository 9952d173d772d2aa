"""The fleet file (crazyswarm2-style crazyflies.yaml) as the launcher needs it: which simulated
Crazyflies skein-cfsim must serve (UDP ports and start positions) for the enabled robots."""
import dataclasses
from typing import List, Tuple
from urllib.parse import urlsplit

import yaml

from .commands import LaunchError


@dataclasses.dataclass
class SimulatedFleet:
    host: str
    base_port: int
    positions: List[Tuple[float, float, float]]  # one per drone, port base_port + i

    @property
    def count(self):
        return len(self.positions)


def load_simulated_fleet(path):
    """The enabled robots, which must all be udp://HOST:PORT on one host with consecutive ports (the
    way skein-cfsim serves them); LaunchError otherwise. skein-ground checks the rest of the file."""
    try:
        with open(path, encoding="utf-8") as f:
            doc = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise LaunchError(f"cannot read the fleet file {path}: {e}") from e
    robots = (doc or {}).get("robots") if isinstance(doc, dict) else None
    if not isinstance(robots, dict) or not robots:
        raise LaunchError(f"{path}: no 'robots:' map")
    found = []
    for name, robot in robots.items():
        if not isinstance(robot, dict) or robot.get("enabled", True) is False:
            continue
        uri = str(robot.get("uri", ""))
        parts = urlsplit(uri)
        if parts.scheme != "udp" or parts.port is None:
            raise LaunchError(f"{path}: robot {name}: --cfsim serves udp://host:port robots, not {uri!r}")
        pos = robot.get("initial_position", [0.0, 0.0, 0.0])
        found.append((parts.port, parts.hostname, tuple(float(v) for v in pos)))
    found.sort()
    hosts = {h for _, h, _ in found}
    ports = [p for p, _, _ in found]
    if len(hosts) != 1 or ports != list(range(ports[0], ports[0] + len(ports))):
        raise LaunchError(f"{path}: --cfsim needs the robots on one host with consecutive ports, got "
                          f"{', '.join(f'{h}:{p}' for p, h, _ in found)}")
    return SimulatedFleet(host=hosts.pop(), base_port=ports[0], positions=[pos for _, _, pos in found])
