#!/bin/bash
# ctest package.deb: builds the skein .deb with cpack, installs it with dpkg -i + apt-get -f install
# into a Debian bookworm minbase chroot (debootstrap, cached as a tarball), checks the package and
# its units (systemd-analyze verify inside the chroot), flies a short mission with the installed binaries and
# configs as the package's system user, and purges it again.
set -euo pipefail

usage() {
  cat <<USAGE
usage: deb_chroot.sh --build-dir DIR [--work DIR] [--cache DIR] [--mirror URL] [--keep]
  --build-dir DIR  a built skein build dir (cpack runs there)
  --work DIR       scratch dir, emptied first (default: DIR/packaging_test)
  --cache DIR      where the chroot tarball and downloaded .debs are kept between runs
                   (default: DIR/packaging_cache; delete it for a cold run)
  --mirror URL     Debian mirror for debootstrap (default: http://deb.debian.org/debian)
  --keep           leave the unpacked chroot in the work dir
Needs root, debootstrap, unshare (util-linux), dpkg-deb and network access to the mirror.
Exit 0 if every check passed, 1 on a failed check, 77 (skipped) if a prerequisite is missing.
USAGE
}

BUILD="" WORK="" CACHE="" MIRROR=http://deb.debian.org/debian KEEP=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) BUILD=$2; shift 2 ;;
    --work) WORK=$2; shift 2 ;;
    --cache) CACHE=$2; shift 2 ;;
    --mirror) MIRROR=$2; shift 2 ;;
    --keep) KEEP=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "deb_chroot.sh: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
[[ -n "$BUILD" ]] || { echo "deb_chroot.sh: --build-dir is required" >&2; usage >&2; exit 2; }
BUILD=$(cd "$BUILD" && pwd)
WORK=${WORK:-$BUILD/packaging_test}
CACHE=${CACHE:-$BUILD/packaging_cache}
HERE=$(cd "$(dirname "$0")" && pwd)

skip() { echo "deb_chroot.sh: SKIPPED: $*" >&2; exit 77; }
fail() { echo "deb_chroot.sh: FAILED: $*" >&2; exit 1; }
[[ $(id -u) -eq 0 ]] || skip "needs root (chroot, dpkg inside it)"
for tool in debootstrap unshare chroot dpkg-deb cpack; do
  command -v "$tool" >/dev/null || skip "$tool not found (apt-get install debootstrap)"
done
START=$(date +%s)
phase() { echo "== [$(( $(date +%s) - START )) s] $*"; }

rm -rf "$WORK"
mkdir -p "$WORK" "$CACHE/archives/partial"

# --- The package ---------------------------------------------------------------------------------
phase "cpack -G DEB"
(cd "$BUILD" && cpack -G DEB -B "$WORK/cpack" >"$WORK/cpack.log" 2>&1) ||
  { tail -n 30 "$WORK/cpack.log" >&2; fail "cpack"; }
DEB=$(ls "$WORK"/cpack/skein_*.deb)
[[ $(wc -w <<<"$DEB") -eq 1 ]] || fail "expected one skein_*.deb, found: $DEB"
echo "package: $(basename "$DEB"), $(du -h "$DEB" | cut -f1)"
INFO=$(dpkg-deb -I "$DEB")
CONTENTS=$(dpkg-deb -c "$DEB" | awk '{print $6}')
grep -q '^ Depends:.*libfastrtps2\.9' <<<"$INFO" || fail "Depends lacks libfastrtps2.9 (shlibdeps): $INFO"
grep -q '^ Depends:.*adduser' <<<"$INFO" || fail "Depends lacks adduser"
for f in ./usr/bin/skein-agent ./usr/bin/skein-netem ./usr/bin/skein-ground ./usr/bin/skein-pki \
  ./etc/skein/qos.yaml ./etc/skein/qos_udp.yaml ./etc/skein/qos_discovery_server.yaml \
  ./etc/skein/paper_switching_tau2.yaml ./etc/skein/skein.env ./etc/skein/host.yaml \
  ./lib/systemd/system/skein-agent@.service ./lib/systemd/system/skein-netem.service \
  ./lib/systemd/system/skein-ground.service; do
  grep -qxF "$f" <<<"$CONTENTS" || fail "the package lacks $f"
