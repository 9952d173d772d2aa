#!/bin/bash
# Builds the Debian 12 (bookworm) base image of docker/Dockerfile from nothing but the Debian
# archive: debootstrap --variant=minbase, then docker import. Skips if the image already exists.
set -euo pipefail

IMAGE=skein/bookworm-base
MIRROR=http://deb.debian.org/debian
SUITE=bookworm

usage() {
  cat <<USAGE
usage: docker/base-image.sh [--image NAME] [--mirror URL] [--force]
  Builds NAME (default $IMAGE) with debootstrap --variant=minbase $SUITE DIR $MIRROR and
  docker import, once: an existing NAME is kept unless --force. Needs root (debootstrap) and a
  docker daemon (DOCKER_HOST is honoured). Then: docker build --network host -f docker/Dockerfile .
  --image NAME  image to create (docker/Dockerfile's default BASE is $IMAGE)
  --mirror URL  Debian mirror for debootstrap and for the image's apt sources
  --force       rebuild even if NAME exists
USAGE
}

force=0
while [ $# -gt 0 ]; do
  case "$1" in
    --image) IMAGE=${2:?--image needs a name}; shift 2 ;;
    --mirror) MIRROR=${2:?--mirror needs a URL}; shift 2 ;;
    --force) force=1; shift ;;
    -h | --help) usage; exit 0 ;;
    *) echo "base-image.sh: unknown argument: $1" >&2; usage >&2; exit 2 ;;
  esac
done

die() { echo "base-image.sh: $*" >&2; exit 1; }
# /usr/bin first: the docker client another package put in /usr/local/bin may not talk to this daemon.
DOCKER=$(PATH=/usr/bin:/usr/sbin:$PATH command -v docker) || die "no docker client (apt-get install docker.io)"
command -v debootstrap >/dev/null || die "no debootstrap (apt-get install debootstrap)"
[ "$(id -u)" -eq 0 ] || die "debootstrap needs root"
"$DOCKER" version >/dev/null || die "no docker daemon at ${DOCKER_HOST:-the default socket}"

if [ "$force" -eq 0 ] && "$DOCKER" image inspect "$IMAGE" >/dev/null 2>&1; then
  echo "base-image.sh: $IMAGE exists; nothing to do (--force rebuilds it)"
  exit 0
fi

dir=$(mktemp -d /tmp/skein-bookworm-rootfs.XXXXXX)
cleanup() { rm -rf --one-file-system "$dir"; }
trap cleanup EXIT
echo "base-image.sh: debootstrap --variant=minbase $SUITE $dir $MIRROR"
debootstrap --variant=minbase "$SUITE" "$dir" "$MIRROR" >"$dir.log" 2>&1 ||
  { tail -n 20 "$dir.log" >&2; rm -f "$dir.log"; die "debootstrap failed"; }
rm -f "$dir.log"
# The image's apt sources: the release, its updates and the security archive (debootstrap writes
# only the first).
security=${MIRROR%/debian}/debian-security
[ "$security" != "$MIRROR/debian-security" ] || security=http://deb.debian.org/debian-security
cat >"$dir/etc/apt/sources.list" <<SOURCES
deb $MIRROR $SUITE main
deb $MIRROR $SUITE-updates main
deb $security $SUITE-security main
SOURCES
# Smaller and quieter: no cached .debs, docs or man pages in any layer built on it.
cat >"$dir/etc/apt/apt.conf.d/90skein-slim" <<'APT'
APT::Install-Recommends "false";
APT::Install-Suggests "false";
Acquire::Languages "none";
DPkg::Post-Invoke { "rm -rf /var/cache/apt/archives/*.deb /var/cache/apt/*.bin || true"; };
APT
cat >"$dir/etc/dpkg/dpkg.cfg.d/90skein-nodoc" <<'DPKG'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/locale/*
path-exclude /usr/share/info/*
DPKG
rm -rf "$dir"/var/cache/apt/archives/*.deb "$dir"/var/lib/apt/lists/*
tar --numeric-owner -C "$dir" -c . | "$DOCKER" import \
  -c 'ENV LANG=C.UTF-8 DEBIAN_FRONTEND=noninteractive' -c 'CMD ["/bin/bash"]' - "$IMAGE" >/dev/null
echo "base-image.sh: created $IMAGE ($("$DOCKER" image inspect -f '{{.Size}}' "$IMAGE") bytes)"
