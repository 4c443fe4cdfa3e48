# Sourced by multi_host.sh and latency.sh: two simulated hosts on this machine, network namespaces
# joined by a veth pair, 10.231.0.1/24 and 10.231.0.2/24, multicast off (discovery by unicast
# alone, as across routed hosts). Exactly these two namespaces and this pair are created; nothing
# else on the machine is touched. Needs root.
#
#   netns_up A B     create namespaces A and B (names must be free), address and check the pair
#   netns_down A B   stop every process in A and B, remove them (the veth pair goes with them)

netns_up() {
  local a="$1" b="$2" veth="afv$$"
  [[ $(id -u) -eq 0 ]] || { echo "[netns] needs root for ip netns (run with sudo)" >&2; return 2; }
  ip netns add "$a" || return 2
  ip netns add "$b" || { ip netns del "$a"; return 2; }
  ip link add "${veth}a" type veth peer name "${veth}b"
  ip link set "${veth}a" netns "$a"
  ip link set "${veth}b" netns "$b"
  ip -n "$a" addr add 10.231.0.1/24 dev "${veth}a"
  ip -n "$b" addr add 10.231.0.2/24 dev "${veth}b"
  ip -n "$a" link set lo up
  ip -n "$b" link set lo up
  ip -n "$a" link set dev "${veth}a" up multicast off
  ip -n "$b" link set dev "${veth}b" up multicast off
  # Both ends up: the pair carries traffic (LOWER_UP once the peer end is up too).
  ip -n "$a" link show "${veth}a" | grep -q LOWER_UP ||
    { echo "[netns] the veth pair between $a and $b is not up" >&2; return 1; }
}

netns_down() {
  local ns
  for ns in "$@"; do
    ip netns pids "$ns" >/dev/null 2>&1 || continue
    ip netns pids "$ns" | xargs -r kill 2>/dev/null || true
    sleep 0.5
    ip netns pids "$ns" | xargs -r kill -9 2>/dev/null || true
    ip netns del "$ns" 2>/dev/null || true
  done
}
