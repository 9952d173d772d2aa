"""The few scenario keys the launcher needs (num_agents, sigma, steps, name), read with
yaml.safe_load. The processes parse the whole scenario themselves; this only sizes the launch, so it
checks only the keys it reads and ignores the rest (edges:, topology:, ...)."""
import dataclasses
import os
from typing import Optional

import yaml


class ScenarioError(ValueError):
    """A scenario file that cannot be read or lacks a key the launcher needs. The message starts
    with the file (and line:column when known) and names the key, as the C++ loader does."""


@dataclasses.dataclass(frozen=True)
class Scenario:
    path: str
    name: str
    num_agents: int
    sigma_s: float
    steps: Optional[int]  # None: the scenario leaves it to the processes' default


def load_scenario(path):
    """Reads `path`; raises ScenarioError naming the file and the key on any problem."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise ScenarioError(f"{path}: cannot read the scenario: {e.strerror}") from None
    try:
        data = yaml.safe_load(text)
        marks = _value_marks(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else path
        problem = getattr(e, "problem", None) or str(e)
        raise ScenarioError(f"{where}: not valid YAML: {problem}") from None
    if not isinstance(data, dict):
        found = "an empty file" if data is None else f"a {type(data).__name__}"
        raise ScenarioError(f"{path}: expected a map of scenario keys, found {found}")
    reader = _Keys(path, data, marks)
    stem = os.path.splitext(os.path.basename(path))[0]
    return Scenario(
        path=path,
        name=reader.get("name", str, "a string", default=stem),
        num_agents=reader.get("num_agents", int, "an integer >= 1", check=lambda v: v >= 1),
        sigma_s=reader.get("sigma", (int, float), "a number > 0 (seconds)", check=lambda v: v > 0),
        steps=reader.get("steps", int, "an integer >= 1", check=lambda v: v >= 1, default=None),
    )


_REQUIRED = object()


class _Keys:
    """Typed access to the top-level keys of one scenario, with errors in the file:line:col form."""

    def __init__(self, path, data, marks):
        self.path, self.data, self.marks = path, data, marks

    def get(self, key, types, expected, check=lambda v: True, default=_REQUIRED):
        if key not in self.data:
            if default is _REQUIRED:
                raise ScenarioError(f"{self.path}: {key}: missing (required: {expected})")
            return default
        value = self.data[key]
        # YAML `true` is a bool, and bool is an int in Python: never accept it as a number.
        if isinstance(value, bool) or not isinstance(value, types) or not check(value):
            line, col = self.marks.get(key, (None, None))
            where = f"{self.path}:{line}:{col}" if line else self.path
            raise ScenarioError(f"{where}: {key}: expected {expected}, found {value!r}")
        return value


def _value_marks(text):
    """{top-level key: (line, column)} of each value, 1-based, for error messages."""
    root = yaml.compose(text, Loader=yaml.SafeLoader)
    if not isinstance(root, yaml.MappingNode):
        return {}
    return {k.value: (v.start_mark.line + 1, v.start_mark.column + 1)
            for k, v in root.value if isinstance(k, yaml.ScalarNode)}