done
CONTROL=$(dpkg-deb --ctrl-tarfile "$DEB" | tar -t)
for f in ./conffiles ./postinst ./prerm ./postrm; do
  grep -qxF "$f" <<<"$CONTROL" || fail "the package's control lacks $f"
done

# --- The chroot: debootstrap once, then a fresh copy from the tarball every run -------------------
TARBALL="$CACHE/bookworm-minbase.tar"
if [[ ! -f "$TARBALL" ]]; then
  phase "debootstrap --variant=minbase --include=systemd bookworm (cold cache)"
  rm -rf "$CACHE/root.tmp"
  # systemd: as on a companion computer, and for systemd-analyze verify of the installed units.
  debootstrap --variant=minbase --include=systemd bookworm "$CACHE/root.tmp" "$MIRROR" >"$WORK/debootstrap.log" 2>&1 ||
    { tail -n 20 "$WORK/debootstrap.log" >&2; fail "debootstrap (network?)"; }
  # The package lists too, so that a cached run needs no `apt-get update` unless they went stale.
  cp /etc/resolv.conf "$CACHE/root.tmp/etc/resolv.conf"
  chroot "$CACHE/root.tmp" apt-get update >>"$WORK/debootstrap.log" 2>&1 || fail "apt-get update"
  chroot "$CACHE/root.tmp" apt-get clean
  tar -C "$CACHE/root.tmp" -cf "$TARBALL.tmp" . && mv "$TARBALL.tmp" "$TARBALL"
  rm -rf "$CACHE/root.tmp"
fi
phase "unpack the chroot"
ROOT="$WORK/root"
mkdir -p "$ROOT"
tar -C "$ROOT" -xf "$TARBALL"
cp /etc/resolv.conf "$ROOT/etc/resolv.conf"
cp "$DEB" "$ROOT/tmp/skein.deb"
cp "$HERE/in_chroot.sh" "$ROOT/tmp/in_chroot.sh"
# A DDS domain of its own (tests on this host run at the same time), UDP on loopback.
DOMAIN=$(( 150 + RANDOM % 80 ))

# in_chroot PHASE: runs /tmp/in_chroot.sh PHASE inside the chroot, in private mount and PID
# namespaces: /proc, /dev/shm and the .deb cache are mounted there only and vanish with it, as do
# any processes left.
in_chroot() {
  # shellcheck disable=SC2016  # expanded by the inner bash
  unshare --mount --propagation private --pid --fork --kill-child -- /bin/bash -c '
    set -e
    R=$1; C=$2; shift 2
    mount -t proc proc "$R/proc"
    mkdir -p "$R/dev/shm" && mount -t tmpfs -o mode=1777 tmpfs "$R/dev/shm"
    mount --bind "$C/archives" "$R/var/cache/apt/archives"
    exec chroot "$R" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root \
      /bin/bash /tmp/in_chroot.sh "$@"' _ "$ROOT" "$CACHE" "$@"
}

phase "dpkg -i + apt-get -f install"
in_chroot install || fail "install in the chroot"

phase "systemd-analyze verify (the installed units, binaries present)"
in_chroot verify || fail "systemd-analyze verify"

phase "a mission with the installed package (lockstep, UDP, domain $DOMAIN)"
in_chroot mission "$DOMAIN" || fail "mission in the chroot"
MD="$ROOT/tmp/mission"
/usr/bin/python3 "$HERE/check_summary.py" "$MD/summary.json" --agents 4 --steps 200 \
  --ground-stats "$MD/ground.json" --agent-stats "$MD"/agent{1..4}.json || fail "the mission's results"

phase "apt-get purge"
in_chroot purge || fail "purge in the chroot"

if [[ $KEEP -eq 0 ]]; then rm -rf "$ROOT"; fi
phase "package.deb: every check passed"
