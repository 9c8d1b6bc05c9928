#!/usr/bin/env bash
# Runs pytest, inside a private network namespace with a multicast route when we can make one
# (root with unshare), so LCM udpm:// tests never touch the host's network. Without one, those
# tests skip and say why. pytest's own exit code is passed on (5 = no tests collected is a failure).
set -uo pipefail
py=$1; shift
args=(-m pytest tests/python -q -ra "$@")
if [ "$(id -u)" -eq 0 ] && command -v unshare >/dev/null && unshare -n true 2>/dev/null; then
  exec unshare -n bash -c 'ip link set lo up && ip link set lo multicast on &&
    ip route add 224.0.0.0/4 dev lo && SUBGOAL_NETNS=1 exec "$0" "$@"' "$py" "${args[@]}"
fi
echo "run-pytest: no private network namespace here; udpm:// tests will skip"
exec "$py" "${args[@]}"
