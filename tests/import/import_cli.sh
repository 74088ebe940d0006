#!/usr/bin/env bash
# cli.import_*: camploc import on small sequences made here (grey PGM images
# written with printf, TUM trajectories, GNSS CSVs), one case per ctest test:
# what a good import writes, and the error each bad input gets (missing
# files, unsorted timestamps, mismatched counts) with its non-zero exit.
#   import_cli.sh CAMPLOC OUT CASE
set -euo pipefail
camploc=$1 out=$2/$3 case=$3
rm -rf "$out" && mkdir -p "$out"
cd "$out"

# image NAME VALUE: an 8x6 grey image of one value (binary PGM).
image() {
    { printf 'P5\n8 6\n255\n'; for _ in $(seq 48); do printf "\\$(printf '%03o' "$2")"; done; } > "$1"
}
images() {  # FOLDER COUNT
    mkdir -p "$1"
    for i in $(seq 0 $(($2 - 1))); do image "$(printf '%s/%06d.pgm' "$1" "$i")" $((40 + 20 * i)); done
}
camera_yaml() {
    printf 'camera:\n  width_px: 8\n  height_px: 6\n  fx_px: 10\n  fy_px: 10\n  cx_px: 3.5\n  cy_px: 2.5\n' > camera.yaml
}
# A TUM trajectory of N poses 1 m apart along the world z (the camera's
# forward axis; y down is the vertical), at 10 Hz.
tum() {  # N [unsorted]
    echo "# timestamp tx ty tz qx qy qz qw"
    for i in $(seq 0 $(($1 - 1))); do
        t=$(awk -v i="$i" 'BEGIN { printf "%.3f", 100 + 0.1 * i }')
        if [[ ${2:-} == unsorted && $i == 2 ]]; then t=100.050; fi
        echo "$t 0 0 $i 0 0 0 1"
    done
}
# expect_error MESSAGE-REGEX COMMAND...: the command fails (non-zero) and
# its stderr matches.
expect_error() {
    local pattern=$1 rc=0
    shift
    "$@" >stdout.txt 2>stderr.txt || rc=$?
    if ((rc == 0)); then
        echo "FAIL: expected a non-zero exit from: $*"; cat stdout.txt stderr.txt; exit 1
    fi
    if ! grep -Eq -- "$pattern" stderr.txt; then
        echo "FAIL: expected stderr to match '$pattern', got:"; cat stderr.txt; exit 1
    fi
    echo "ok: exit $rc, $(grep -E -- "$pattern" stderr.txt | head -1)"
}
# field FILE LINE COLUMN [SEPARATOR]: one field of one line.
field() { awk -F"${4:-,}" -v l="$2" -v c="$3" 'NR == l { print $c }' "$1"; }
check_near() {  # NAME VALUE EXPECTED TOLERANCE
    if ! awk -v v="$2" -v e="$3" -v t="$4" 'BEGIN { d = v - e; if (d < 0) d = -d; exit !(d <= t) }'; then
        echo "FAIL: $1 is $2, expected $3 +- $4"; exit 1
    fi
}

