#!/usr/bin/env bash
# Runs a command in a private network namespace with only loopback, multicast routed to it, so
# that every integration test has its own LCM bus (tests run in parallel, nothing leaves the
# host, no host set-up). Needs unshare --net (root, or user namespaces with --map-root-user).
#   tests/integration/in_netns.sh COMMAND [ARGS...]
set -euo pipefail
if [ "${FFRIG_IN_NETNS:-0}" != 1 ]; then
  flags=(--net)
  [ "$(id -u)" -ne 0 ] && flags=(--net --map-root-user)
  exec env FFRIG_IN_NETNS=1 unshare "${flags[@]}" -- "$0" "$@"
fi
ip link set lo up
ip link set lo multicast on
ip route add 224.0.0.0/4 dev lo
exec "$@"
