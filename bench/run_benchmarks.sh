#!/usr/bin/env bash
# Measures skein's reference simulator (core::Simulator::Step, Google Benchmark binary) and the
# vectorised numpy peer (bench/peer_numpy.py) on the same scenarios in one run, and prints
#   N, graph, skein agent-steps/s, numpy agent-steps/s, ratio, skein on 2 threads, its speed-up
# for N = 4, 256, 4096 (and 65536 without the peer) on a ring and on a random 6-regular graph
# (tau_m = 2, p = 0.7); then the ensemble (8 replicas, N = 256 ring) and the Lyapunov Monte Carlo
# on 1 and 2 threads. One-thread rates are per CPU second; 2-thread, ensemble and Monte Carlo
# rates per wall second (on a busy machine they fall with the load).
#
# Then, from the same build directory (issue 11's four parts, each with its peer in the same run):
#   startup  bench/startup_bench.sh: skein-sim end to end against its own stepping at N = 4096,
#            skein-agent --check-only CPU;
#   analyze  bench/analyze_bench.sh: skein-analyze on the paper's config and 64/256-agent rings,
#            with --general-path as the peer;
#   scale    tests/bench/swarm_scale_bench.py (about 12 min, starts up to 130 processes): the realtime
#            swarm with --relay realization, then 64 x 50 Hz with the relay of samples as its peer,
#            then 64 x 50 Hz (SCHED_FIFO loops) and 128 x 10 Hz with a discovery server.
#
# Usage: bench/run_benchmarks.sh [path/to/skein-bench]
#   PARTS        which parts run (default "sim startup analyze"; add "scale" for the swarm)
#   SKEIN_BENCH  the benchmark binary (default build/skein-bench; the first argument wins); the
#                other parts use the binaries in its directory
#   OUT_DIR      where the JSON results go (default build/bench)
#   REPS         repetitions of every measurement (default 3); the table shows medians
#   PYTHON       interpreter for the peer (default /usr/bin/python3, Debian's python3-numpy; the
#                python3 first on PATH may be a pyenv build without numpy)
#   PIN_CPU      if set, both programs run under `taskset -c $PIN_CPU`
#
# Environment note: OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE may be set on this machine. For the
# numpy peer they are unset together, in that one command only (env -u ... -u ...); nothing else
# in this script or in the calling shell changes. The peer does no BLAS work, so they should not
# matter, but this way its numpy runs with its own defaults. The C++ binary runs with the
# environment unchanged.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
bench="${1:-${SKEIN_BENCH:-$root/build/skein-bench}}"
out_dir="${OUT_DIR:-$root/build/bench}"
reps="${REPS:-3}"
python="${PYTHON:-/usr/bin/python3}"
sizes=(4 256 4096)
graphs=(ring regular6)
pin=()
if [[ -n "${PIN_CPU:-}" ]]; then pin=(taskset -c "$PIN_CPU"); fi

parts=" ${PARTS:-sim startup analyze} "
build_dir="$(cd "$(dirname "$bench")" && pwd)"
has_part() { [[ "$parts" == *" $1 "* ]]; }
for p in $parts; do
  case "$p" in
    sim | startup | analyze | scale) ;;
    *) echo "run_benchmarks.sh: unknown part '$p' in PARTS (sim, startup, analyze, scale)" >&2; exit 2 ;;
  esac
done

if [[ ! -x "$bench" ]]; then
  echo "run_benchmarks.sh: no benchmark binary at $bench (build the skein-bench target)" >&2
  exit 1
fi
mkdir -p "$out_dir"

if has_part sim; then
echo "== skein: $bench"
"${pin[@]}" "$bench" \
  --benchmark_filter='^(BM_SimulatorStep_|BM_SimulatorStepThreads2_|BM_EnsembleStep_|BM_LyapunovMonteCarlo|BM_LyapunovOnEnsemble)' \
  --benchmark_repetitions="$reps" \
  --benchmark_format=console --benchmark_out="$out_dir/skein-bench.json" \
  --benchmark_out_format=json