case $case in
tum_good)
    images img 6
    camera_yaml
    tum 6 > traj.txt
    "$camploc" import --format tum --input traj.txt --images img --camera camera.yaml \
        --survey survey --recording drive --survey-frames even --drive-frames odd \
        --place-every-m 2 --place-prefix seg
    # 6 poses 1 m apart: places 0 (0, 1 m), 1 (2, 3 m), 2 (4, 5 m); even
    # frames in the survey, odd ones in the recording at their own times.
    [[ $(wc -l < survey/manifest.csv) == 4 ]] || { echo "FAIL: expected 3 survey images"; exit 1; }
    grep -q 'name: seg-002' survey/site.yaml || { echo "FAIL: expected place seg-002"; cat survey/site.yaml; exit 1; }
    grep -q '\[1, 2\]' survey/site.yaml || { echo "FAIL: expected edge [1, 2]"; exit 1; }
    grep -q 'fx_px: 10' survey/camera.yaml || { echo "FAIL: expected camera.yaml"; exit 1; }
    # Manifest row 3 = frame 2, 2 m forward. Levelled: up is the world -y,
    # x the world x, so forward (world z) is the site's +y and yaw 90 deg.
    check_near "frame 2 x (m)" "$(field survey/manifest.csv 3 3)" 0 1e-6
    check_near "frame 2 y (m)" "$(field survey/manifest.csv 3 4)" 2 1e-6
    check_near "frame 2 yaw (deg)" "$(field survey/manifest.csv 3 5)" 90 1e-4
    [[ $(field survey/manifest.csv 3 2) == 1 ]] || { echo "FAIL: frame 2 expected in place 1"; exit 1; }
    # Recording: frames 1, 3, 5; capture times 0.2 s apart from 1 s; places 0, 1, 2.
    [[ $(grep -vc '^#' drive/index.tsv) == 3 ]] || { echo "FAIL: expected 3 recorded frames"; exit 1; }
    [[ $(field drive/index.tsv 3 2 '\t') == 1200000000 ]] || { echo "FAIL: frame 3 expected at 1.2 s"; cat drive/index.tsv; exit 1; }
    [[ $(field drive/index.tsv 4 7 '\t') == 2 ]] || { echo "FAIL: frame 5 expected in place 2"; exit 1; }
    grep -q 'pixel_format: gray8' drive/recording.yaml || { echo "FAIL: expected gray8"; exit 1; }
    echo "ok: tum import"
    ;;
csv_latlon)
    images img 3
    # Longyearbyen; frame 1 is 1e-4 degree (11.17 m at 78.2 N) north of the
    # origin, frame 2 1e-4 degree east of it (2.28 m); headings east,
    # north, west.
    { echo "image,timestamp_s,latitude_deg,longitude_deg,heading_deg,height_m"
      echo "img/000000.pgm,5.0,78.2232,15.6267,90,20"
      echo "img/000001.pgm,5.5,78.2233,15.6267,0,20"
      echo "img/000002.pgm,6.0,78.2232,15.6268,270,20"; } > gnss.csv
    "$camploc" import --format csv --input gnss.csv --survey survey --recording drive
    check_near "frame 0 x (m)" "$(field survey/manifest.csv 2 3)" 0 1e-3
    check_near "frame 1 y (m)" "$(field survey/manifest.csv 3 4)" 11.17 0.02
    check_near "frame 1 x (m)" "$(field survey/manifest.csv 3 3)" 0 1e-3
    check_near "frame 2 x (m)" "$(field survey/manifest.csv 4 3)" 2.28 0.01
    check_near "frame 0 yaw (deg, heading 90 = east)" "$(field survey/manifest.csv 2 5)" 0 0.01
    check_near "frame 1 yaw (deg, heading 0 = north)" "$(field survey/manifest.csv 3 5)" 90 0.01
    check_near "frame 2 yaw (deg, heading 270 = west)" "$(awk -v y="$(field survey/manifest.csv 4 5)" 'BEGIN { if (y < 0) y += 360; print y }')" 180 0.01
    grep -q 'latitude_deg: 78.2232' survey/site.yaml || { echo "FAIL: expected the first frame as origin"; cat survey/site.yaml; exit 1; }
    [[ $(field drive/index.tsv 3 2 '\t') == 1500000000 ]] || { echo "FAIL: frame 1 expected at 1.5 s"; cat drive/index.tsv; exit 1; }
    echo "ok: csv lat/lon import"
    ;;
csv_utm)
    images img 2
    # Zone 33n on its central meridian: no grid convergence, scale 0.9996,
    # so 10 m of northing is 10.004 m on the ground.
    { echo "image,timestamp_s,easting_m,northing_m,heading_deg"
      echo "img/000000.pgm,1,500000,8680000,0"
      echo "img/000001.pgm,2,500000,8680010,0"; } > gnss.csv
    "$camploc" import --format csv --input gnss.csv --utm-zone 33n --survey survey
    check_near "frame 1 y (m)" "$(field survey/manifest.csv 3 4)" 10.004 0.002
    check_near "frame 1 x (m)" "$(field survey/manifest.csv 3 3)" 0 0.001
    check_near "frame 1 yaw (deg)" "$(field survey/manifest.csv 3 5)" 90 0.001
    expect_error "easting/northing need their zone: give --utm-zone" \
        "$camploc" import --format csv --input gnss.csv --survey survey2
    ;;
