#!/usr/bin/env bash
# geo.survey_drive_resection: stage 2 alone on the demo's survey-drive map
# (tools/sample-camp.sh: every place, 20 posed images along the tracks, the
# demo's map options) and its kidnap drive at 2 frames/s, with the daemon's
# stage-2 options (resection, no bearings fallback), by `camploc eval
# geo-drive`. Bounds from a measured run (docs/geometric.md, "Resection"),
# with margin: enough resected poses, their position and heading errors,
# and how often the published sigma covers the error.
#   geo_drive_resection.sh CAMPLOC SOURCE_DIR OUT
set -euo pipefail
camploc=$1 root=$2 out=$3
jobs=2
rm -rf "$out" && mkdir -p "$out"
cd "$root"
. tools/sample-camp.sh
sample_camp_survey "$out/survey" >/dev/null
sample_camp_map "$out/survey" "$out/site.map" >/dev/null
sample_camp_drive "$out/drive" 2 >/dev/null
"$camploc" eval geo-drive --map "$out/site.map" --drive "$out/drive" --csv "$out/frames.csv" \
    2>/dev/null | tee "$out/table.md"
# | resected | count | err med / p90 m | sigma | within 1 / 3 | heading med / p90 deg | ...
row=$(grep '^| resected | ' "$out/table.md" || true)
if [[ -z $row ]]; then
    echo "FAIL: expected resected poses, the table has no 'resected' row"
    exit 1
fi
read -r count med p90 within3 hmed hp90 < <(awk -F'|' '{
    split($4, e, "/"); split($6, w, "/"); split($7, h, "/");
    gsub(/[^0-9.]/, "", e[1]); gsub(/[^0-9.]/, "", e[2]); gsub(/[^0-9.]/, "", w[2]);
    gsub(/[^0-9.]/, "", h[1]); gsub(/[^0-9.]/, "", h[2]);
    printf "%d %s %s %s %s %s\n", $3, e[1], e[2], w[2], h[1], h[2] }' <<<"$row")
echo "resected: $count poses, position $med / $p90 m, $within3 % within 3 sigma, heading $hmed / $hp90 deg"
fail=0
check() {  # name value op bound
    if ! awk -v v="$2" -v b="$4" -v op="$3" 'BEGIN { exit !(op == "<=" ? v <= b : v >= b) }'; then
        echo "FAIL: $1 is $2, expected $3 $4"
        fail=1
    fi
}
check "resected poses" "$count" ">=" 35
check "position error median (m)" "$med" "<=" 0.7
check "position error p90 (m)" "$p90" "<=" 3.0
check "errors within 3 sigma (%)" "$within3" ">=" 80
check "heading error median (deg)" "$hmed" "<=" 0.6
check "heading error p90 (deg)" "$hp90" "<=" 3.0
((fail == 0)) || exit 1
echo "ok: resected poses within the measured bounds"