echo "== numpy peer: $python $here/peer_numpy.py (x$reps each)"
: >"$out_dir/peer_numpy.jsonl"
for g in "${graphs[@]}"; do
  for n in "${sizes[@]}"; do
    for ((r = 0; r < reps; ++r)); do
      env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE "${pin[@]}" "$python" "$here/peer_numpy.py" \
        --n "$n" --graph "$g" >>"$out_dir/peer_numpy.jsonl"
    done
    tail -n 1 "$out_dir/peer_numpy.jsonl" | cut -c 1-160
  done
done

echo "== results (medians of $reps; JSON in $out_dir)"
"$python" - "$out_dir/skein-bench.json" "$out_dir/peer_numpy.jsonl" <<'EOF'
import json
import statistics
import sys

skein, threads2, extra = {}, {}, {}
graphs = {"Ring": "ring", "Regular6": "regular6"}
for b in json.load(open(sys.argv[1]))["benchmarks"]:
    if b.get("run_type") != "iteration" or "items_per_second" not in b:
        continue
    # BM_SimulatorStep_Ring/N:256 -> ("ring", 256); a /real_time suffix may follow
    name, arg = b["run_name"].split("/")[:2]
    value = int(arg.split(":")[1])
    if name.startswith("BM_SimulatorStep_"):
        skein.setdefault((graphs[name.split("_")[-1]], value), []).append(b["items_per_second"])
    elif name.startswith("BM_SimulatorStepThreads2_"):
        threads2.setdefault((graphs[name.split("_")[-1]], value), []).append(b["items_per_second"])
    else:
        extra.setdefault((name, value), []).append(b["items_per_second"])
peer = {}
for line in open(sys.argv[2]):
    d = json.loads(line)
    peer.setdefault((d["graph"], d["n"]), []).append(d["agent_steps_per_s"])

print(f"{'N':>6}  {'graph':<9} {'skein agent-steps/s':>20} {'numpy agent-steps/s':>20} {'ratio':>8}"
      f" {'skein 2 threads':>16} {'x1 thread':>10}")
for key in sorted(skein, key=lambda k: (k[0] != "ring", k[1])):
    s = statistics.median(skein[key])
    p = statistics.median(peer[key]) if key in peer else float("nan")
    t2 = statistics.median(threads2[key]) if key in threads2 else float("nan")
    print(f"{key[1]:>6}  {key[0]:<9} {s:>20.4g} {p:>20.4g} {s / p:>8.1f} {t2:>16.4g} {t2 / s:>10.2f}")
if extra:
    print()
    print(f"{'benchmark':<28} {'threads':>7} {'items/s':>12} {'x1 thread':>10}")
    for (name, threads) in sorted(extra):
        v = statistics.median(extra[(name, threads)])
        one = statistics.median(extra.get((name, 1), [float("nan")]))
        print(f"{name:<28} {threads:>7} {v:>12.4g} {v / one:>10.2f}")
EOF
fi

if has_part startup; then
  echo "== start-up: $here/startup_bench.sh $build_dir"
  REPS="$reps" PYTHON="$python" "$here/startup_bench.sh" "$build_dir"
fi
if has_part analyze; then
  echo "== analysis: $here/analyze_bench.sh $build_dir/skein-analyze"
  REPS="$reps" "$here/analyze_bench.sh" "$build_dir/skein-analyze"
fi
if has_part scale; then
  echo "== realtime swarm: tests/bench/swarm_scale_bench.py (relay by realization, then the relay of samples)"
  "$python" "$root/tests/bench/swarm_scale_bench.py" --build "$build_dir" --security off \
    --json "$out_dir/scale.json"
  "$python" "$root/tests/bench/swarm_scale_bench.py" --build "$build_dir" --security off \
    --relay samples --configs 16x50,64x50 --json "$out_dir/scale_samples.json"
  # With a discovery server (130 participants finish discovering on two cores only through one,
  # in about 6-13 s); 64 x 50 Hz also needs the loops at SCHED_FIFO priority to stay on time.
  "$python" "$root/tests/bench/swarm_scale_bench.py" --build "$build_dir" --security off \
    --configs 64x50 --discovery server --rt-priority 50 --flight-s 40 --json "$out_dir/scale_server_rt.json"
  "$python" "$root/tests/bench/swarm_scale_bench.py" --build "$build_dir" --security off \
    --configs 128x10 --discovery server --startup-s 120 --flight-s 60 --json "$out_dir/scale_server.json"
fi
