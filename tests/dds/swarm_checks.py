"""What the DDS tests share: the repository's paths (and the skein_launch package on sys.path), and
the comparison of a run's recording (exported to CSV) with skein-sim's reference run of the same
scenario, row for row and digit for digit."""
import atexit
import contextlib
import csv
import dataclasses
import os
import sys
import tempfile

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), os.pardir, os.pardir))
sys.path.insert(0, os.path.join(REPO, "ground_station"))

from skein_launch import tools  # noqa: E402

SECURED_QOS = os.path.join(REPO, "config", "qos.yaml")


def _qos_for_tests():
    """config/qos.yaml (DDS Security on), or with SKEIN_TEST_SECURITY=off (the asan test preset: the
    sanitizers slow Fast DDS's authentication handshakes, which it gives up after about 4 s) a copy
    with security off. The security tests use SECURED_QOS either way."""
    if os.environ.get("SKEIN_TEST_SECURITY", "on") != "off":
        return SECURED_QOS
    fd, path = tempfile.mkstemp(prefix="skein_qos_insecure_", suffix=".yaml")
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        f.write(insecure_text(SECURED_QOS))
    atexit.register(_remove_quietly, path)  # one copy per pytest process, gone when it ends
    return path


def insecure_text(qos_path):
    """The text of the QoS file at qos_path with its `security: enabled: true` turned off."""
    with open(qos_path, encoding="utf-8") as f:
        text = f.read()
    if "  enabled: true " not in text:
        raise RuntimeError(f"{qos_path}: no 'security: enabled: true' to turn off")
    return text.replace("  enabled: true ", "  enabled: false", 1)


def _remove_quietly(path):
    with contextlib.suppress(FileNotFoundError):
        os.remove(path)


QOS = _qos_for_tests()
# SKEIN_TEST_SECURED=skip (the asan test preset): the tests that need DDS Security are skipped, since
# under the sanitizers Fast DDS 2.9's handshakes outlast its fixed ~4 s of retries and a secured
# swarm does not start. The optimised build runs them.
SECURED_SKIP = os.environ.get("SKEIN_TEST_SECURED") == "skip"
SECURED_SKIP_REASON = "SKEIN_TEST_SECURED=skip: secured swarms do not start under the sanitizers"

STATE_COLUMNS = ["step", "agent", "x", "y", "z", "vx", "vy", "vz"]


def repo_path(*parts):
    return os.path.join(REPO, *parts)


def read_rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def by_step_agent(rows):
    return sorted(rows, key=lambda r: (int(r["step"]), int(r["agent"])))


def by_step_link(rows):
    return sorted(rows, key=lambda r: (int(r["step"]), int(r["i"]), int(r["j"])))


@dataclasses.dataclass
class Comparison:
    """States and links of the recording and of skein-sim, each sorted the same way."""

    states: list
    ref_states: list
    links: list
    ref_links: list

    def first_state_mismatch(self):
        """(recorded, reference) of the first state that differs in any column, or None."""
        for a, b in zip(self.states, self.ref_states):
            if [a[c] for c in STATE_COLUMNS] != [b[c] for c in STATE_COLUMNS]:
                return {c: a[c] for c in STATE_COLUMNS}, {c: b[c] for c in STATE_COLUMNS}
        return None


def recorded_states(build, result):
    """The run's states.csv rows (exported from its recording)."""
    tools.export_csv(build, result.layout.db, result.layout.csv)
    return read_rows(os.path.join(result.layout.csv, "states.csv"))


def compare_with_sim(build, result, config, steps, sim_dir):
    """Exports the run's recording and runs skein-sim on `config` for `steps` into sim_dir."""
    states = recorded_states(build, result)
    links = read_rows(os.path.join(result.layout.csv, "links.csv"))
    tools.run_sim(build, config, steps, sim_dir)
    return Comparison(by_step_agent(states), by_step_agent(read_rows(os.path.join(sim_dir, "states.csv"))),
                      by_step_link(links), by_step_link(read_rows(os.path.join(sim_dir, "links.csv"))))
