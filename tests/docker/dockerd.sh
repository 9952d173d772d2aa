#!/bin/bash
# Starts and stops a private docker daemon for the docker tests: its own data root, exec root, unix
# socket and pidfile, so it never touches another daemon; the host's ip_forward and iptables FORWARD
# policy are saved at start and restored at stop.
set -euo pipefail

usage() {
  cat <<USAGE
usage: tests/docker/dockerd.sh start|stop|env ROOT
  start ROOT  start dockerd with data root ROOT/data (kept: images and layer cache are reused by
              the next start), log ROOT/dockerd.log; prints the DOCKER_HOST to export
  stop ROOT   stop that daemon (by the PID in its pidfile, nothing else) and restore the host's
              net.ipv4.ip_forward and iptables FORWARD policy as they were at start
  env ROOT    print DOCKER_HOST=... of the daemon of ROOT
USAGE
}

die() { echo "dockerd.sh: $*" >&2; exit 1; }
[ $# -eq 2 ] || { usage >&2; exit 2; }
cmd=$1
ROOT=$(realpath -m "$2")
# unix sockets are limited to 108 bytes: the exec root (sockets, netns) is a short path per ROOT.
EXEC=/tmp/skein-dockerd-$(printf '%s' "$ROOT" | md5sum | cut -c1-10)
SOCK=$EXEC/docker.sock
PIDFILE=$EXEC/dockerd.pid
SAVED=$ROOT/host-net.saved
export DOCKER_HOST=unix://$SOCK
export PATH=/usr/bin:/usr/sbin:/bin:/sbin:$PATH  # Debian's docker first, not /usr/local/bin's

forward_policy() { iptables -S FORWARD 2>/dev/null | awk '$1 == "-P" {print $3; exit}'; }

running_pid() {
  [ -f "$PIDFILE" ] || return 1
  local pid
  pid=$(cat "$PIDFILE")
  [ -n "$pid" ] && [ -d "/proc/$pid" ] && grep -q dockerd "/proc/$pid/comm" && echo "$pid"
}

start() {
  [ "$(id -u)" -eq 0 ] || die "dockerd needs root"
  command -v dockerd >/dev/null || die "no dockerd (apt-get install docker.io)"
  if pid=$(running_pid); then
    echo "dockerd.sh: daemon $pid already runs on $SOCK" >&2
    echo "DOCKER_HOST=$DOCKER_HOST"
    return 0
  fi
  mkdir -p "$ROOT/data" "$EXEC"
  [ -f "$SAVED" ] || printf '%s %s\n' "$(sysctl -n net.ipv4.ip_forward)" "$(forward_policy)" >"$SAVED"
  # No default bridge (a host daemon may own docker0): builds use --network host, compose its own
  # network. No iptables rules and no ip_forward: containers only talk to each other on one bridge.
  dockerd --data-root "$ROOT/data" --exec-root "$EXEC" --pidfile "$PIDFILE" -H "$DOCKER_HOST" \
    --bridge none --iptables=false --ip-forward=false >"$ROOT/dockerd.log" 2>&1 &
  for _ in $(seq 1 120); do
    docker version >/dev/null 2>&1 && { echo "DOCKER_HOST=$DOCKER_HOST"; return 0; }
    [ -d "/proc/$!" ] || { tail -n 20 "$ROOT/dockerd.log" >&2; die "dockerd exited"; }
    sleep 0.5
  done
  tail -n 20 "$ROOT/dockerd.log" >&2
  die "dockerd did not answer on $SOCK within 60 s"
}

restore_net() {
  [ -f "$SAVED" ] || return 0
  local fwd policy
  read -r fwd policy <"$SAVED"
  [ "$(sysctl -n net.ipv4.ip_forward)" = "$fwd" ] || sysctl -q -w net.ipv4.ip_forward="$fwd"
  if [ -n "$policy" ] && [ "$(forward_policy)" != "$policy" ]; then iptables -P FORWARD "$policy"; fi
  rm -f "$SAVED"
}

stop() {
  local pid
  if pid=$(running_pid); then
    kill -TERM "$pid"
    for _ in $(seq 1 60); do
      [ -d "/proc/$pid" ] || break
      sleep 0.5
    done
    if [ -d "/proc/$pid" ]; then
      echo "dockerd.sh: dockerd $pid ignored SIGTERM for 30 s; SIGKILL" >&2
      kill -KILL "$pid"
    fi
  fi
  restore_net
  # dockerd leaves its own network namespace (EXEC/netns/default) mounted; nothing else should be.
  awk -v p="$EXEC/netns/" 'index($2, p) == 1 {print $2}' /proc/mounts | while read -r m; do umount "$m"; done
  # Report (not hide) anything else left under our roots.
  if grep -q -e " $ROOT/data" -e " $EXEC" /proc/mounts; then
    echo "dockerd.sh: mounts left behind:" >&2
    grep -e " $ROOT/data" -e " $EXEC" /proc/mounts >&2
    return 1
  fi
  rm -rf "$EXEC"
}

case "$cmd" in
  start) start ;;
  stop) stop ;;
  env) echo "DOCKER_HOST=$DOCKER_HOST" ;;
  -h | --help) usage ;;
  *) usage >&2; exit 2 ;;
esac
