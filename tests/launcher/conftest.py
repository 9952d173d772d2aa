"""Fixtures for the launcher's unit tests: the skein_launch package on sys.path, a fake build dir
whose skein-agent, skein-netem and skein-ground are fake_skein.py, a small scenario, and a DDS
Security PKI dir of the session's own (SKEIN_PKI_DIR), so that the launcher's skein-pki run never
touches the user's ~/.local/share/skein/pki."""
import os
import stat
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, os.pardir, os.pardir))
sys.path.insert(0, os.path.join(REPO, "ground_station"))

from skein_launch import commands  # noqa: E402

FAKE_ROLES = ("agent", "netem", "ground")


@pytest.fixture(scope="session", autouse=True)
def pki_dir(tmp_path_factory):
    path = str(tmp_path_factory.mktemp("pki"))
    os.environ["SKEIN_PKI_DIR"] = path
    return path


@pytest.fixture
def fake_build(tmp_path):
    """A build dir whose skein-agent, skein-netem and skein-ground run fake_skein.py."""
    build = tmp_path / "build"
    build.mkdir()
    for role in FAKE_ROLES:
        path = build / commands.BINARIES[role]
        path.write_text(f'#!/bin/sh\nexec "{sys.executable}" "{os.path.join(HERE, "fake_skein.py")}" {role} "$@"\n')
        path.chmod(path.stat().st_mode | stat.S_IXUSR)
    return str(build)


@pytest.fixture
def scenario(tmp_path):
    """A 3-agent ring scenario of 40 steps."""
    path = tmp_path / "ring3.yaml"
    path.write_text("name: ring3\nnum_agents: 3\nsigma: 0.1\ntopology: {kind: ring}\nsteps: 40\n")
    return str(path)
