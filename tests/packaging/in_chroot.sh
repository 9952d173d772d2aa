#!/bin/bash
# Runs inside the package test's chroot (deb_chroot.sh copies it to /tmp): installs /tmp/skein.deb,
# flies a short mission with what it installed, or purges it, checking each step.
set -euo pipefail

usage() { echo "usage: in_chroot.sh install | verify | mission DOMAIN | purge" >&2; }
fail() { echo "in_chroot.sh: FAILED: $*" >&2; exit 1; }
export DEBIAN_FRONTEND=noninteractive
APT_OPTS=(-y -q --no-install-recommends -o Dpkg::Use-Pty=0)

case "${1:-}" in
  install)
    # dpkg alone fails on the missing dependencies; apt-get -f install brings them and finishes.
    dpkg -i /tmp/skein.deb >/tmp/dpkg.log 2>&1 || true
    if ! apt-get -f install "${APT_OPTS[@]}" >/tmp/apt.log 2>&1; then
      # The cached package lists went stale (the mirror moved on): refresh them once.
      apt-get update -q >>/tmp/apt.log 2>&1
      apt-get -f install "${APT_OPTS[@]}" >>/tmp/apt.log 2>&1 || { tail -n 30 /tmp/apt.log >&2; fail "apt-get -f install"; }
    fi
    [[ $(dpkg-query -W -f='${Status}' skein) == "install ok installed" ]] || fail "skein not installed"
    echo "installed: $(dpkg-query -W -f='${Package} ${Version} ${Architecture}' skein); pulled in: $(grep -c '^Setting up' /tmp/apt.log) packages"
    getent passwd skein | grep -q ':/var/lib/skein:' || fail "no system user skein with home /var/lib/skein"
    [[ $(getent passwd skein | cut -d: -f3) -lt 1000 ]] || fail "skein is not a system user"
    [[ $(stat -c %U /var/lib/skein/recordings) == skein ]] || fail "/var/lib/skein/recordings not owned by skein"
    dpkg-query -W -f='${Conffiles}\n' skein | grep -q '/etc/skein/host.yaml' || fail "host.yaml is not a conffile"
    for b in skein-agent skein-netem skein-ground skein-sim skein-analyze; do
      /usr/bin/$b --help >/dev/null || fail "$b --help"
    done
    ;;
  verify)
    # The template as systemd loads an instance of it (skein-agent@3), with the binaries present.
    UNITS=(/lib/systemd/system/skein-agent@3.service /lib/systemd/system/skein-netem.service
      /lib/systemd/system/skein-ground.service)
    systemd-analyze verify --man=no "${UNITS[@]}" >/tmp/verify.log 2>&1 ||
      { cat /tmp/verify.log >&2; fail "systemd-analyze verify"; }
    # It exits 0 on some problems it only prints (an unknown directive is ignored).
    if grep -Ei 'unknown|ignoring|not executable|failed|invalid' /tmp/verify.log; then
      fail "systemd-analyze verify reported problems"
    fi
    for u in skein-agent@3.service skein-netem.service skein-ground.service; do
      grep -q '^Restart=on-failure' "/lib/systemd/system/${u/@3/@}" || fail "$u: no Restart=on-failure"
      systemd-analyze security --offline=yes --no-pager "/lib/systemd/system/${u/@3/@}" \
        2>/dev/null | tail -n 1 | sed "s/^/$u: /" || true
    done
    ;;
  mission)
    DOMAIN=${2:?usage: in_chroot.sh mission DOMAIN}
    M=/tmp/mission
    rm -rf "$M" && mkdir -p "$M" && chown skein:skein "$M"
    SCENARIO=/etc/skein/paper_switching_tau2.yaml
    # The installed qos_udp.yaml with security off (CI runs without the PKI).
    sed -e 's/enabled: true/enabled: false/' /etc/skein/qos_udp.yaml >"$M/qos.yaml"
    grep -q 'enabled: false' "$M/qos.yaml" || fail "could not turn security off in a copy of qos_udp.yaml"
    # Per-host files as on companion computers: agent 1 takes its id from its file; DDS on the
    # interface of the default route (loopback alone has no multicast for discovery).
    IFACE=$(awk '$2 == "00000000" { print $1; exit }' /proc/net/route)
    for i in 1 2 3 4; do
      printf 'id: %d\n' "$i" >"$M/host$i.yaml"
      if [[ -n "$IFACE" ]]; then printf 'interface: %s\n' "$IFACE" >>"$M/host$i.yaml"; fi
    done
    echo "agents' host files: interface ${IFACE:-(none: no default route)}"
    export SKEIN_QOS=$M/qos.yaml
    as_skein() { setpriv --reuid=skein --regid=skein --init-groups -- "$@"; }
    cd "$M"
    # The agent with the installed config waits for a mission, and gives up as documented (exit 1).
    rc=0
    as_skein /usr/bin/skein-agent --id 1 --config "$SCENARIO" --domain "$DOMAIN" \
      --mission-timeout 1 --log-level warn 2>timeout.err || rc=$?
    [[ $rc -eq 1 ]] || { cat timeout.err >&2; fail "agent without a mission: exit $rc, not 1"; }
    grep -q 'mission' timeout.err || fail "agent without a mission did not say so: $(cat timeout.err)"
    # --id and the host file naming different UAVs: refused (exit 2), naming both.
    rc=0
    as_skein /usr/bin/skein-agent --id 2 --host-config "$M/host1.yaml" --config "$SCENARIO" \
      --domain "$DOMAIN" 2>conflict.err || rc=$?
    if [[ $rc -ne 2 ]] || ! grep -q -- '--id 2 conflicts with id: 1' conflict.err; then
      cat conflict.err >&2
      fail "conflicting ids: exit $rc, not 2 with a message naming both"
    fi
    # The mission: netem, four agents (agent 1 from its host file alone), the ground station.
    pids=()
    as_skein /usr/bin/skein-netem --config "$SCENARIO" --domain "$DOMAIN" --log-level warn \
      2>netem.err &
    pids+=($!)
    as_skein /usr/bin/skein-agent --host-config "$M/host1.yaml" --config "$SCENARIO" \
      --domain "$DOMAIN" --stats-json agent1.json --log-level warn 2>agent1.err &
    pids+=($!)
    for i in 2 3 4; do
      as_skein /usr/bin/skein-agent --id "$i" --host-config "$M/host$i.yaml" --config "$SCENARIO" \
        --domain "$DOMAIN" --stats-json "agent$i.json" --log-level warn 2>"agent$i.err" &
      pids+=($!)
    done
    rc=0
    as_skein /usr/bin/skein-ground --config "$SCENARIO" --domain "$DOMAIN" --steps 200 \
      --db /var/lib/skein/recordings/test.db --json --stats-json ground.json --timeout 120 \
      --log-level warn >summary.json 2>ground.err || rc=$?
    for p in "${pids[@]}"; do wait "$p" || rc=$(( rc == 0 ? 1 : rc )); done
    if [[ $rc -ne 0 ]]; then
      tail -n 5 ./*.err >&2
      fail "skein-ground exit $rc"
    fi
    [[ -s /var/lib/skein/recordings/test.db ]] || fail "no recording in /var/lib/skein/recordings"
    ;;
  purge)
    apt-get purge "${APT_OPTS[@]}" skein >/tmp/purge.log 2>&1 || { cat /tmp/purge.log >&2; fail "apt-get purge"; }
    ! getent passwd skein >/dev/null || fail "user skein still there after purge"
    [[ ! -e /etc/skein && ! -e /var/lib/skein && ! -e /usr/bin/skein-agent ]] ||
      fail "files left after purge: $(ls -d /etc/skein /var/lib/skein /usr/bin/skein-agent 2>/dev/null)"
    ;;
  *) usage; exit 2 ;;
esac
