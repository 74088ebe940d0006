#!/usr/bin/env bash
# make-bad-maps.sh GOOD_MAP OUT_DIR
# Writes damaged copies of a good map file for the bad-input tests:
#   truncated.map      the first 200 bytes only
#   wrong-version.map  the version field (bytes 8..11) says 2 (newer)
#   old-version.map    the version field says 0 (older)
#   corrupt.map        one payload byte of the first section flipped
#   empty.map          no bytes at all
#   dir.map            a directory, not a file
set -euo pipefail
good=$1 out=$2
mkdir -p "$out"
head -c 200 "$good" >"$out/truncated.map"
cp "$good" "$out/wrong-version.map"
printf '\002' | dd of="$out/wrong-version.map" bs=1 seek=8 conv=notrunc status=none
cp "$good" "$out/old-version.map"
printf '\000' | dd of="$out/old-version.map" bs=1 seek=8 conv=notrunc status=none
cp "$good" "$out/corrupt.map"
# Byte 40 lies in the payload of the first section (header 16 bytes, name
# length 2, a short name, size 8 and CRC 4). Invert it.
byte=$(od -An -tu1 -j40 -N1 "$good" | tr -d ' ')
printf "\\$(printf '%03o' $((255 - byte)))" |
    dd of="$out/corrupt.map" bs=1 seek=40 conv=notrunc status=none
: >"$out/empty.map"
mkdir -p "$out/dir.map"
