#!/usr/bin/env bash
# Real video through camplocd: public recordings imported with `camploc
# import`, mapped with `camploc map build`, replayed through camplocd in
# lock-step and scored with `camploc replay report` (docs/real-video.md).
#
#   tools/real-video.sh          build camploc and camplocd, run both
#                                sequences, regenerate docs/real-video.md
#   . tools/real-video.sh        (with $camploc, $camplocd and $datasets set)
#                                only define the functions; the ctest
#                                dataset tests use them
#
# real_video_kitti OUT: KITTI sequence 1, the even frames as the survey
#   (places every 20 m), the odd frames as a 10 Hz recording, both stages.
# real_video_nordland OUT FRAMES: the first FRAMES frames of Nordland, summer
#   as the survey (one place per frame), winter as a 10 Hz recording, stage 1
#   (the HMM) only; and `camploc eval vpr` on the same frames and settings.
# The datasets are read in place from $CAMPLOC_DATASETS or ../shared/datasets.

# camplocd's configuration for a lock-step replay of RECORDING against MAP,
# the CAN frames to LOG (paths relative to the file's folder).
real_video_config() {  # FILE MAP RECORDING LOG STAGE2
    cat > "$1" <<YAML
map: $2
camera:
  driver: recording
  recording:
    path: $3
    mode: lockstep
can:
  transport: candump
  interface: can0
  log:
    output: $4
localizer:
  classifier: hmm
  stage2: $5
  # A winter image is far from every summer place's mixture: the outlier
  # test would call every frame lost (docs/real-video.md).
  detect_outliers: false
YAML
}

real_video_kitti() {  # OUT
    local out=$1 seq=$datasets/kitti/KITTI_sequence_1
    rm -rf "$out" && mkdir -p "$out"
    "$camploc" import --format kitti --input "$seq" --survey "$out/survey" \
        --recording "$out/drive" --survey-frames even --drive-frames odd --place-every-m 20 \
        --place-prefix street --site-name kitti-01 --rate-hz 10
    # Stage 1: HOG, no PCA, one component per place (9 images each); stage 2:
    # every survey image a view, 1000 SIFT keypoints each.
    "$camploc" map build --survey "$out/survey/manifest.csv" --site "$out/survey/site.yaml" \
        --out "$out/site.map" --descriptor hog --pca 0 --components 1 --variance-floor 0.02 \
        --threads 2 --geometric --geo-max-views 0 --geo-max-keypoints 0 \
        --geo-max-features 1000 2>/dev/null
    real_video_config "$out/camplocd.yaml" site.map drive can.log true
    "$camplocd" -c "$out/camplocd.yaml" 2>"$out/camplocd.txt"
    "$camploc" replay report --can "$out/can.log" --recording "$out/drive" --map "$out/site.map" \
        --csv "$out/frames.csv" --markdown "$out/report.md" --tum "$out/estimate.tum" \
        | tee "$out/report.txt"
}

real_video_nordland() {  # OUT FRAMES
    local out=$1 frames=$2
    rm -rf "$out" && mkdir -p "$out"
    "$camploc" import --format images --images "$datasets/nordland/summer" --survey "$out/survey" \
        --survey-frames "0:$frames" --place-every-frames 1 --place-prefix km --site-name nordland
    "$camploc" import --format images --images "$datasets/nordland/winter" \
        --recording "$out/drive" --drive-frames "0:$frames" --place-every-frames 1 \
        --site-name nordland --rate-hz 10 2>/dev/null
    # eval vpr's defaults: thumbnail, one component, variance floor 0.05.
    "$camploc" map build --survey "$out/survey/manifest.csv" --site "$out/survey/site.yaml" \
        --out "$out/site.map" --descriptor thumbnail --components 1 --variance-floor 0.05 \
        --threads 2 2>/dev/null
    real_video_config "$out/camplocd.yaml" site.map drive can.log false
    "$camplocd" -c "$out/camplocd.yaml" 2>"$out/camplocd.txt"
    "$camploc" replay report --can "$out/can.log" --recording "$out/drive" --map "$out/site.map" \
        --csv "$out/frames.csv" | tee "$out/report.txt"
    # Place ids are frame numbers: +-2 frames is +-2 ids.
    awk -F, 'NR > 1 { n++; if ($7 != "") { d = $7 - $6; if (d < 0) d = -d; if (d == 0) e++; if (d <= 2) t++ } }
        END { printf "camplocd exact %d tolerant %d of %d\n", e, t, n }' "$out/frames.csv" \
        | tee "$out/daemon.txt"
    "$camploc" eval vpr --dataset nordland --datasets "$datasets" --frames "$frames" --threads 2 \
        2>/dev/null | tee "$out/vpr.md"
}

# Run as a script: both sequences, then docs/real-video.md.
if [[ ${BASH_SOURCE[0]} == "$0" ]]; then
    set -euo pipefail
    cd "$(dirname "$0")/.."
    case ${1:-} in
        -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
        "") ;;
        *) echo "real-video.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
    esac
    datasets=${CAMPLOC_DATASETS:-../shared/datasets}
    if [[ ! -d $datasets/kitti/KITTI_sequence_1 || ! -d $datasets/nordland/summer ]]; then
        echo "real-video.sh: datasets not found in $datasets (set CAMPLOC_DATASETS)" >&2
        exit 1
    fi
    cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
    cmake --build build -j "${JOBS:-2}" --target camplocd camploc
    camploc=$PWD/build/tools/camploc camplocd=$PWD/build/daemon/camplocd
    out=out/real-video
    echo "== KITTI sequence 1"
    real_video_kitti "$out/kitti"
    echo "== Nordland, first 250 frames"
    real_video_nordland "$out/nordland" 250
    echo "== import timing: 2000 Nordland frames"
    rm -rf "$out/timing"
    t0=$(date +%s.%N)
    "$camploc" import --format images --images "$datasets/nordland/summer" \
        --survey "$out/timing/survey" --place-every-frames 10 >/dev/null 2>&1
    t1=$(date +%s.%N)
    "$camploc" import --format images --images "$datasets/nordland/winter" \
        --recording "$out/timing/drive" --place-every-frames 10 --rate-hz 10 >/dev/null 2>&1
    t2=$(date +%s.%N)
    survey_s=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')
    drive_s=$(awk -v a="$t1" -v b="$t2" 'BEGIN { printf "%.2f", b - a }')
    echo "survey $survey_s s, recording $drive_s s"
    tools/real-video-doc.sh "$out" "$survey_s" "$drive_s" > docs/real-video.md
    echo "wrote docs/real-video.md"
fi
