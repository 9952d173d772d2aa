#!/bin/bash
# ctest docker.compose_swarm: on a private docker daemon, builds the base image (if missing) and the
# skein image, flies the 4-UAV realtime swarm with docker-compose, judges the ground station's
# summary and recording (tests/docker/check_run.py), tears everything down and stops the daemon.
set -euo pipefail

usage() {
  cat <<USAGE
usage: tests/docker/compose_swarm.sh --binaries BUILD_DIR | --from-source  STATE_DIR
  --binaries BUILD_DIR  the image is docker/Dockerfile's runtime-base stage plus BUILD_DIR's
                        skein binaries, stripped (docker/Dockerfile.prebuilt): no compiling in docker
  --from-source         the image is docker/Dockerfile's full multi-stage build (compiles skein)
  STATE_DIR             the daemon's data root lives in STATE_DIR/docker (kept between runs: the base
                        image and the layer cache make the next run fast; delete it for a cold run)
Needs root, docker.io, docker-compose (1.29) and debootstrap.
USAGE
}
BINARIES=
FROM_SOURCE=0
while [ $# -gt 1 ]; do
  case "$1" in
    --binaries) BINARIES=$(realpath "${2:?--binaries needs a build dir}"); shift 2 ;;
    --from-source) FROM_SOURCE=1; shift ;;
    *) usage >&2; exit 2 ;;
  esac
done
case "${1:-}" in -h | --help) usage; exit 0 ;; "" | -*) usage >&2; exit 2 ;; esac
[ -n "$BINARIES" ] || [ "$FROM_SOURCE" -eq 1 ] || { usage >&2; exit 2; }
[ -z "$BINARIES" ] || [ "$FROM_SOURCE" -eq 0 ] || { echo "compose_swarm.sh: --binaries or --from-source, not both" >&2; exit 2; }

