#!/usr/bin/env bash
# Runs a command in a network namespace of its own that has only a loopback
# interface, with the multicast route LCM's udpm:// needs on it. Tests run
# this way can reach nothing but 127.0.0.1, and two checkouts testing at
# once never hear each other's LCM traffic. Needs root (or user namespaces);
# where no namespace can be made, the command runs as it is, with a note.
#   scripts/netns-run.sh ctest --test-dir build -j2
set -euo pipefail
# The probe makes a namespace and sets it up as the real one will be, so a
# machine without `ip` or without the right to make one falls back whole.
setup='ip link set lo up && ip route add 224.0.0.0/4 dev lo'
if [[ "${SAMARA_IN_NETNS:-0}" != 1 ]] && unshare -n bash -c "$setup" 2>/dev/null; then
  exec unshare -n env SAMARA_IN_NETNS=1 bash -c "
    $setup || { echo 'netns-run: cannot set up loopback' >&2; exit 1; }
    exec \"\$@\"" netns-run "$@"
fi
[[ "${SAMARA_IN_NETNS:-0}" == 1 ]] || echo "netns-run: no network namespace here; running in the host's" >&2
exec "$@"
