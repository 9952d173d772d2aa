"""Where one run's files go inside its out dir: recording, summary, stats JSON, logs, CSVs, plots."""
import glob
import os


class RunLayout:
    """Paths of one run. prepare() creates the dirs and removes what an earlier run left there, so
    that nothing stale is read back as this run's result."""

    def __init__(self, out):
        self.out = os.path.abspath(out)
        self.logs = os.path.join(self.out, "logs")
        self.db = os.path.join(self.out, "recording.sqlite")
        self.summary = os.path.join(self.out, "summary.json")
        self.netem_stats = os.path.join(self.out, "netem_stats.json")
        self.ground_stats = os.path.join(self.out, "ground_stats.json")
        self.cfsim_stats = os.path.join(self.out, "cfsim_stats.json")
        self.csv = os.path.join(self.out, "csv")
        self.plots = os.path.join(self.out, "plots")

    def agent_stats(self, agent_id):
        return os.path.join(self.out, f"agent_{agent_id}_stats.json")

    def log(self, name):
        return os.path.join(self.logs, name + ".log")

    def log_files(self):
        return sorted(glob.glob(os.path.join(self.logs, "*.log")))

    def prepare(self):
        os.makedirs(self.logs, exist_ok=True)
        stale = [self.db + suffix for suffix in ("", "-wal", "-shm")] + [self.summary]
        stale += glob.glob(os.path.join(self.out, "*_stats.json")) + self.log_files()
        for path in stale:
            if os.path.exists(path):
                os.remove(path)