HERE=$(cd "$(dirname "$0")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
STATE=$(realpath -m "$1")
ROOT=$STATE/docker
SCENARIO=$REPO/tests/data/realtime_sigma005.yaml  # 4 agents, 400 steps at sigma 0.05 s (as dds.realtime)
AGENTS=4
STEPS=400
IMAGE=skein:test
PROJECT=skeintest$$
WORK=$(mktemp -d /tmp/skein-docker-test.XXXXXX)
export PATH=/usr/bin:/usr/sbin:/bin:/sbin:$PATH  # Debian's docker and docker-compose, not /usr/local/bin's
export COMPOSE_PROJECT_NAME=$PROJECT COMPOSE_FILE=$WORK/docker-compose.yml
RUN_TIMEOUT_S=180

die() { echo "compose_swarm.sh: FAIL: $*" >&2; exit 1; }
for tool in dockerd docker docker-compose debootstrap; do
  command -v "$tool" >/dev/null || die "$tool missing (apt-get install docker.io docker-compose debootstrap)"
done
[ "$(id -u)" -eq 0 ] || die "needs root (dockerd, debootstrap)"

started=0
cleanup() {
  local rc=$?
  set +e
  if [ "$started" -eq 1 ]; then
    [ -f "$COMPOSE_FILE" ] && docker-compose down -v --remove-orphans -t 5 >/dev/null 2>&1
    # Anything of this project compose did not remove (a failed up): containers, then networks.
    docker ps -aq --filter "label=com.docker.compose.project=$PROJECT" | xargs -r docker rm -f >/dev/null
    docker network ls -q --filter "label=com.docker.compose.project=$PROJECT" | xargs -r docker network rm >/dev/null
    docker volume ls -q --filter "label=com.docker.compose.project=$PROJECT" | xargs -r docker volume rm >/dev/null
    "$HERE/dockerd.sh" stop "$ROOT" || rc=1
  fi
  rm -rf "$WORK"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

t_test=$(date +%s)
eval "export $("$HERE/dockerd.sh" start "$ROOT")"
started=1
echo "compose_swarm.sh: private dockerd on $DOCKER_HOST, data root $ROOT/data"

t=$(date +%s)
"$REPO/docker/base-image.sh"
t_base=$(($(date +%s) - t))
t=$(date +%s)
build() { docker build -q "$@" >"$WORK/build.log" 2>&1 || { tail -n 30 "$WORK/build.log" >&2; die "docker build $*"; }; }
if [ "$FROM_SOURCE" -eq 1 ]; then
  # The build stage tagged too, so that the prune below keeps its layers (the compile) cached.
  build --network host -f "$REPO/docker/Dockerfile" --target build -t skein-build:test "$REPO"
  build --network host -f "$REPO/docker/Dockerfile" -t "$IMAGE" "$REPO"
else
  ! ldd "$BINARIES/skein-agent" | grep -q -e libasan -e libubsan || die "$BINARIES is a sanitizer build"
  build --network host -f "$REPO/docker/Dockerfile" --target runtime-base -t skein-runtime-base:test "$REPO"
  mkdir "$WORK/bin"
  for b in skein-agent skein-netem skein-ground skein-pki skein-pki-governance.xml; do
    [ -f "$BINARIES/$b" ] || die "$BINARIES/$b missing: build it first"
  done
  for b in skein-agent skein-netem skein-ground skein-sim skein-analyze skein-crtp skein-cfsim; do
    if [ -f "$BINARIES/$b" ]; then strip --strip-unneeded -o "$WORK/bin/$b" "$BINARIES/$b"; fi
  done
  cp "$BINARIES/skein-pki" "$BINARIES/skein-pki-governance.xml" "$WORK/bin/"
  build -f "$REPO/docker/Dockerfile.prebuilt" --build-arg RUNTIME_BASE=skein-runtime-base:test -t "$IMAGE" "$WORK/bin"
fi
t_build=$(($(date +%s) - t))
size=$(docker image inspect -f '{{.Size}}' "$IMAGE")
# Images of earlier builds, now untagged: only the current images (and so their layers) are kept.
docker image prune -f >/dev/null

# As the DDS tests: SKEIN_TEST_SECURITY=off runs the swarm with security off (no pki service).
qos=qos_udp.yaml
if [ "${SKEIN_TEST_SECURITY:-on}" = off ]; then
  qos=$WORK/qos_udp_insecure.yaml
  sed 's/^  enabled: true /  enabled: false/' "$REPO/config/qos_udp.yaml" >"$qos"
  grep -q '^  enabled: false' "$qos" || die "no 'security: enabled: true' to turn off in config/qos_udp.yaml"
fi
"$REPO/docker/compose-swarm.py" --config "$SCENARIO" --agents "$AGENTS" --qos "$qos" --image "$IMAGE" -o "$COMPOSE_FILE"
docker-compose config -q || die "docker-compose rejects the generated file"

up_ns=$(date +%s%N)
t=$(date +%s)
docker-compose up -d --no-build --quiet-pull 2>"$WORK/up.log" || { cat "$WORK/up.log" >&2; die "compose up failed"; }
ground=$(docker-compose ps -q ground)
[ -n "$ground" ] || die "no ground container"
# Every service ends on its own at the end of the mission.
for svc in $(docker-compose config --services); do
  cid=$(docker-compose ps -q "$svc")
  code=$(timeout "$RUN_TIMEOUT_S" docker wait "$cid") || {
    docker-compose logs --tail 30 >&2
    die "$svc still running after ${RUN_TIMEOUT_S} s"
  }
  [ "$code" = 0 ] || { docker-compose logs --tail 30 "$svc" >&2; die "$svc exited $code"; }
done
t_run=$(($(date +%s) - t))

started_ns=$(date -d "$(docker inspect -f '{{.State.StartedAt}}' "$ground")" +%s%N)
echo "compose_swarm.sh: ground container running $(((started_ns - up_ns) / 1000000)) ms after compose up"
docker logs "$ground" >"$WORK/summary.out" 2>"$WORK/ground.err"
docker cp "$ground:/var/lib/skein/recordings" "$WORK/recordings"
/usr/bin/python3 "$HERE/check_run.py" --summary "$WORK/summary.out" --recordings "$WORK/recordings" \
  --agents "$AGENTS" --steps "$STEPS" --up-ns "$up_ns" || { tail -n 20 "$WORK/ground.err" >&2; exit 1; }

echo "compose_swarm.sh: security ${SKEIN_TEST_SECURITY:-on}; image $([ "$FROM_SOURCE" -eq 1 ] && echo "from source" || echo "from $BINARIES"):" \
  "base image ${t_base} s, image build ${t_build} s, runtime image $((size / 1000000)) MB," \
  "compose up to all exited ${t_run} s, test so far $(($(date +%s) - t_test)) s"
