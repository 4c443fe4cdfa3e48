#!/usr/bin/env bash
# The keystores of the security tests, made anew: the pipeline's (security.sh create) with one
# more enclave, /intruder/other_topics, signed by the same CA but granted only /other/topic; and
# a foreign keystore, another CA with its own /afford/perception.
# Usage: make_test_keystores.sh SECURITY_SH KEYSTORE FOREIGN_KEYSTORE
set -euo pipefail
security="$1" keystore="$2" foreign="$3"
rm -rf "$keystore" "$foreign"
"$security" create "$keystore" >/dev/null
"$security" enclave "$keystore" /intruder/other_topics "/other/topic" "/other/topic"
"$security" create "$foreign" >/dev/null
# The two CAs differ (else the foreign test would prove nothing).
if cmp -s "$keystore/public/identity_ca.cert.pem" "$foreign/public/identity_ca.cert.pem"; then
  echo "the two keystores have the same CA" >&2
  exit 1
fi
echo "keystores: $keystore, $foreign"
