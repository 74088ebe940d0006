#!/usr/bin/env bash
# The camp the camplocd bench scenarios run on, made on the host with the
# build's tools (a scenario's .prepare hook calls it; docs/bench.md):
#   prepare-camp.sh OUT
# Everything at 320x120: stage 2 (SIFT) took 4-7 s per frame at 640x240 in
# the guest. OUT/survey: every place of the sample camp (the site description
# has them all), 6 posed images each along the tracks (as tools/demo.sh,
# without grids); OUT/site.map: its map with both stages (stage 2 capped small, so it
# stays quick under TCG); OUT/drive: a 20 m/s drive from the route to the
# garage to the snow patio at 5 Hz (17 frames: every camploc process start
# and every stage-2 run costs seconds in the guest).
# Stage 1 is the plain normalised HSV histogram, not the demo's options
# ($sample_camp_stage1 of tools/sample-camp.sh): on this camp (6 images per
# place at 320x120) and its 17-frame drive the demo's options never named a
# place (lock-step on the host: 0 of 17 frames, all "localizing" without a
# place, no metric pose), this one 7 of 17 with 6 metric poses; scenario 40
# needs at least 3 (docs/bench.md).
set -euo pipefail
out=$1
scene="$CAMPLOC_ROOT/config/sites/sample-camp.scene.yaml"
if [[ -f "$out/complete" ]]; then
    echo "camp already prepared in this run: $out"
    exit 0
fi
rm -rf "$out" && mkdir -p "$out"
camploc sim survey "$scene" -o "$out/survey" \
    --images-per-place 6 --no-grids --clean --width 320 --height 120 --sampling drive -j 2 --seed 1
camploc map build --survey "$out/survey/manifest.csv" --site "$out/survey/site.yaml" \
    --out "$out/site.map" --descriptor colour-hist-1x1-hsv-norm \
    --geometric --geo-max-views 4 --geo-max-keypoints 500
camploc map info "$out/site.map"
camploc sim drive "$scene" -o "$out/drive" --route route-dome-garage,snow-patio \
    --speed-mps 20 --dwell-s 0.6 --turn-rate-deg-s 180 --rate-hz 5 --seed 1 --width 320 --height 120
echo "drive: $(($(wc -l <"$out/drive/index.tsv") - 1)) frames"
touch "$out/complete"
