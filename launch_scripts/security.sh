#!/usr/bin/env bash
# DDS Security for afford: a keystore laid out as ROS 2's SROS2 lays it out, made with openssl.
#
#   launch_scripts/security.sh create KEYSTORE
#       A CA (EC prime256v1, self-signed; it signs both the identities and the permissions), the
#       governance document signed by it, and one enclave per afford component,
#       KEYSTORE/enclaves/afford/<component>/, holding
#         cert.pem key.pem                 the component's identity (CN=/afford/<component>)
#         identity_ca.cert.pem             the CA that authenticates the other participants
#         permissions_ca.cert.pem          the CA that signed governance and permissions
#         governance.p7s                   the domain's rules (signed, S/MIME)
#         permissions.xml permissions.p7s  what this component may publish and subscribe
#       Each component's permissions grant exactly the topics it publishes and subscribes (DDS
#       names, rt/...; the table below), and deny everything else.
#   launch_scripts/security.sh enclave KEYSTORE NAME "PUBLISHED TOPICS" "SUBSCRIBED TOPICS"
#       One more enclave /NAME with its own identity and permissions (ROS names, /x/y; "" for
#       none), e.g. for a ROS 2 node that joins the secured system.
#
# Components then run with `--transport secure --keystore KEYSTORE` (or ROS_SECURITY_KEYSTORE);
# each uses the enclave /afford/<component> unless --enclave (or ROS_SECURITY_ENCLAVE) says
# otherwise. The governance (SROS2's defaults): no unauthenticated participant joins; discovery,
# liveliness and every afford topic's data and metadata are encrypted (AES-GCM); RTPS messages
# are signed (GMAC). Both apply to domains 0-232.
# Environment: AFFORD_SECURITY_DAYS (validity of certificates and permissions, default 3650).
set -euo pipefail

