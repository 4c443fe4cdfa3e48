#!/usr/bin/env bash
# DDS Security for afford: a keystore laid out as ROS 2's SROS2 lays it out, made with openssl.
#
#   launch_scripts/security.sh create KEYSTORE
#       Two CAs (EC prime256v1, self-signed): the identity CA, which signs the components'
#       identity certificates, and the permissions CA, which signs only the governance and the
#       permissions documents. Then the governance, and one enclave per afford component,
#       KEYSTORE/enclaves/afford/<component>/, holding
#         cert.pem key.pem                 the component's identity (CN=/afford/<component>;
#                                          X.509 v3, CA:FALSE, key usage digitalSignature and
#                                          keyAgreement: it can sign a handshake, not a document
#                                          a peer would trust nor another certificate)
#         identity_ca.cert.pem             the CA that authenticates the other participants
#         permissions_ca.cert.pem          the CA that signed governance and permissions
#         governance.p7s                   the domain's rules (signed, S/MIME)
#         permissions.xml permissions.p7s  what this component may publish and subscribe
#       Each component's permissions grant exactly the topics it publishes and subscribes (DDS
#       names, rt/...; the table below), and deny everything else. The CA keys stay in
#       KEYSTORE/private/, which no component needs: deploy the enclaves alone (below).
#   launch_scripts/security.sh enclave KEYSTORE NAME "PUBLISHED TOPICS" "SUBSCRIBED TOPICS"
#       One more enclave /NAME with its own identity and permissions (ROS names, /x/y; "" for
#       none), e.g. for a ROS 2 node that joins the secured system.
#   launch_scripts/security.sh deploy KEYSTORE OUT [ENCLAVE...]
#       A keystore for the machines that run components: OUT/enclaves/<enclave>/ for the named
#       enclaves (default: all), without KEYSTORE/private/ (the CA keys). Run the components with
#       --keystore OUT; a compromised component then holds its own key and nothing that signs.
#
# Components then run with `--transport secure --keystore KEYSTORE` (or ROS_SECURITY_KEYSTORE);
# each uses the enclave /afford/<component> unless --enclave (or ROS_SECURITY_ENCLAVE) says
# otherwise. The governance (SROS2's defaults): no unauthenticated participant joins; discovery,
# liveliness and every afford topic's data and metadata are encrypted (AES-GCM); RTPS messages
# are signed (GMAC). Both apply to domains 0-232.
#
# Why two CAs: Debian 12's Fast DDS 2.9.1 accepts a governance or permissions document signed by
# any certificate that chains to the permissions CA (CVE-2023-24010, fixed upstream in 2.9.2).
# With one CA for both, every component could re-sign a document granting itself every topic
# with its own identity key. With a permissions CA that signs no identity, no component key
# chains to it.
# Environment: AFFORD_SECURITY_DAYS (validity of certificates and permissions, default 3650).
set -euo pipefail