missing_kitti_poses)
    images seq/image_l 2
    printf '700 0 600 0 0 700 180 0 0 0 1 0\n' > seq/calib.txt
    expect_error "seq/poses.txt: KITTI poses file not found" \
        "$camploc" import --format kitti --input seq --survey survey
    ;;
missing_image)
    images img 3
    camera_yaml
    tum 3 > traj.txt
    printf '100.0 img/000000.pgm\n100.1 img/000001.pgm\n100.2 img/000009.pgm\n' > list.txt
    expect_error "list.txt:3: image .*img/000009.pgm not found" \
        "$camploc" import --format tum --input traj.txt --image-list list.txt --camera camera.yaml --survey survey
    ;;
unsorted_tum)
    images img 4
    camera_yaml
    tum 4 unsorted > traj.txt
    expect_error "traj.txt:4: timestamp 100.050000 s is not after the previous frame's 100.100000 s" \
        "$camploc" import --format tum --input traj.txt --images img --camera camera.yaml --survey survey
    ;;
unsorted_csv)
    images img 2
    { echo "image,timestamp_s,latitude_deg,longitude_deg,heading_deg"
      echo "img/000000.pgm,7,78.2232,15.6267,0"
      echo "img/000001.pgm,7,78.2233,15.6267,0"; } > gnss.csv
    expect_error "gnss.csv:3: timestamp 7.000000 s is not after the previous frame's 7.000000 s" \
        "$camploc" import --format csv --input gnss.csv --survey survey
    ;;
count_tum)
    images img 2
    camera_yaml
    tum 3 > traj.txt
    expect_error "traj.txt: 3 poses, but img holds 2 images; expected one pose per image" \
        "$camploc" import --format tum --input traj.txt --images img --camera camera.yaml --survey survey
    ;;
count_kitti)
    # KITTI's own layout: image_0/, and calib.txt lines named "P0:", "P1:".
    images seq/image_0 3
    printf 'P0: 700 0 600 0 0 700 180 0 0 0 1 0\nP1: 700 0 600 -380 0 700 180 0 0 0 1 0\n' > seq/calib.txt
    for i in 0 1; do echo "1 0 0 0 0 1 0 0 0 0 1 $i"; done > seq/poses.txt
    expect_error "poses.txt: 2 poses, but .*image_0 has 3 images; expected one pose per image" \
        "$camploc" import --format kitti --input seq --survey survey
    ;;
kitti_layout)
    # KITTI's own layout: image_0/, calib.txt lines named "P0:" ...; the
    # first projection matrix gives the intrinsics.
    images seq/image_0 2
    printf 'P0: 700 0 600 0 0 710 180 0 0 0 1 0\nP1: 1 0 0 0 0 1 0 0 0 0 1 0\n' > seq/calib.txt
    for i in 0 1; do echo "1 0 0 0 0 1 0 0 0 0 1 $i"; done > seq/poses.txt
    "$camploc" import --format kitti --input seq --survey survey --recording drive --rate-hz 10
    grep -q 'fx_px: 700$' survey/camera.yaml && grep -q 'fy_px: 710$' survey/camera.yaml &&
        grep -q 'cx_px: 600$' survey/camera.yaml && grep -q 'cy_px: 180$' survey/camera.yaml ||
        { echo "FAIL: expected fx 700 fy 710 cx 600 cy 180 from P0"; cat survey/camera.yaml; exit 1; }
    grep -q 'image_0/000001.pgm' survey/manifest.csv || { echo "FAIL: expected image_0's images"; exit 1; }
    check_near "frame 1 y (m)" "$(field survey/manifest.csv 3 4)" 1 1e-6
    echo "ok: kitti layout import"
    ;;
bad_range)
    images img 4
    expect_error "--drive-frames '2:9': expected FIRST:END with 0 <= FIRST < END <= 4" \
        "$camploc" import --format images --images img --recording drive --rate-hz 10 --drive-frames 2:9
    ;;
no_rate)
    images img 2
    expect_error "the sequence has no timestamps; give the frame rate with --rate-hz" \
        "$camploc" import --format images --images img --recording drive
    ;;
*)
    echo "import_cli.sh: unknown case '$case'" >&2
    exit 2
    ;;
esac
