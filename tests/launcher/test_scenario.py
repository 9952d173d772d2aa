"""load_scenario: reads num_agents, sigma, steps and name with yaml.safe_load; every error names the
file (with line:column when the value is there) and the key."""
import os

import pytest

from skein_launch import ScenarioError, load_scenario

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), os.pardir, os.pardir))


def write(tmp_path, text, name="s.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_reads_a_repository_scenario():
    s = load_scenario(os.path.join(REPO, "config", "paper_switching_tau2.yaml"))
    assert (s.name, s.num_agents, s.sigma_s, s.steps) == ("paper_switching_tau2", 4, 0.2, 2000)


def test_topology_instead_of_edges_and_defaults(tmp_path):
    s = load_scenario(write(tmp_path, "num_agents: 64\nsigma: 1\ntopology: {kind: ring}\n", "ring64.yaml"))
    assert (s.name, s.num_agents, s.sigma_s, s.steps) == ("ring64", 64, 1, None)


@pytest.mark.parametrize("text, message", [
    ("sigma: 0.2\n", r"s\.yaml: num_agents: missing"),
    ("num_agents: four\nsigma: 0.2\n", r"s\.yaml:1:13: num_agents: expected an integer >= 1, found 'four'"),
    ("num_agents: true\nsigma: 0.2\n", r"s\.yaml:1:13: num_agents: expected an integer"),
    ("num_agents: 0\nsigma: 0.2\n", r"s\.yaml:1:13: num_agents: expected an integer >= 1, found 0"),
    ("num_agents: 2.5\nsigma: 0.2\n", r"s\.yaml:1:13: num_agents: "),
    ("num_agents: 4\nsigma: -0.2\n", r"s\.yaml:2:8: sigma: expected a number > 0"),
    ("num_agents: 4\n", r"s\.yaml: sigma: missing"),
    ("num_agents: 4\nsigma: 0.2\nsteps: 0\n", r"s\.yaml:3:8: steps: "),
    ("num_agents: 4\nsigma: 0.2\nname: [a]\n", r"s\.yaml:3:7: name: expected a string"),
    ("- num_agents: 4\n", r"s\.yaml: expected a map of scenario keys, found a list"),
    ("", r"s\.yaml: expected a map of scenario keys, found an empty file"),
    ("num_agents: 4\nsigma: [0.2\n", r"s\.yaml:3:1: not valid YAML"),
])
def test_errors_name_the_file_and_the_key(tmp_path, text, message):
    with pytest.raises(ScenarioError, match=message):
        load_scenario(write(tmp_path, text))


def test_a_missing_file_is_named(tmp_path):
    path = str(tmp_path / "nope.yaml")
    with pytest.raises(ScenarioError, match=f"^{path}: cannot read the scenario"):
        load_scenario(path)
