#!/usr/bin/env bash
# Two hosts simulated on this machine with network namespaces joined by a veth pair: "robot"
# (10.231.0.1) and "workstation" (10.231.0.2), each running its share of the pipeline with
# run_host.sh and the environment files of hosts/MODE/. Nothing crosses but the veth: the
# participant profiles used (cross_host, discovery_client) are UDP-only.
#
#   sudo ./launch_scripts/multi_host.sh peers    # unicast initial peers
#   sudo ./launch_scripts/multi_host.sh server   # a discovery server on the robot
#
# Needs root (ip netns). Creates exactly two namespaces and one veth pair named after this
# process, touches no other interface, and removes them on exit, however it exits; it runs for
# AFFORD_SECONDS (default 30, at most 600). The workstation's monitor summary is left in
# build/hosts/workstation/monitor.json. Needs a built tree (./launch_scripts/setup.sh).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode="${1:-peers}"
[[ -d "$root/launch_scripts/hosts/$mode" ]] || { echo "[multi_host] mode '$mode': expected peers or server" >&2; exit 2; }
seconds="${AFFORD_SECONDS:-30}"
(( seconds > 0 && seconds <= 600 )) || { echo "[multi_host] AFFORD_SECONDS=$seconds: expected 1..600" >&2; exit 2; }
[[ $(id -u) -eq 0 ]] || { echo "[multi_host] needs root for ip netns (run with sudo)" >&2; exit 2; }
out="${AFFORD_BUILD_DIR:-$root/build}/hosts"
robot="afford-$$-robot"; workstation="afford-$$-ws"
# shellcheck source=netns.sh
source "$root/launch_scripts/netns.sh"
trap 'netns_down "$robot" "$workstation"' EXIT
netns_up "$robot" "$workstation"
echo "[multi_host] namespaces $robot (10.231.0.1) and $workstation (10.231.0.2), mode $mode, $seconds s"

export AFFORD_SECONDS="$seconds"
AFFORD_OUT="$out/robot" ip netns exec "$robot" "$root/launch_scripts/run_host.sh" "$root/launch_scripts/hosts/$mode/robot.env" &
robot_pid=$!
AFFORD_OUT="$out/workstation" ip netns exec "$workstation" "$root/launch_scripts/run_host.sh" \
  "$root/launch_scripts/hosts/$mode/workstation.env"
wait "$robot_pid" || true
echo "[multi_host] the workstation's monitor: $out/workstation/monitor.json"
