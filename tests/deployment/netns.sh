#!/bin/sh
# Three "hosts" on one machine for the deployment tests: network namespaces joined by veth pairs
# to a bridge that lives in a fourth namespace (the "switch"), so the root namespace is never
# touched. Addresses of their own: 10.80.0.0/24.
#
#   netns.sh up   [PREFIX]   create PREFIX-sw (bridge), PREFIX-ds 10.80.0.1, PREFIX-robot
#                            10.80.0.2, PREFIX-op 10.80.0.3 (PREFIX default pvd)
#   netns.sh down [PREFIX]   delete them (and so their veths); harmless if absent
#
# `lo` is up with multicast in each namespace, as Fast DDS expects of a host. Run as root.
set -eu
cmd=${1:-}
prefix=${2:-pvd}
hosts="ds:10.80.0.1 robot:10.80.0.2 op:10.80.0.3"

down() {
  for ns in "$prefix-ds" "$prefix-robot" "$prefix-op" "$prefix-sw"; do
    if ip netns list | grep -qw "$ns"; then
      # Processes left in a namespace keep nothing alive once it is deleted, but kill them so a
      # crashed run leaves no participant behind.
      for pid in $(ip netns pids "$ns" 2>/dev/null); do kill -9 "$pid" 2>/dev/null || true; done
      ip netns del "$ns"
    fi
  done
}

up() {
  down
  ip netns add "$prefix-sw"
  ip -n "$prefix-sw" link set lo up
  ip -n "$prefix-sw" link add br0 type bridge
  ip -n "$prefix-sw" link set br0 up
  for h in $hosts; do
    name=${h%%:*}
    addr=${h#*:}
    ns="$prefix-$name"
    ip netns add "$ns"
    ip -n "$ns" link set lo multicast on up
    # One veth pair per host: eth0 in the host, the peer on the switch's bridge.
    ip -n "$ns" link add eth0 type veth peer name "p-$name" netns "$prefix-sw"
    ip -n "$prefix-sw" link set "p-$name" master br0 up
    ip -n "$ns" addr add "$addr/24" dev eth0
    ip -n "$ns" link set eth0 multicast on up
    # Multicast (simple discovery, if a profile uses it) goes out of eth0, not lo.
    ip -n "$ns" route add 224.0.0.0/4 dev eth0
  done
}

case "$cmd" in
  up) up ;;
  down) down ;;
  *) echo "usage: $0 up|down [PREFIX]" >&2; exit 2 ;;
esac
