#!/bin/bash
# Cross-compiles skein-agent for arm64 (cmake/toolchains/aarch64-linux-gnu.cmake, against an arm64
# Debian sysroot made once with debootstrap) and flies a short lockstep mission in which the first
# agents are that arm64 binary under qemu-aarch64-static and netem, the ground station and the
# other agents are this host's x86 build, over UDP on loopback. ctest arm64.qemu_mission.
set -euo pipefail

usage() {
  cat <<USAGE
usage: arm64_qemu.sh --host-build DIR [--work DIR] [--sysroot DIR] [--arm64-agents K] [--steps N]
                     [--qos FILE] [--mirror URL]
  --host-build DIR   this host's built skein (skein-netem, skein-ground, skein-agent)
  --work DIR         the cross build and the mission's files (default: DIR/arm64)
  --sysroot DIR      arm64 sysroot, made there with debootstrap if missing
                     (default: DIR/packaging_cache/arm64-sysroot)
  --arm64-agents K   agents 1..K run the arm64 binary, the rest the host's (default 2 of 4)
  --steps N          mission steps (default 200)
  --qos FILE         DDS settings (default: config/qos_udp.yaml with security off)
  --mirror URL       Debian mirror (default: http://deb.debian.org/debian)
Needs root (debootstrap), debootstrap, g++-aarch64-linux-gnu, qemu-user-static, fastddsgen.
Exit 0 if the mission completed with every arm64 agent's steps and equals skein-sim bit for bit,
1 on failure, 77 if skipped.
USAGE
}

HOST_BUILD="" WORK="" SYSROOT="" ARM_AGENTS=2 STEPS=200 QOS="" MIRROR=http://deb.debian.org/debian
while [[ $# -gt 0 ]]; do
  case "$1" in
    --host-build) HOST_BUILD=$2; shift 2 ;;
    --work) WORK=$2; shift 2 ;;
    --sysroot) SYSROOT=$2; shift 2 ;;
    --arm64-agents) ARM_AGENTS=$2; shift 2 ;;
    --steps) STEPS=$2; shift 2 ;;
    --qos) QOS=$2; shift 2 ;;
    --mirror) MIRROR=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "arm64_qemu.sh: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
[[ -n "$HOST_BUILD" ]] || { echo "arm64_qemu.sh: --host-build is required" >&2; usage >&2; exit 2; }
[[ "$ARM_AGENTS" =~ ^[1-4]$ ]] || { echo "arm64_qemu.sh: --arm64-agents must be 1..4" >&2; exit 2; }
[[ "$STEPS" =~ ^[1-9][0-9]*$ ]] || { echo "arm64_qemu.sh: --steps must be a positive integer" >&2; exit 2; }
HOST_BUILD=$(cd "$HOST_BUILD" && pwd)
WORK=${WORK:-$HOST_BUILD/arm64}
SYSROOT=${SYSROOT:-$HOST_BUILD/packaging_cache/arm64-sysroot}
SRC=$(cd "$(dirname "$0")/../.." && pwd)

skip() { echo "arm64_qemu.sh: SKIPPED: $*" >&2; exit 77; }
fail() { echo "arm64_qemu.sh: FAILED: $*" >&2; exit 1; }
for tool in aarch64-linux-gnu-g++ qemu-aarch64-static debootstrap dpkg-deb cmake ninja; do
  command -v "$tool" >/dev/null ||
    skip "$tool not found (apt-get install g++-aarch64-linux-gnu qemu-user-static debootstrap)"
done
for b in skein-netem skein-ground skein-agent; do
  [[ -x "$HOST_BUILD/$b" ]] || fail "$HOST_BUILD/$b not built"
done
START=$(date +%s)
phase() { echo "== [$(( $(date +%s) - START )) s] $*"; }

