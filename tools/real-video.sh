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

# docs/real-video.md from the outputs of real_video_kitti and
# real_video_nordland in OUT/kitti and OUT/nordland.
real_video_doc() {  # OUT SURVEY_SECONDS RECORDING_SECONDS
    local out=$1 k=$1/kitti n=$1/nordland
    local kframes kcorrect kmetric kpos khead
    read -r kframes kcorrect kmetric < <(awk -F, 'NR > 1 { n++; c += $12; if ($13 != "") m++ }
        END { printf "%d %d %d\n", n, c, m }' "$k/frames.csv")
    kpos=$(awk -F, 'NR > 1 && $13 != "" { print $13 }' "$k/frames.csv" | sort -g |
        awk '{ v[NR] = $1 } END { printf "%.3f", NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }')
    khead=$(awk -F, 'NR > 1 && $14 != "" { print $14 }' "$k/frames.csv" | sort -g |
        awk '{ v[NR] = $1 } END { printf "%.2f", NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }')
    local kmiss
    kmiss=$(awk -F, 'NR > 1 && $12 == 0 { printf "%sframe %d (y %.1f m, true place %s, answered %s)", sep, 2 * $1 + 1, $4, $6, $7; sep = "; " }' "$k/frames.csv")
    local nexact ntol nall vexact vtol
    read -r _ _ nexact _ ntol _ nall < "$n/daemon.txt"
    vexact=$(awk -F'|' '/^\| hmm-forward/ { split($3, a, "("); split(a[2], b, "/"); print b[1] }' "$n/vpr.md")
    vtol=$(awk -F'|' '/^\| hmm-forward/ { split($4, a, "("); split(a[2], b, "/"); print b[1] }' "$n/vpr.md")
    pct() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f%%", 100 * a / b }'; }
    local yes=met no="not met"
    ok() { awk -v v="$1" -v b="$3" -v op="$2" 'BEGIN { exit !(op == "<=" ? v <= b : v >= b) }' && echo "$yes" || echo "$no"; }
    cat <<DOC
# Real video through camplocd

Generated by \`tools/real-video.sh\` (do not edit by hand; run it again).
Every drive camplocd had localized before this was rendered by our own
simulator. Here public recordings go the whole way: \`camploc import\` makes a
survey folder and a recording from them, \`camploc map build\` the map,
camplocd replays the recording in lock-step (recorded-video camera, both
stages or stage 1, candump CAN log) and \`camploc replay report\` scores its
CAN output, also as TUM trajectories (\`--tum\`). The same commands run in
ctest as \`real_video.kitti\` and \`real_video.nordland\` (label \`dataset\`,
skipped when \`../shared/datasets\` is absent) with floors below these
figures.

Data: KITTI odometry sequence 1 (Geiger et al., CVPR 2012, CC BY-NC-SA 3.0,
via niconielsen32/ComputerVision), Nordland (NRK, CC BY, via
TimQuelch/seqslam); read in place from \`../shared/datasets\`.

## camploc import

\`camploc import --format FORMAT\` reads a posed image sequence and writes a
survey folder (\`--survey DIR\`: \`manifest.csv\`, \`site.yaml\`,
\`camera.yaml\` when the intrinsics are known; the images are referenced in
place by absolute path, not copied) and/or a recording (\`--recording DIR\`:
header, index, frames re-encoded as PNG, ground truth in the index).
docs/formats.md describes both outputs.

| format | input | poses | times |
|---|---|---|---|
| \`kitti\` | \`--input DIR\`: \`image_l/*.png\` (or KITTI's own \`image_0/\`), \`poses.txt\` (3x4 camera-to-world per line), \`calib.txt\` (the first 3x4 matrix, with or without its \`P0:\` label: fx, cx, fy, cy), optional \`times.txt\` | levelled to the plane (up = mean camera -y) | \`times.txt\` or \`--rate-hz\` |
| \`tum\` | \`--input FILE\` (\`timestamp tx ty tz qx qy qz qw\`), \`--images DIR\` (name order) or \`--image-list FILE\` (\`path\` or \`timestamp path\` per line), \`--camera FILE\` (required) | camera-to-world, camera x right, y down, z forward; levelled like KITTI | the trajectory's |
| \`csv\` | \`--input FILE\` with a header naming \`image\`, \`timestamp_s\`, \`heading_deg\` (true, clockwise from north) and either \`easting_m,northing_m\` (with \`--utm-zone\`, e.g. \`33n\`, or \`n\`/\`s\` for UPS) or \`latitude_deg,longitude_deg\`; optional \`height_m\` | GeographicLib: UTM/UPS to geodetic, geodetic to the site frame (\`SiteGeodesy::toSite\`), the heading to a yaw by a point 1 m along it (geodesic direct problem) | the CSV's |
| \`images\` | \`--images DIR\` or \`--image-list FILE\` | none | \`--rate-hz\` |

Options: \`--survey-frames\` and \`--drive-frames\` choose the frames of each
output (\`all\`, \`even\`, \`odd\` or \`FIRST:END\`, END excluded), which splits
one sequence into a survey and a drive. \`--place-every-m N\` cuts a new place
every N metres of distance driven along the whole sequence (needs poses),
\`--place-every-frames K\` every K frames (default: one place); places are
named \`PREFIX-000\`, ... (\`--place-prefix\`), ids from 0, with an edge between
consecutive places; the drive's ground-truth place is the same cut, -1 where
the survey has no image of it. \`--origin LAT,LON[,H]\` sets the site origin
(default: a CSV's first frame, else 0,0,0), \`--site-name\` its name.
Capture times in the recording start at 1 s. Errors name the file and line:
a missing file or image, timestamps that do not increase, a pose count that
differs from the image count (exit 1).

## Results against the targets

| sequence | figure | target | measured | |
|---|---|---|---|---|
| KITTI 1, odd frames against the even | correct place | >= 95% | $(pct "$kcorrect" "$kframes") ($kcorrect of $kframes) | $(ok "$(awk -v a="$kcorrect" -v b="$kframes" 'BEGIN { print 100 * a / b }')" ">=" 95) |
| | metric pose | >= 90% | $(pct "$kmetric" "$kframes") ($kmetric of $kframes) | $(ok "$(awk -v a="$kmetric" -v b="$kframes" 'BEGIN { print 100 * a / b }')" ">=" 90) |
| | position error median | <= 0.10 m | $kpos m | $(ok "$kpos" "<=" 0.10) |
| | heading error median | <= 0.2 deg | $khead deg | $(ok "$khead" "<=" 0.2) |
| Nordland winter against summer, first $nall frames | correct place +-2 frames | >= 97% | $(pct "$ntol" "$nall") ($ntol of $nall; exact $nexact) | $(ok "$(awk -v a="$ntol" -v b="$nall" 'BEGIN { print 100 * a / b }')" ">=" 97) |
| | equal to \`camploc eval vpr\` | equal | eval vpr: $vtol within +-2, $vexact exact | $([[ $ntol == "$vtol" && $nexact == "$vexact" ]] && echo "equal" || echo "differs") |
| Nordland, 2000 frames | import (\`--survey\`) | < 10 s | $2 s | $(ok "$2" "<=" 10) |
| | import (\`--recording\`, frames re-encoded) | < 10 s | $3 s | $(ok "$3" "<=" 10) |

The import times are wall times of one run on a shared two-core machine
(they vary between runs: 0.3-0.7 s and 1.2-1.8 s were seen); the recording
writes each frame without its own fsync and syncs once at the end
(\`RecordingWriter::syncEachFrame\`), which with a sync per frame took 23 s.

KITTI wrong places: ${kmiss:-none}. Places are cut every 20 m along the
route (\`--place-every-m 20\`), so a frame a few decimetres past a border
shows nearly what the last survey images of the previous place show; stage
2's positions on those frames are as good as elsewhere. With 25 frames one
miss is 4%, so the 95% target allows one.

Nordland falls far short of 97%, and this is the model camplocd runs, not
the import: the daemon's HMM is the dissertation's (Table 4.1 transitions on
the site graph), and \`camploc eval vpr\` with the same settings gives the
same count frame for frame (here also the same as maximum likelihood: untempered
likelihoods of 512-value thumbnails outweigh the transitions). The 97.9% in
[topological.md](topological.md) (configuration E) needs three things the
daemon does not have: one place per frame over all 2000 frames (a site holds
place ids 0..250, published on CAN), transitions centred one place ahead
(\`--route-step 1\`) and SeqSLAM's local contrast over 30 places either side
(\`--local-contrast 30\`). Places of 10 frames (200 places, within the id
range) do not help: \`camploc eval vpr --place-size 10\` gives 5-9% for the
forward filter at likelihood scales 1e-4 to 1. Bringing route-ahead
transitions and local contrast into the Localizer is the way to the target.

## Settings, and where they were chosen

- KITTI, stage 1: \`--descriptor hog --pca 0 --components 1 --variance-floor 0.02\`
  (9 survey images per place); stage 2: every survey image a reference view
  (\`--geo-max-views 0 --geo-max-keypoints 0\`), 1000 SIFT keypoints each;
  camplocd's defaults otherwise (resection, 500 query keypoints at half
  size). Chosen on this sequence, in one try: there is no second KITTI
  sequence in \`../shared/datasets\` to check them on, so read the figures as
  a fit, not a held-out result.
- Nordland: \`camploc eval vpr\`'s defaults (thumbnail descriptor, one
  mixture component, variance floor 0.05, no tempering), which is what
  camplocd can run; nothing tuned. camplocd runs with
  \`detect_outliers: false\`: the outlier thresholds are learned from summer
  images, and every winter image falls outside them, so with the test on
  every frame is "lost" and no place is published.
- The first $nall frames, not 2000: a site holds at most 251 places.

## Commands

\`\`\`
# KITTI sequence 1: even frames -> survey (places every 20 m), odd -> 10 Hz recording
camploc import --format kitti --input ../shared/datasets/kitti/KITTI_sequence_1 \\
    --survey kitti/survey --recording kitti/drive --survey-frames even --drive-frames odd \\
    --place-every-m 20 --place-prefix street --site-name kitti-01 --rate-hz 10
camploc map build --survey kitti/survey/manifest.csv --site kitti/survey/site.yaml \\
    --out kitti/site.map --descriptor hog --pca 0 --components 1 --variance-floor 0.02 \\
    --geometric --geo-max-views 0 --geo-max-keypoints 0 --geo-max-features 1000
camplocd -c kitti/camplocd.yaml      # lock-step, stage 2 on, CAN to kitti/can.log
camploc replay report --can kitti/can.log --recording kitti/drive --map kitti/site.map \\
    --tum kitti/estimate.tum          # and kitti/estimate.tum.gt

# Nordland: summer -> survey (one place per frame), winter -> recording
camploc import --format images --images ../shared/datasets/nordland/summer --survey nordland/survey \\
    --survey-frames 0:$nall --place-every-frames 1 --place-prefix km --site-name nordland
camploc import --format images --images ../shared/datasets/nordland/winter --recording nordland/drive \\
    --drive-frames 0:$nall --place-every-frames 1 --site-name nordland --rate-hz 10
camploc map build --survey nordland/survey/manifest.csv --site nordland/survey/site.yaml \\
    --out nordland/site.map --descriptor thumbnail --components 1 --variance-floor 0.05
camplocd -c nordland/camplocd.yaml   # lock-step, stage 2 off, detect_outliers false
camploc replay report --can nordland/can.log --recording nordland/drive --map nordland/site.map --csv nordland/frames.csv
camploc eval vpr --dataset nordland --frames $nall
\`\`\`

camplocd's configuration (\`real_video_config\` in the script):

\`\`\`yaml
$(cat "$k/camplocd.yaml")
\`\`\`

## camploc replay report, KITTI

\`\`\`
$(cat "$k/report.txt")
\`\`\`

## camploc eval vpr, Nordland (the same $nall frames)

$(grep '^|\|^nordland' "$n/vpr.md")

camplocd on the same frames: $nexact exact, $ntol within +-2 frames, of $nall.
DOC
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
    real_video_doc "$out" "$survey_s" "$drive_s" > docs/real-video.md
    echo "wrote docs/real-video.md"
fi
