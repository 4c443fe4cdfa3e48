#!/usr/bin/env bash
# Runs one host's share of a multi-host afford deployment, as that host's environment file says:
# which components run here and how participants on different hosts find each other.
#
#   ./launch_scripts/run_host.sh launch_scripts/hosts/peers/robot.env        (on the robot)
#   ./launch_scripts/run_host.sh launch_scripts/hosts/peers/workstation.env  (on the workstation)
#
# Discovery, set by AFFORD_DISCOVERY in the file:
#   peers   every host lists every host, itself included, in AFFORD_PEERS="ip,ip:port,..." (unicast
#           initial peers, participant profile cross_host); no multicast needed, nothing else to run.
#   server  one host runs a Fast DDS discovery server (AFFORD_RUN_DISCOVERY_SERVER=1, listening on
#           AFFORD_HOST_ADDRESS:AFFORD_DISCOVERY_PORT); every host points ROS_DISCOVERY_SERVER at it
#           (profile discovery_client). ROS 2 nodes started with the same ROS_DISCOVERY_SERVER join.
#
# Other variables of the file (or the environment): AFFORD_COMPONENTS (e.g. "scene_source
# perception"; names as afford_<name>, plus "monitor"), ROS_DOMAIN_ID (42), AFFORD_SECONDS (how long
# to run; 0 = until Ctrl-C), AFFORD_BASE_POSE, AFFORD_SCENE, AFFORD_MAP_DIR (stability maps,
# default build/maps), AFFORD_ARGS_<component> (extra options of one component), AFFORD_OUT
# (logs, default build/hosts/<file name>). Needs a built tree (./launch_scripts/setup.sh).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
env_file="${1:?usage: run_host.sh HOST_ENV_FILE}"
[[ -f "$env_file" ]] || { echo "[host] $env_file: no such environment file" >&2; exit 2; }
# shellcheck disable=SC1090
set -a; source "$env_file"; set +a
name="$(basename "$env_file" .env)"
bin="${AFFORD_BUILD_DIR:-$root/build}/bin"
out="${AFFORD_OUT:-${AFFORD_BUILD_DIR:-$root/build}/hosts/$name}"
maps="${AFFORD_MAP_DIR:-${AFFORD_BUILD_DIR:-$root/build}/maps}"
mkdir -p "$out"
export AFFORD_QOS_FILE="${AFFORD_QOS_FILE:-$root/qos/afford_qos.xml}"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
seconds="${AFFORD_SECONDS:-0}"
read -r -a base_pose <<<"${AFFORD_BASE_POSE:-0.62 0 0 0 0 0 1}"
log() { printf '[host %s] %s\n' "$name" "$*"; }

case "${AFFORD_DISCOVERY:-peers}" in
  peers)
    [[ -n "${AFFORD_PEERS:-}" ]] || { log "$env_file: AFFORD_DISCOVERY=peers needs AFFORD_PEERS=\"ip,...\"" >&2; exit 2; }
    transport=cross_host
    unset ROS_DISCOVERY_SERVER
    log "discovery: unicast initial peers $AFFORD_PEERS" ;;
  server)
    port="${AFFORD_DISCOVERY_PORT:-11811}"
    [[ -n "${ROS_DISCOVERY_SERVER:-}" ]] || { log "$env_file: AFFORD_DISCOVERY=server needs ROS_DISCOVERY_SERVER=\"ip:port\"" >&2; exit 2; }
    transport=discovery_client
    log "discovery: server(s) $ROS_DISCOVERY_SERVER" ;;
  *) log "$env_file: AFFORD_DISCOVERY='${AFFORD_DISCOVERY}' (expected peers or server)" >&2; exit 2 ;;
esac

pids=()
trap 'kill "${pids[@]}" 2>/dev/null || true; wait 2>/dev/null || true' EXIT
if [[ "${AFFORD_RUN_DISCOVERY_SERVER:-0}" == 1 ]]; then
  [[ -n "${AFFORD_HOST_ADDRESS:-}" ]] || { log "$env_file: AFFORD_RUN_DISCOVERY_SERVER=1 needs AFFORD_HOST_ADDRESS" >&2; exit 2; }
  log "discovery server 0 on $AFFORD_HOST_ADDRESS:${AFFORD_DISCOVERY_PORT:-11811} (log: $out/discovery_server.log)"
  fastdds discovery -i 0 -l "$AFFORD_HOST_ADDRESS" -p "${AFFORD_DISCOVERY_PORT:-11811}" >"$out/discovery_server.log" 2>&1 &
  pids+=($!)
  sleep 1
fi

# The options each component needs on its own; AFFORD_ARGS_<component> adds to them.
default_args() {
  case "$1" in
    scene_source) echo "--scene ${AFFORD_SCENE:-valve} --rate ${AFFORD_RATE:-10}" ;;
    reachability) echo "--base-pose ${base_pose[*]} --left-hand-map $maps/left_hand.map --right-hand-map $maps/right_hand.map" ;;
    reach_planner | execution_planning) echo "--base-pose ${base_pose[*]}" ;;
    monitor) echo "--duration $seconds --json $out/monitor.json --quiet" ;;
  esac
}
for component in ${AFFORD_COMPONENTS:?$env_file: AFFORD_COMPONENTS lists no component}; do
  exe="$bin/afford_$component"
  [[ -x "$exe" ]] || { log "afford_$component: not built or not a component (see $bin)" >&2; exit 2; }
  extra_var="AFFORD_ARGS_$component"
  # shellcheck disable=SC2206
  args=(--transport "$transport" $(default_args "$component") ${!extra_var:-})
  log "afford_$component ${args[*]} (log: $out/$component.log)"
  "$exe" "${args[@]}" >"$out/$component.log" 2>&1 &
  pids+=($!)
done

if [[ "$seconds" != 0 ]]; then
  sleep "$seconds"
  log "ran for $seconds s"
else
  log "running; Ctrl-C stops this host's components"
  wait
fi
