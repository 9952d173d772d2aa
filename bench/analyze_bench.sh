#!/usr/bin/env bash
# Times skein-analyze --skip-monte-carlo (constant-delay margins + mean-square scan) on the paper's
# scenario and on 64- and 256-agent rings (config/paper_switching.yaml, config/scale_ring_64.yaml,
# config/scale_ring_256.yaml), with the structured fast paths (the default) and, as the in-run
# peer, with --general-path (the general solvers only) where that finishes in reasonable time.
# Prints per run: config, path, wall s, CPU s (user + sys), the parts' timings, the margins and
# whether the mean-square margin is proven; then the medians over REPS runs and the ratio.
#
# Usage: bench/analyze_bench.sh [path/to/skein-analyze]
#   SKEIN_ANALYZE  the binary (default build/skein-analyze; the first argument wins)
#   REPS           repetitions (default 3); the table shows medians
#   GENERAL_MAX_N  run the --general-path peer only up to this N (default 64: at N = 64 it takes
#                  about 100 s, at N = 256 far longer)
#   RING256_TAU_CAP  --tau-cap for the 256-ring (default 8, the tool's default: the ring path,
#                  RingDelayRadiusSolver, takes about 22 s for the whole scan; before it, dense
#                  eigenvalues took minutes per tau from tau = 3); the mean-square scan runs to 12
#   PIN_CPU        if set, runs under `taskset -c $PIN_CPU`
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
analyze="${1:-${SKEIN_ANALYZE:-$root/build/skein-analyze}}"
reps="${REPS:-3}"
general_max_n="${GENERAL_MAX_N:-64}"
ring256_tau_cap="${RING256_TAU_CAP:-8}"
pin=()
if [[ -n "${PIN_CPU:-}" ]]; then pin=(taskset -c "$PIN_CPU"); fi
if [[ ! -x "$analyze" ]]; then
  echo "analyze_bench.sh: no skein-analyze at $analyze (build the skein-analyze target)" >&2
  exit 1
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

echo "load: $(uptime)"
printf '%-22s %-8s %8s %8s  %s\n' config path wall_s cpu_s "details (cd = constant-delay part)"
declare -A wall_of
for cfg in paper_switching:4 scale_ring_64:64 scale_ring_256:256; do
  name="${cfg%%:*}"
  n="${cfg##*:}"
  paths=(fast)
  if (( n <= general_max_n )); then paths+=(general); fi
  for path in "${paths[@]}"; do
    flags=(--skip-monte-carlo --json)
    if [[ "$path" == general ]]; then flags+=(--general-path); fi
    if (( n == 256 )); then flags+=(--tau-cap "$ring256_tau_cap"); fi
    walls=()
    for ((r = 0; r < reps; ++r)); do
      /usr/bin/time -f '%e %U %S' -o "$tmp/time" "${pin[@]}" "$analyze" \
        --config "$root/config/$name.yaml" "${flags[@]}" >"$tmp/out.json" 2>"$tmp/log"
      read -r wall user sys <"$tmp/time"
      walls+=("$wall")
      details="$(/usr/bin/python3 - "$tmp/out.json" <<'PY'
import json
import sys
j = json.load(open(sys.argv[1]))
t = j["timings_s"]
c = j["constant_delay_margin"]
r = [x for x in j["mean_square_radius"] if x is not None]
m = {k: (">=" if c["details"][k]["cap_hit"] else "") + str(c[k])
     for k in ("internal", "channel", "both")}
print(f"cd {t['constant_delay_margin']:.2f}s ms {t['mean_square']:.2f}s | "
      f"margins int/ch/both {m['internal']}/{m['channel']}/{m['both']} "
      f"ms {j['mean_square_margin']} proven={j['mean_square_margin_proven']} "
      f"rho0..2 {' '.join(f'{x:.6f}' for x in r[:3])}")
PY
)"
      printf '%-22s %-8s %8s %8.2f  %s\n' "$name" "$path" "$wall" \
        "$(echo "$user + $sys" | bc -l)" "$details"
    done
    wall_of["$name/$path"]="$(printf '%s\n' "${walls[@]}" | sort -g | sed -n "$(((reps + 1) / 2))p")"
  done
done
echo
echo "median wall [s] over $reps runs:"
for key in $(printf '%s\n' "${!wall_of[@]}" | sort); do
  echo "  $key ${wall_of[$key]}"
done
for name in paper_switching scale_ring_64 scale_ring_256; do
  if [[ -n "${wall_of[$name/general]:-}" ]]; then
    echo "  $name general/fast = $(echo "${wall_of[$name/general]} / ${wall_of[$name/fast]}" | bc -l | cut -c1-6)"
  fi
done
echo "load: $(uptime)"
