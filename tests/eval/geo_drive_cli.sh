#!/usr/bin/env bash
# cli.geo_drive: `camploc eval geo-drive` on a small camp made here (every
# place, 6 posed images each along the tracks, 320x120) and a drive through
# two of them: every frame of the drive gets a row in the CSV, the table names the
# metric poses, and a frame of the drive localized in its true place comes
# within 30 m and 60 degrees of the truth (a loose bound: it checks the
# wiring of map, drive and truth, not the accuracy, docs/geometric.md).
#   geo_drive_cli.sh CAMPLOC SCENE OUT
set -euo pipefail
camploc=$1 scene=$2 out=$3
rm -rf "$out" && mkdir -p "$out"
places=route-dome-garage,garage-apron
"$camploc" sim survey "$scene" -o "$out/survey" --images-per-place 6 \
    --no-grids --clean --width 320 --height 120 --sampling drive -j 2 --seed 1 >/dev/null
"$camploc" map build --survey "$out/survey/manifest.csv" --site "$out/survey/site.yaml" \
    --out "$out/site.map" --descriptor colour-hist-1x1-hsv-norm --geometric --geo-max-views 6 \
    >/dev/null
"$camploc" sim drive "$scene" -o "$out/drive" --route "$places" --speed-mps 10 --rate-hz 2 \
    --seed 1 --width 320 --height 120 >/dev/null
"$camploc" eval geo-drive --map "$out/site.map" --drive "$out/drive" --csv "$out/frames.csv" \
    --no-resection --min-agreeing-views 1 | tee "$out/table.md"
frames=$(($(wc -l <"$out/drive/index.tsv") - 1))
rows=$(($(wc -l <"$out/frames.csv") - 1))
localized=$(sed -n 's/^eval geo-drive: \([0-9]*\) frames of .*/\1/p' "$out/table.md")
if [[ -z $localized || $rows -ne $localized || $rows -lt 1 || $rows -gt $frames ]]; then
    echo "FAIL: expected one CSV row per localized frame (${localized:-?} of $frames), got $rows"
    exit 1
fi
grep -q '^| all | ' "$out/table.md" || { echo "FAIL: expected the table's 'all' row"; exit 1; }
good=$(awk -F, 'NR > 1 && $3 == 1 && $8 < 30 && $9 < 60' "$out/frames.csv" | wc -l)
if [[ $good -lt 1 ]]; then
    echo "FAIL: expected at least one metric pose within 30 m and 60 deg of the truth"
    exit 1
fi
echo "ok: $rows frames, $good metric poses within 30 m and 60 deg"
