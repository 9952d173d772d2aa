"""One-shot commands around a run: export the recording to CSV, run skein-sim, and clean the
shared-memory files a killed Fast DDS process may leave behind."""
import shutil
import subprocess

from . import commands

SHM_CLEAN_TIMEOUT_S = 30
TOOL_TIMEOUT_S = 600
ERROR_TAIL_CHARS = 3000


def clean_shm():
    """`fastdds shm clean`, if fastdds is installed: stale segments of a killed run would linger."""
    if shutil.which("fastdds"):
        try:
            subprocess.run(["fastdds", "shm", "clean"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           timeout=SHM_CLEAN_TIMEOUT_S, check=False)
        except subprocess.TimeoutExpired:
            pass


def run_tool(argv, timeout=TOOL_TIMEOUT_S):
    """Runs argv to completion; LaunchError with the tail of its stderr if it fails."""
    try:
        p = subprocess.run(argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True, timeout=timeout, check=False)
    except subprocess.TimeoutExpired:
        raise commands.LaunchError(f"{' '.join(argv)}: no result after {timeout:g} s") from None
    if p.returncode != 0:
        raise commands.LaunchError(f"{' '.join(argv)}: exit {p.returncode}\n{p.stderr[-ERROR_TAIL_CHARS:]}")
    return p


def export_csv(build, db, out_dir):
    """states.csv and links.csv (skein-sim's format) from a recording; returns out_dir."""
    run_tool(commands.export_argv(build, db, out_dir))
    return out_dir


def run_sim(build, config, steps, out_dir):
    """The reference simulation of a scenario into out_dir (states.csv, links.csv); returns out_dir."""
    run_tool(commands.sim_argv(build, config, steps, out_dir))
    return out_dir
