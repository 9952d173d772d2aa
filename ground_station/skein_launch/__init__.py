"""skein_launch: start, supervise and stop a skein swarm (netem, N agents, the ground station) as
separate processes on this machine. Used by ground_station/launch.py, the DDS tests and
tests/bench/swarm_scale_bench.py.

Modules, one concept each:
  scenario    the few scenario keys the launcher needs, read with yaml.safe_load
  commands    the binaries' names and the argv of every skein process (the process contract)
  layout      where a run's files go in its out dir
  supervisor  named children: start, poll, kill on purpose, stop all (SIGTERM, then SIGKILL)
  recording   read-only queries on the ground station's SQLite recording
  swarm       run a whole swarm and return a result with exit codes, summary and stats
  tools       one-shot commands: export CSVs, skein-sim, fastdds shm clean
  pki         the DDS Security PKI of a run: where it is, and skein-pki to complete it
"""
from .commands import LaunchError
from .scenario import Scenario, ScenarioError, load_scenario
from .supervisor import ChildEnd, Interrupted, Supervisor
from .swarm import Action, SwarmOptions, SwarmResult, SwarmRun, kill_action, run_swarm, start_action

__all__ = [
    "Action", "ChildEnd", "Interrupted", "LaunchError", "Scenario", "ScenarioError", "Supervisor",
    "SwarmOptions", "SwarmResult", "SwarmRun", "kill_action", "load_scenario", "run_swarm", "start_action",
]
