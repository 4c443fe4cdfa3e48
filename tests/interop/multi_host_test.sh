#!/usr/bin/env bash
# ctest Interop.MultiHost{Peers,DiscoveryServer}: launch_scripts/multi_host.sh MODE runs the robot's
# share (scene_source, perception) and the workstation's (affordance_hierarchy, hypothesis_fusion,
# monitor) in two network namespaces joined by a veth pair, with the committed host environment
# files. Passes when the workstation's monitor saw the robot's primitives cross the veth and the
# affordances the workstation's hierarchy computed from them. Skips (77) without ip netns rights.
# Usage: multi_host_test.sh MODE BUILD_DIR
set -euo pipefail
mode="$1"; build="$2"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
if [[ $(id -u) -ne 0 ]] || ! ip netns add "afford-probe-$$" 2>/dev/null; then
  echo "SKIP: network namespaces need root and CAP_SYS_ADMIN (ip netns add failed)"; exit 77
fi
ip netns del "afford-probe-$$"
rm -f "$build/hosts/workstation/monitor.json"
AFFORD_BUILD_DIR="$build" AFFORD_SECONDS="${AFFORD_SECONDS:-25}" "$root/launch_scripts/multi_host.sh" "$mode"
/usr/bin/python3 - "$build/hosts/workstation/monitor.json" <<'PY'
import json, sys
summary = json.load(open(sys.argv[1]))
counts = {k: summary.get(k, {}).get("received", 0) for k in ("points", "primitives", "affordances", "status")}
print("[multi_host] the workstation received:", counts)
assert counts["primitives"] > 0, "no /afford/primitives crossed from the robot"
assert counts["affordances"] > 0, "no /afford/affordances from the workstation's hierarchy"
PY
