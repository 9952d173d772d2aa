"""The DDS Security PKI a run needs: where it is (the QoS file's security.pki_dir, else
$SKEIN_PKI_DIR, else $XDG_DATA_HOME/skein/pki, else ~/.local/share/skein/pki, as
skein::config::DefaultPkiDir) and making sure it holds every identity of the run, with skein-pki
(idempotent: it never replaces the CA or an existing certificate)."""
import os

import yaml

from . import tools

REPO_DIR = os.path.abspath(os.path.join(os.path.dirname(__file__), os.pardir, os.pardir))
PKI_TIMEOUT_S = 600


def default_pki_dir():
    if os.environ.get("SKEIN_PKI_DIR"):
        return os.environ["SKEIN_PKI_DIR"]
    data = os.environ.get("XDG_DATA_HOME") or os.path.join(os.path.expanduser("~"), ".local", "share")
    return os.path.join(data, "skein", "pki")


def security_of(qos):
    """(enabled, pki_dir) of a QoS file, as the C++ loader reads them (it validates the file; a file
    this cannot read is left to the processes to report)."""
    try:
        with open(qos, encoding="utf-8") as f:
            doc = yaml.safe_load(f) or {}
    except (OSError, yaml.YAMLError):
        return True, default_pki_dir()
    sec = doc.get("security", True) if isinstance(doc, dict) else True
    if isinstance(sec, bool):
        return sec, default_pki_dir()
    if not isinstance(sec, dict):
        return True, default_pki_dir()
    enabled = sec.get("enabled", True) is not False
    pki_dir = sec.get("pki_dir") or ""
    if pki_dir and not os.path.isabs(pki_dir):
        pki_dir = os.path.join(os.path.dirname(os.path.abspath(qos)), pki_dir)
    return enabled, pki_dir or default_pki_dir()


def script(build):
    """skein-pki: the build dir's copy, else the repository's."""
    built = os.path.join(build, "skein-pki")
    return built if os.access(built, os.X_OK) else os.path.join(REPO_DIR, "common", "tools", "skein-pki")


def ensure_pki(build, qos, agents, log=None):
    """Creates or completes the PKI of `qos` for `agents` agents; returns its directory, or None if
    the QoS file turns security off. LaunchError if skein-pki fails."""
    enabled, pki_dir = security_of(qos)
    if not enabled:
        if log:
            log("WARNING: DDS Security is OFF in " + qos + ": any process on the network can read, write "
                "and impersonate; for debugging only")
        return None
    return make_pki(build, pki_dir, agents)


def make_pki(build, pki_dir, agents):
    """Creates or completes the PKI in pki_dir for `agents` agents (skein-pki); returns pki_dir.
    LaunchError if skein-pki fails."""
    tools.run_tool([script(build), "--dir", pki_dir, "--agents", str(max(1, agents)), "--quiet"],
                   timeout=PKI_TIMEOUT_S)
    return pki_dir


def session_pki(build, agents):
    """The PKI of a test session: $SKEIN_PKI_DIR, else <build>/pki, made or completed for `agents`
    agents, and $SKEIN_PKI_DIR set to it so every process finds it. LaunchError if skein-pki fails."""
    path = os.environ.get("SKEIN_PKI_DIR") or os.path.join(build, "pki")
    make_pki(build, path, agents)
    os.environ["SKEIN_PKI_DIR"] = path
    return path
