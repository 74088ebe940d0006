#!/usr/bin/env bash
# Checks systemd/camplocd.service: `systemd-analyze verify` passes (with
# ExecStart pointed at the freshly built camplocd) and the offline security
# exposure is at most the given ceiling.
#   check-unit.sh UNIT CAMPLOCD MAX_EXPOSURE
set -euo pipefail
unit=$1 camplocd=$2 max=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed "s#/usr/bin/camplocd#$camplocd#" "$unit" >"$work/camplocd.service"
echo "== systemd-analyze verify"
systemd-analyze verify "$work/camplocd.service"
echo "== systemd-analyze security --offline=yes"
out=$(systemd-analyze security --offline=yes "$work/camplocd.service" 2>&1)
line=$(grep "Overall exposure level" <<<"$out")
echo "$line"
level=$(sed -E 's/.*: ([0-9]+\.[0-9]+).*/\1/' <<<"$line")
if awk -v l="$level" -v m="$max" 'BEGIN { exit !(l <= m) }'; then
    echo "exposure $level <= $max: ok"
else
    echo "exposure $level exceeds the ceiling $max; the failing checks:"
    grep "✗" <<<"$out" || true
    exit 1
fi