usage() { sed -n '2,40p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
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
SUB[perception]="/afford/camera/points /afford/camera/imu /afford/camera/pose /tf /tf_static"
PUB[affordance_hierarchy]="/afford/affordances"
SUB[affordance_hierarchy]="/afford/primitives /afford/robot/base_pose /tf /tf_static /afford/task"
PUB[demonstration_learning]="/afford/learned_grasps"
SUB[demonstration_learning]="/afford/camera/pose /afford/primitives /tf /tf_static"
PUB[demonstration_recorder]=""
SUB[demonstration_recorder]="/afford/grasp_demonstrations"
PUB[hypothesis_fusion]="/afford/hypotheses"
SUB[hypothesis_fusion]="/afford/camera/pose /afford/affordances /afford/learned_grasps /afford/patches /tf /tf_static"
PUB[reachability]="/afford/reachable /afford/reachability/markers"
SUB[reachability]="/afford/robot/base_pose /afford/hypotheses /tf /tf_static"
PUB[execution_planning]="/afford/reach_request /afford/reach_plan"
SUB[execution_planning]="/afford/robot/base_pose /afford/reachable /afford/reach_plan /afford/task /tf /tf_static"
PUB[robot_state]="/tf /tf_static"
SUB[robot_state]="/joint_states"
# A ROS 2 action's client publishes its three services' requests and subscribes to their replies,
# its feedback and its status (the action's name is configurable: any action's).
ACTION_CLIENT_PUB="rq/*/_action/*Request"
ACTION_CLIENT_SUB="rr/*/_action/*Reply rt/*/_action/feedback rt/*/_action/status"
PUB[reach_planner]="/afford/reach_plan $ACTION_CLIENT_PUB"
SUB[reach_planner]="/afford/robot/base_pose /afford/primitives /afford/occupancy /afford/reach_request /joint_states /tf /tf_static $ACTION_CLIENT_SUB"
PUB[sim_controller]="/joint_states rr/*/_action/*Reply rt/*/_action/feedback rt/*/_action/status"
SUB[sim_controller]="rq/*/_action/*Request"
PUB[visualizer]="/afford/markers"
SUB[visualizer]="/afford/affordances"
PUB[monitor]=""
SUB[monitor]="/afford/status /afford/camera/points /afford/camera/imu /afford/primitives /afford/patches /afford/affordances /afford/hypotheses /afford/reachable /afford/occupancy"
# The task client (afford_pipeline's observer; a ROS 2 operator node would use the same).
PUB[pipeline]="/afford/task"
SUB[pipeline]="/afford/camera/points /afford/camera/pose /afford/primitives /afford/affordances /afford/hypotheses /afford/reachable /afford/reach_plan /joint_states"

# xml_topics "ROS names": <topic>rt/...</topic> lines. A name already in DDS form (rt/, rq/ or
# rr/, the last two a service's request and reply topics) goes in as it is, * patterns included.
xml_topics() {
  local t
  for t in $1; do
    if [[ "$t" =~ ^r[tqr]/[A-Za-z0-9_/*]+$ ]]; then
      printf '            <topic>%s</topic>\n' "$t"
      continue
    fi
    [[ "$t" =~ ^/[A-Za-z0-9_/]+$ && "$t" != */ ]] || die "'$t' is not an absolute ROS 2 topic name"
    printf '            <topic>rt%s</topic>\n' "$t"
  done
}

# sign KEYSTORE IN OUT: S/MIME-sign a governance or permissions document with the permissions CA.
sign() {
  openssl smime -sign -text -in "$2" -out "$3" -signer "$1/public/permissions_ca.cert.pem" \
    -inkey "$1/private/permissions_ca.key.pem" 2>/dev/null || die "cannot sign $2"
}

# new_ca KEYSTORE NAME CN KEY_USAGE: a self-signed CA, public/NAME.cert.pem and private/NAME.key.pem.
new_ca() {
  local ks="$1" name="$2" cn="$3" usage="$4"
  openssl ecparam -name prime256v1 -genkey -noout -out "$ks/private/$name.key.pem" 2>/dev/null
  chmod 600 "$ks/private/$name.key.pem"
  openssl req -new -x509 -sha256 -days "$days" -key "$ks/private/$name.key.pem" -subj "/CN=$cn" \
    -addext "basicConstraints=critical,CA:TRUE,pathlen:0" -addext "keyUsage=critical,$usage" \
    -addext "subjectKeyIdentifier=hash" -out "$ks/public/$name.cert.pem" 2>/dev/null ||
    die "cannot create the $name"
  log "$name: $ks/public/$name.cert.pem"
}

create_cas() {
  local ks="$1"
  mkdir -p "$ks/public" "$ks/private" "$ks/enclaves"
  chmod 700 "$ks/private"
  if [[ -f "$ks/public/ca.cert.pem" && ! -f "$ks/public/permissions_ca.cert.pem" ]]; then
    die "$ks has one CA for identities and permissions (an older layout): with Debian 12's Fast DDS any \
component could re-sign its own permissions (CVE-2023-24010). Make a new keystore in an empty directory."
  fi
  if [[ -f "$ks/public/identity_ca.cert.pem" && -f "$ks/public/permissions_ca.cert.pem" ]]; then
    log "CAs exist: $ks/public/{identity,permissions}_ca.cert.pem (kept)"
    return
  fi
  new_ca "$ks" identity_ca afford_identity_ca "keyCertSign,cRLSign"
  # It signs documents (digitalSignature) and no certificate.
  new_ca "$ks" permissions_ca afford_permissions_ca "digitalSignature,keyCertSign"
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
  [[ -f "$ks/public/identity_ca.cert.pem" && -f "$ks/private/identity_ca.key.pem" && -f "$ks/enclaves/governance.p7s" ]] ||
    die "$ks is not a keystore with its CA keys (no public/identity_ca.cert.pem, private/identity_ca.key.pem or enclaves/governance.p7s); run: $0 create $ks"
  local dir="$ks/enclaves$name"
  mkdir -p "$dir"
  # The subject is the enclave name; openssl's -subj needs its slashes escaped.
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem" 2>/dev/null
  chmod 600 "$dir/key.pem"
  openssl req -new -sha256 -key "$dir/key.pem" -subj "/CN=${name//\//\\/}" -out "$dir/req.pem" 2>/dev/null
  printf '%s\n' "basicConstraints=critical,CA:FALSE" "keyUsage=critical,digitalSignature,keyAgreement" \
    "subjectKeyIdentifier=hash" "authorityKeyIdentifier=keyid" >"$dir/ext.cnf"
  openssl x509 -req -sha256 -days "$days" -in "$dir/req.pem" -CA "$ks/public/identity_ca.cert.pem" \
    -CAkey "$ks/private/identity_ca.key.pem" -CAserial "$ks/private/identity_ca.srl" -CAcreateserial -extfile "$dir/ext.cnf" -out "$dir/cert.pem" 2>/dev/null ||
    die "cannot sign the identity of $name"
  rm -f "$dir/req.pem" "$dir/ext.cnf"
  cp "$ks/public/identity_ca.cert.pem" "$dir/identity_ca.cert.pem"
  cp "$ks/public/permissions_ca.cert.pem" "$dir/permissions_ca.cert.pem"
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
      # The ROS 2 graph (`ros2 node list`): every node announces itself, as ROS 2 nodes do.
      printf '            <topic>ros_discovery_info</topic>\n'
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
    create_cas "$ks"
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
  deploy)
    [[ $# -ge 3 ]] || die "usage: $0 deploy KEYSTORE OUT [ENCLAVE...]"
    ks="$2" out="$3"
    shift 3
    [[ -d "$ks/enclaves" ]] || die "$ks is not a keystore (no enclaves/)"
    [[ "$(realpath -m "$out")" != "$(realpath -m "$ks")" ]] || die "deploy needs another directory than the keystore"
    if [[ $# -eq 0 ]]; then
      mapfile -t enclaves < <(cd "$ks/enclaves" && find . -name cert.pem -printf '/%h\n' | sed 's|^/\./|/|' | sort)
    else
      enclaves=("$@")
    fi
    [[ ${#enclaves[@]} -gt 0 ]] || die "$ks has no enclaves"
    mkdir -p "$out/enclaves"
    for e in "${enclaves[@]}"; do
      [[ "$e" =~ ^(/[A-Za-z0-9_]+)+$ && -f "$ks/enclaves$e/cert.pem" ]] || die "no enclave '$e' in $ks"
      mkdir -p "$out/enclaves$e"
      cp -p "$ks/enclaves$e"/{cert.pem,key.pem,identity_ca.cert.pem,permissions_ca.cert.pem,governance.p7s,permissions.p7s} \
        "$out/enclaves$e/"
    done
    chmod -R go-rwx "$out"
    log "deployed ${#enclaves[@]} enclave(s) to $out (no CA key): run components with --keystore $out"
    ;;
  *) die "unknown command '$1' (create, enclave, deploy; --help)" ;;
esac
