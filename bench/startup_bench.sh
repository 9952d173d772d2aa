#!/usr/bin/env bash
# Start-up against stepping, end to end, at N = 4096 (issue 11, section 1):
#   - skein-sim --config <scenario> --steps 500: the process's wall time against the stepping time
#     it logs ("... agent-steps in X s"), and their ratio (target <= 1.5);
#   - skein-agent --check-only --id 1: the CPU time (user + sys, getrusage of the child) of
#     everything the agent does before it creates a DDS entity (target < 100 ms).
# Scenarios: config/scale_ring_4096.yaml, and the same with `topology: {kind: random_regular,
# degree: 6}` (written to a temporary file). Medians of REPS runs.
#
# Usage: bench/startup_bench.sh [build dir]   (default: build; needs skein-sim and skein-agent)
#   REPS    repetitions (default 5)
#   PYTHON  interpreter (default /usr/bin/python3)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
build="${1:-$root/build}"
reps="${REPS:-5}"
python="${PYTHON:-/usr/bin/python3}"
for exe in skein-sim skein-agent; do
  if [[ ! -x "$build/$exe" ]]; then
    echo "startup_bench.sh: no $exe in $build (build the skein-sim and skein-agent targets)" >&2
    exit 1
  fi
done
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
sed 's/^topology: {kind: ring}.*/topology: {kind: random_regular, degree: 6}/;s/^name: .*/name: scale_regular6_4096/' \
  "$root/config/scale_ring_4096.yaml" >"$tmp/scale_regular6_4096.yaml"
grep -q 'random_regular' "$tmp/scale_regular6_4096.yaml"

echo "== load: $(uptime)"
"$python" - "$build" "$reps" "$root/config/scale_ring_4096.yaml" "$tmp/scale_regular6_4096.yaml" <<'EOF'
import re
import resource
import statistics
import subprocess
import sys
import time

build, reps, configs = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
STEPPING = re.compile(r"agent-steps in ([0-9.eE+-]+) s")


def child_cpu():
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime


def run(cmd):
    cpu0, t0 = child_cpu(), time.monotonic()
    p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall, cpu = time.monotonic() - t0, child_cpu() - cpu0
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)} exited {p.returncode}: {p.stderr[-400:]}")
    return wall, cpu, p.stderr


print(f"{'scenario':<22} {'what':<34} {'wall s':>9} {'cpu s':>9} {'stepping s':>11} {'ratio':>6}")
for config in configs:
    name = config.rsplit("/", 1)[-1].removesuffix(".yaml")
    for label, extra in (("skein-sim --steps 500", []), ("skein-sim --steps 500 --force", ["--force"])):
        rows = []
        for _ in range(reps):
            wall, cpu, err = run([f"{build}/skein-sim", "--config", config, "--steps", "500"] + extra)
            m = STEPPING.search(err)
            if not m:
                sys.exit(f"no stepping time in skein-sim's log: {err[-400:]}")
            rows.append((wall, cpu, float(m.group(1))))
        wall, cpu, step = (statistics.median(r[k] for r in rows) for k in range(3))
        ratio = statistics.median(r[0] / r[2] for r in rows)
        print(f"{name:<22} {label:<34} {wall:9.4f} {cpu:9.4f} {step:11.4f} {ratio:6.2f}")
    rows = [run([f"{build}/skein-agent", "--config", config, "--id", "1", "--check-only"])[:2]
            for _ in range(reps)]
    wall, cpu = (statistics.median(r[k] for r in rows) for k in range(2))
    print(f"{name:<22} {'skein-agent --check-only':<34} {wall:9.4f} {cpu:9.4f} {'-':>11} {'-':>6}")
EOF