usage() { sed -n '2,24p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
die() { printf '[security] error: %s\n' "$*" >&2; exit 2; }
log() { printf '[security] %s\n' "$*"; }

command -v openssl >/dev/null || die "openssl is not installed (apt-get install openssl)"
days="${AFFORD_SECURITY_DAYS:-3650}"
[[ "$days" =~ ^[1-9][0-9]*$ ]] || die "AFFORD_SECURITY_DAYS='$days' is not a positive number of days"

# What each component publishes | subscribes (ROS names; every component also publishes
# /afford/status). Keep in step with the components' Writer/Reader topics.
declare -A PUB SUB
PUB[scene_source]="/afford/camera/points /afford/camera/imu /afford/camera/pose"
SUB[scene_source]=""
PUB[perception]="/afford/primitives /afford/patches /afford/occupancy"
SUB[perception]="/afford/camera/points /afford/camera/imu /afford/camera/pose"
PUB[affordance_hierarchy]="/afford/affordances"
SUB[affordance_hierarchy]="/afford/primitives /afford/patches"
PUB[demonstration_learning]="/afford/learned_grasps"
SUB[demonstration_learning]="/afford/camera/pose /afford/primitives"
PUB[demonstration_recorder]=""
SUB[demonstration_recorder]="/afford/grasp_demonstrations"
PUB[hypothesis_fusion]="/afford/hypotheses"
SUB[hypothesis_fusion]="/afford/camera/pose /afford/affordances /afford/learned_grasps /afford/patches"
PUB[reachability]="/afford/reachable /afford/reachability/markers"
SUB[reachability]="/afford/robot/base_pose /afford/hypotheses"
PUB[execution_planning]="/afford/reach_request /afford/reach_plan"
SUB[execution_planning]="/afford/robot/base_pose /afford/reachable /afford/reach_plan /afford/task"
PUB[reach_planner]="/afford/reach_plan"
SUB[reach_planner]="/afford/robot/base_pose /afford/primitives /afford/occupancy /afford/reach_request"
PUB[visualizer]="/afford/markers"
SUB[visualizer]="/afford/affordances"
PUB[monitor]=""
SUB[monitor]="/afford/status /afford/camera/points /afford/camera/imu /afford/primitives /afford/patches /afford/affordances /afford/hypotheses /afford/reachable /afford/occupancy"
# The task client (afford_pipeline's observer; a ROS 2 operator node would use the same).
PUB[pipeline]="/afford/task"
SUB[pipeline]="/afford/camera/points /afford/camera/pose /afford/primitives /afford/affordances /afford/hypotheses /afford/reachable /afford/reach_plan"

# xml_topics "ROS names": <topic>rt/...</topic> lines.
xml_topics() {
  local t
  for t in $1; do
    [[ "$t" =~ ^/[A-Za-z0-9_/]+$ && "$t" != */ ]] || die "'$t' is not an absolute ROS 2 topic name"
    printf '            <topic>rt%s</topic>\n' "$t"
  done
}

# sign KEYSTORE IN OUT: S/MIME-sign a governance or permissions document with the CA.
sign() {
  openssl smime -sign -text -in "$2" -out "$3" -signer "$1/public/ca.cert.pem" \
    -inkey "$1/private/ca.key.pem" 2>/dev/null || die "cannot sign $2"
}

create_ca() {
  local ks="$1"
  mkdir -p "$ks/public" "$ks/private" "$ks/enclaves"
  chmod 700 "$ks/private"
  if [[ -f "$ks/public/ca.cert.pem" ]]; then
    log "CA exists: $ks/public/ca.cert.pem (kept)"
    return
  fi
  openssl ecparam -name prime256v1 -genkey -noout -out "$ks/private/ca.key.pem" 2>/dev/null
  openssl req -new -x509 -sha256 -days "$days" -key "$ks/private/ca.key.pem" \
    -subj "/CN=afford_keystore_ca" -out "$ks/public/ca.cert.pem" 2>/dev/null || die "cannot create the CA"
  log "CA: $ks/public/ca.cert.pem"
}

create_governance() {
  local ks="$1"
  cat >"$ks/enclaves/governance.xml" <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
  sign "$ks" "$ks/enclaves/governance.xml" "$ks/enclaves/governance.p7s"
}

# create_enclave KEYSTORE /ENCLAVE "PUB" "SUB"
create_enclave() {
  local ks="$1" name="$2" pub="$3" sub="$4"
  [[ "$name" =~ ^(/[A-Za-z0-9_]+)+$ ]] || die "enclave '$name' is not a path like /afford/perception"
  [[ -f "$ks/public/ca.cert.pem" && -f "$ks/enclaves/governance.p7s" ]] ||
    die "$ks is not a keystore (no public/ca.cert.pem or enclaves/governance.p7s); run: $0 create $ks"
  local dir="$ks/enclaves$name"
  mkdir -p "$dir"
  # The subject is the enclave name; openssl's -subj needs its slashes escaped.
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem" 2>/dev/null
  chmod 600 "$dir/key.pem"
  openssl req -new -sha256 -key "$dir/key.pem" -subj "/CN=${name//\//\\/}" -out "$dir/req.pem" 2>/dev/null
  openssl x509 -req -sha256 -days "$days" -in "$dir/req.pem" -CA "$ks/public/ca.cert.pem" \
    -CAkey "$ks/private/ca.key.pem" -CAcreateserial -out "$dir/cert.pem" 2>/dev/null ||
    die "cannot sign the identity of $name"
  rm -f "$dir/req.pem"
  cp "$ks/public/ca.cert.pem" "$dir/identity_ca.cert.pem"
  cp "$ks/public/ca.cert.pem" "$dir/permissions_ca.cert.pem"
  cp "$ks/enclaves/governance.p7s" "$dir/governance.p7s"
  local not_before not_after
  not_before=$(date -u +%Y-%m-%dT%H:%M:%S)
  not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>CN=$name</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
EOF
    if [[ -n "$pub" ]]; then
      printf '        <publish>\n          <topics>\n'
      xml_topics "$pub"
      printf '          </topics>\n        </publish>\n'
    fi
    if [[ -n "$sub" ]]; then
      printf '        <subscribe>\n          <topics>\n'
      xml_topics "$sub"
      printf '          </topics>\n        </subscribe>\n'
    fi
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$dir/permissions.xml"
  sign "$ks" "$dir/permissions.xml" "$dir/permissions.p7s"
  log "enclave $name: publishes [${pub:-nothing}], subscribes [${sub:-nothing}]"
}

case "${1:-}" in
  -h|--help|"") usage; [[ -n "${1:-}" ]] && exit 0 || exit 2 ;;
  create)
    [[ $# -eq 2 ]] || die "usage: $0 create KEYSTORE"
    ks="$2"
    create_ca "$ks"
    create_governance "$ks"
    for c in $(printf "%s\n" "${!PUB[@]}" | sort); do
      create_enclave "$ks" "/afford/$c" "${PUB[$c]:+${PUB[$c]} }/afford/status" "${SUB[$c]}"
    done
    log "keystore ready: $ks (${#PUB[@]} enclaves); run components with --transport secure --keystore $ks"
    ;;
  enclave)
    [[ $# -eq 5 ]] || die "usage: $0 enclave KEYSTORE NAME \"PUBLISHED TOPICS\" \"SUBSCRIBED TOPICS\""
    create_enclave "$2" "$3" "$4" "$5"
    ;;
  *) die "unknown command '$1' (create, enclave; --help)" ;;
esac
