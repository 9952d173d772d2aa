#!/usr/bin/env bash
# Runs one libFuzzer target of the fuzz build (cmake --preset fuzz; tests/fuzz/README.md).
#   tests/fuzz/run.sh TARGET [SECONDS] [extra libFuzzer flags...]
# TARGET is scenario, qos, netem_change, sample_check, wire or crtp. New inputs go to
# $BUILD/fuzz/corpus/TARGET (the checked-in seeds in tests/fuzz/corpus/TARGET are only read);
# a crash, leak, timeout or out-of-memory input is written to $BUILD/fuzz/artifacts/TARGET/ and
# the script exits non-zero. BUILD is $SKEIN_FUZZ_BUILD_DIR, else build-fuzz in the source tree.
# Parallel workers: add -fork=N (or -jobs=N -workers=N).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
src="$(cd "$here/../.." && pwd)"
if [[ $# -lt 1 ]]; then
  echo "usage: $0 TARGET [SECONDS] [libFuzzer flags...]" >&2
  exit 2
fi
target="$1"
seconds="${2:-30}"
shift $(( $# >= 2 ? 2 : 1 ))
build="${SKEIN_FUZZ_BUILD_DIR:-$src/build-fuzz}"
bin="$build/fuzz-$target"
if [[ ! -x "$bin" ]]; then
  echo "$0: no $bin (cmake --preset fuzz && cmake --build --preset fuzz)" >&2
  exit 2
fi
seeds="$here/corpus/$target"
work="$build/fuzz/corpus/$target"
artifacts="$build/fuzz/artifacts/$target"
mkdir -p "$work" "$artifacts"
# Leaks fail the run (libFuzzer checks after each input that allocated more than it freed);
# UBSan findings abort (the build uses -fno-sanitize-recover) and print their stack.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# -timeout: one input may take at most 10 s; -rss_limit_mb also caps single allocations
# (malloc_limit_mb defaults to it), so a length field that asks for gigabytes is a finding.
exec "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -error_exitcode=77 \
  -timeout_exitcode=78 -max_len=4096 -print_final_stats=1 -artifact_prefix="$artifacts/" \
  "$@" "$work" "$seeds"
