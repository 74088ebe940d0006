#!/bin/sh
# Regenerates the survey edge-margin results of docs/topological.md ("Places
# whose survey views do not meet at the edges"):
#  1. drive surveys of the sample camp with a 5 m edge margin (160 and 320
#     images per place) and the ten-fold protocol on each;
#  2. one continuous drive (the scene's camp-tour route), localized by
#     camplocd (stage 1, lock-step) with maps from the 320-image surveys with
#     and without the margin, scored by `camploc replay report`.
# Run from the repository root after building camploc and camplocd:
#   sh docs/topological/edge_margin.sh [work-folder]
# The surveys, maps and drive go to the work folder (default
# build/edge-margin; they are reused when present); the tables and charts to
# docs/topological/ (TOPO_OUT elsewhere, for trials).
set -eu
work=${1:-build/edge-margin}
out=${TOPO_OUT:-docs/topological}
camploc=./build/tools/camploc
camplocd=./build/daemon/camplocd
scene=config/sites/sample-camp.scene.yaml
mkdir -p "$work" "$out"
work=$(cd "$work" && pwd)

survey() {  # folder images-per-place margin
    if [ ! -f "$1/manifest.csv" ]; then
        $camploc sim survey "$scene" -o "$1" --sampling drive --images-per-place "$2" \
            --edge-margin-m "$3" --no-grids --width 320 --height 120 -j 2
    fi
}
stage1="--variance-floor 0.02 --bic --max-components 6 --pca 200 --lda 25"

for n in 160 320; do
    survey "$work/survey-$n-margin5" "$n" 5
    # shellcheck disable=SC2086
    $camploc eval topo --survey "$work/survey-$n-margin5/manifest.csv" \
        --site "$work/survey-$n-margin5/site.yaml" --routes config/sites/sample-camp.routes \
        --out "$out/tenfold-sample-camp-margin5-$n" --threads 2 --classifier hmm --classifier ml \
        $stage1 --descriptor colour-hist-1x1-hsv-norm-soft:0.1+hog:0.2
done

survey "$work/survey-320" 320 0
if [ ! -f "$work/drive/recording.yaml" ]; then
    $camploc sim drive "$scene" -o "$work/drive" --route-name camp-tour --rate-hz 2 \
        --width 320 --height 120 --seed 1
fi
for s in 320 320-margin5; do
    # shellcheck disable=SC2086
    $camploc map build --survey "$work/survey-$s/manifest.csv" --site "$work/survey-$s/site.yaml" \
        --out "$work/map-$s.map" --descriptor colour-hist-1x1-hsv-norm-soft --weight 0.1 \
        --descriptor hog --weight 0.2 $stage1
    cat > "$work/camplocd-$s.yaml" <<EOF
map: $work/map-$s.map
camera:
  driver: recording
  recording:
    path: $work/drive
    mode: lockstep
can:
  transport: candump
  interface: can0
  log:
    output: $work/can-$s.log
localizer:
  stage2: false
EOF
    rm -f "$work/can-$s.log"
    $camplocd -c "$work/camplocd-$s.yaml"
    $camploc replay report --can "$work/can-$s.log" --recording "$work/drive" \
        --map "$work/map-$s.map" --markdown "$out/drive-camp-tour-stage1-$s.md"
done
