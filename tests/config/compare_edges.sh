#!/usr/bin/env bash
# compare_edges.sh CMD_A... -- CMD_B...: runs both commands and fails unless each prints a
# non-empty edge list and the two lists are identical, line for line (same edges, same order).
# The topology.peer_numpy_* tests run skein_print_edges (the C++ loader and generators) as A and
# bench/peer_numpy.py --print-edges (the Python implementation) as B.
set -euo pipefail

a=()
while [[ $# -gt 0 && "$1" != "--" ]]; do
  a+=("$1")
  shift
done
if [[ $# -lt 2 || ${#a[@]} -eq 0 ]]; then
  echo "usage: compare_edges.sh CMD_A... -- CMD_B..." >&2
  exit 2
fi
shift

out_a="$("${a[@]}")"
out_b="$("$@")"
if [[ -z "$out_a" || -z "$out_b" ]]; then
  echo "compare_edges.sh: a command printed no edges" >&2
  exit 1
fi
if [[ "$out_a" != "$out_b" ]]; then
  echo "compare_edges.sh: the edge lists differ (< ${a[0]##*/}, > ${1##*/} ${2##*/}):" >&2
  diff <(printf '%s\n' "$out_a") <(printf '%s\n' "$out_b") | head -n 20 >&2 || true
  exit 1
fi
echo "identical: $(printf '%s\n' "$out_a" | wc -l) edges"
