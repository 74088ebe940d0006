#!/usr/bin/env bash
# real_video.kitti / real_video.nordland: public recordings through camplocd
# (tools/real-video.sh's functions: import, map build, lock-step replay,
# replay report), with floors from measured runs (docs/real-video.md).
# Skips (exit 77) when the datasets folder is absent.
#   real_video_test.sh CAMPLOC CAMPLOCD SOURCE_DIR OUT CASE
set -euo pipefail
camploc=$1 camplocd=$2 root=$3 out=$4 case=$5
datasets=${CAMPLOC_DATASETS:-$root/../shared/datasets}
if [[ ! -d $datasets/kitti/KITTI_sequence_1 || ! -d $datasets/nordland/summer ]]; then
    echo "SKIP: public datasets not found in $datasets (set CAMPLOC_DATASETS)"
    exit 77
fi
. "$root/tools/real-video.sh"
fail=0
check() {  # NAME VALUE OP BOUND
    if ! awk -v v="$2" -v b="$4" -v op="$3" 'BEGIN { exit !(op == "<=" ? v <= b : op == "==" ? v == b : v >= b) }'; then
        echo "FAIL: $1 is $2, expected $3 $4"
        fail=1
    else
        echo "ok: $1 is $2 ($3 $4)"
    fi
}
case $case in
kitti)
    real_video_kitti "$out" >/dev/null
    # frames.csv: truth_place 6, est_place 7, place_correct 12, position_error_m 13,
    # heading_error_deg 14, pose_source 18 (0: continuous pose).
    median() {  # column of frames.csv: the median of its non-empty values
        awk -F, -v c="$1" 'NR > 1 && $c != "" { print $c }' "$out/frames.csv" | sort -g |
            awk '{ v[NR] = $1 } END { print NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
    }
    read -r frames correct metric < <(awk -F, 'NR > 1 { n++; c += $12; if ($13 != "") m++ }
        END { printf "%d %d %d\n", n, c, m }' "$out/frames.csv")
    pos=$(median 13) head=$(median 14)
    check "frames" "$frames" "==" 25
    # Measured 23 of 25 (the two misses within 0.6 m of a place border); a
    # constant answer gets at most 9 (the largest place).
    check "frames with the correct place" "$correct" ">=" 20
    check "frames with a metric pose" "$metric" ">=" 22
    check "position error median (m)" "$pos" "<=" 0.10
    check "heading error median (deg)" "$head" "<=" 0.2
    # The TUM export: one line per metric pose, read back and paired with its
    # ground truth by timestamp.
    tum=$(grep -vc '^#' "$out/estimate.tum")
    check "TUM estimated poses" "$tum" "==" "$metric"
    tumpos=$(awk 'FNR == 1 && NR != 1 { f = 2 } /^#/ { next }
        f != 2 { x[$1] = $2; y[$1] = $3; next }
        ($1 in x) { n++; d = sqrt((x[$1] - $2)^2 + (y[$1] - $3)^2); if (d > m) m = d }
        END { printf "%.3f\n", n == 0 ? 99 : m }' "$out/estimate.tum" "$out/estimate.tum.gt")
    check "TUM largest position error (m)" "$tumpos" "<=" 0.5
    ;;
nordland)
    real_video_nordland "$out" 250 >/dev/null
    read -r _ _ exact _ tolerant _ _ < "$out/daemon.txt"
    vpr_exact=$(awk -F'|' '/^\| hmm-forward/ { split($3, a, "("); split(a[2], b, "/"); print b[1] }' "$out/vpr.md")
    vpr_tolerant=$(awk -F'|' '/^\| hmm-forward/ { split($4, a, "("); split(a[2], b, "/"); print b[1] }' "$out/vpr.md")
    # The daemon runs the same model and filter as the evaluation: the same
    # count, frame for frame (measured 28 exact, 35 within +-2, of 250).
    check "camplocd exact place (frames)" "$exact" "==" "$vpr_exact"
    check "camplocd place within +-2 frames" "$tolerant" "==" "$vpr_tolerant"
    # Chance within +-2 is 5 of 250 frames.
    check "camplocd place within +-2 frames (floor)" "$tolerant" ">=" 25
    ;;
*)
    echo "real_video_test.sh: unknown case '$case'" >&2
    exit 2
    ;;
esac
((fail == 0)) || exit 1
echo "ok: real video through camplocd ($case)"