# --- The arm64 sysroot: debootstrap's first stage (no arm64 code runs), then every .deb unpacked --
# The -dev packages skein's CMakeLists finds (all of them, not only skein-agent's: it configures
# the whole project) plus libstdc++ for the target.
PACKAGES=libfastrtps-dev,libyaml-cpp-dev,libspdlog-dev,libgtest-dev,libsqlite3-dev,libusb-1.0-0-dev,libstdc++-12-dev,libeigen3-dev,libcli11-dev,nlohmann-json3-dev
# Absolute paths would point into the host's root: symlinks (libm.so -> /lib/.../libm.so.6) are
# made relative, and Debian's CMake package files, which name "/usr/..." literally, name the
# sysroot's /usr instead.
fix_sysroot() {
  local link target
  while IFS= read -r -d '' link; do
    target=$(readlink "$link")
    if [[ -e "$SYSROOT$target" ]]; then ln -sfnr "$SYSROOT$target" "$link"; fi
  done < <(find "$SYSROOT" -xdev -type l -lname '/*' -print0)
  find "$SYSROOT/usr/lib/aarch64-linux-gnu/cmake" "$SYSROOT/usr/share/cmake" "$SYSROOT/usr/lib/cmake" \
    -name '*.cmake' -type f -print0 2>/dev/null | xargs -0 -r sed -i "s|\"/usr/|\"$SYSROOT/usr/|g"
}
if [[ ! -f "$SYSROOT/.skein-sysroot" || $(cat "$SYSROOT/.skein-sysroot") != "$PACKAGES" ]]; then
  [[ $(id -u) -eq 0 ]] || skip "making the sysroot needs root (debootstrap)"
  phase "debootstrap --arch=arm64 --foreign (cold: the sysroot)"
  rm -rf "$SYSROOT"
  mkdir -p "$(dirname "$SYSROOT")"
  debootstrap --arch=arm64 --foreign --variant=minbase --include="$PACKAGES" bookworm "$SYSROOT" \
    "$MIRROR" >"$SYSROOT.log" 2>&1 || { tail -n 20 "$SYSROOT.log" >&2; fail "debootstrap arm64"; }
  for deb in "$SYSROOT"/var/cache/apt/archives/*.deb; do dpkg-deb -x "$deb" "$SYSROOT"; done
  fix_sysroot
  echo "$PACKAGES" >"$SYSROOT/.skein-sysroot"
fi
[[ -f "$SYSROOT/usr/lib/aarch64-linux-gnu/libfastrtps.so" ]] || fail "no arm64 libfastrtps in $SYSROOT"

# --- The cross build of skein-agent (incremental after the first run) ----------------------------
phase "cross build skein-agent for arm64"
mkdir -p "$WORK"
LAUNCHER=()
command -v ccache >/dev/null && LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
if [[ ! -f "$WORK/build/build.ninja" ]]; then
  cmake -S "$SRC" -B "$WORK/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_TOOLCHAIN_FILE="$SRC/cmake/toolchains/aarch64-linux-gnu.cmake" \
    -DSKEIN_ARM64_SYSROOT="$SYSROOT" -DSKEIN_BUILD_BENCHMARKS=OFF "${LAUNCHER[@]}" \
    >"$WORK/configure.log" 2>&1 || { tail -n 30 "$WORK/configure.log" >&2; fail "cmake configure (arm64)"; }
fi
ninja -C "$WORK/build" skein-agent >"$WORK/build.log" 2>&1 ||
  { tail -n 30 "$WORK/build.log" >&2; fail "ninja skein-agent (arm64)"; }
ARM_AGENT="$WORK/build/skein-agent"
head -c 20 "$ARM_AGENT" | od -An -tx1 | tr -d ' \n' | grep -q '^7f454c460201' || fail "not an ELF64"
# e_machine (bytes 18-19) 0xb7 = EM_AARCH64.
[[ $(od -An -tx1 -j18 -N2 "$ARM_AGENT" | tr -d ' \n') == b700 ]] || fail "$ARM_AGENT is not aarch64"
# qemu 7.2 fails IP_MULTICAST_IF, which Fast DDS sets on every UDP output socket: without this
# shim the emulated agent sends nothing unicast (tests/packaging/qemu_multicast_if_shim.c).
SHIM="$WORK/qemu_multicast_if_shim.so"
aarch64-linux-gnu-gcc -O2 -Wall -Wextra -Werror -shared -fPIC -o "$SHIM" \
  "$SRC/tests/packaging/qemu_multicast_if_shim.c" -ldl || fail "cannot cross-compile the qemu shim"
QEMU=(qemu-aarch64-static -L "$SYSROOT" -E "LD_PRELOAD=$SHIM")
"${QEMU[@]}" "$ARM_AGENT" --help >/dev/null || fail "the arm64 skein-agent does not start under qemu"

# --- The mission ----------------------------------------------------------------------------------
M="$WORK/mission"
rm -rf "$M" && mkdir -p "$M"
DOMAIN=$(( 150 + RANDOM % 80 ))
SCENARIO="$SRC/config/paper_switching_tau2.yaml"
if [[ -z "$QOS" ]]; then
  QOS="$M/qos.yaml"
  sed -e 's/enabled: true/enabled: false/' "$SRC/config/qos_udp.yaml" >"$QOS"
fi
phase "mission: agents 1..$ARM_AGENTS arm64 under qemu, the rest x86 (lockstep, $STEPS steps, domain $DOMAIN)"
PIDS=()
cleanup() { for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT
COMMON=(--config "$SCENARIO" --qos "$QOS" --domain "$DOMAIN" --log-level warn)
# Emulated start-up is slow (qemu translates Fast DDS's code on first use): longer start-up waits.
"$HOST_BUILD/skein-netem" "${COMMON[@]}" --startup-timeout 240 --stats-json "$M/netem.json" \
  2>"$M/netem.err" &
PIDS+=($!)
for i in 1 2 3 4; do
  if [[ $i -le $ARM_AGENTS ]]; then agent=("${QEMU[@]}" "$ARM_AGENT"); else agent=("$HOST_BUILD/skein-agent"); fi
  "${agent[@]}" "${COMMON[@]}" --id "$i" --mission-timeout 240 --stats-json "$M/agent$i.json" 2>"$M/agent$i.err" &
  PIDS+=($!)
done
rc=0
"$HOST_BUILD/skein-ground" "${COMMON[@]}" --steps "$STEPS" --db "$M/mission.db" --json \
  --stats-json "$M/ground.json" --match-timeout 240 --timeout 600 >"$M/summary.json" 2>"$M/ground.err" || rc=$?
for p in "${PIDS[@]}"; do wait "$p" || rc=$(( rc == 0 ? 1 : rc )); done
PIDS=()
if [[ $rc -ne 0 ]]; then tail -n 5 "$M"/*.err >&2; fail "a process of the mission failed (exit $rc)"; fi
/usr/bin/python3 "$SRC/tests/packaging/check_summary.py" "$M/summary.json" --agents 4 \
  --steps "$STEPS" --ground-stats "$M/ground.json" --agent-stats "$M"/agent{1..4}.json || fail "the mission's results"
# Lockstep is a pure function of the scenario, and skein builds with -ffp-contract=off (no fused
# multiply-add on aarch64 either): the mixed run must equal the host's skein-sim bit for bit.
"$HOST_BUILD/skein-ground" export --db "$M/mission.db" --out "$M/recorded" >/dev/null 2>&1 || fail "export"
"$HOST_BUILD/skein-sim" --config "$SCENARIO" --steps "$STEPS" --out "$M/sim" >/dev/null 2>&1 || fail "skein-sim"
/usr/bin/python3 - "$M/recorded/states.csv" "$M/sim/states.csv" <<'PY' || fail "the arm64 agents' states differ from skein-sim's"
import csv
import sys

def rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return sorted(csv.DictReader(f), key=lambda r: (int(r["step"]), int(r["agent"])))

cols = ["step", "agent", "x", "y", "z", "vx", "vy", "vz"]
got, want = rows(sys.argv[1]), rows(sys.argv[2])
diff = [(a, b) for a, b in zip(got, want) if [a[c] for c in cols] != [b[c] for c in cols]]
if len(got) != len(want) or diff:
    print(f"{len(got)} recorded, {len(want)} simulated states; first difference: {diff[:1]}", file=sys.stderr)
    sys.exit(1)
print(f"all {len(got)} states equal skein-sim's, digit for digit")
PY
phase "arm64 mission completed: agents 1..$ARM_AGENTS ran on aarch64 (qemu), equal to skein-sim bit for bit"
