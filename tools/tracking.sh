#!/usr/bin/env bash
# The pose tracker on drives: camplocd in lock-step replay with the tracker
# off, camera only, and with the drive system's odometry (recorded by the
# simulator beside the frames), scored with `camploc replay report`, on the
# sample camp's three routes. Regenerates docs/tracking.md and
# docs/tracking-time.png.
#
#   tools/tracking.sh            build, survey, map, drives, 29 replays
#                                (about 10 minutes on two cores)
#
# Which figures were tuned on what: the tracker's settings were chosen on
# the `kidnap` drive (the demo's); `supply-run` and `camp-tour` (seed 2)
# were not looked at while choosing them.
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-}" in
    -h | --help) sed -n '2,13p' "$0"; exit 0 ;;
    "") ;;
    *) echo "tracking.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
esac

jobs=${JOBS:-$(nproc)}
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j "$jobs" --target camplocd camploc
camploc=$PWD/build/tools/camploc
camplocd=$PWD/build/daemon/camplocd
. tools/sample-camp.sh
out=$PWD/out/tracking
rm -rf "$out"
mkdir -p "$out"

echo "== survey and map (the demo's)"
sample_camp_survey "$out/survey" >/dev/null
sample_camp_map "$out/survey" "$out/site.map" >/dev/null

echo "== drives (with the drive system's odometry beside the frames)"
# Every drive moves as a tracked rover does (`--motion rover`: accelerating
# and braking, arcs as well as turns on the spot).
sample_camp_drive "$out/kidnap" 5 --odometry --motion rover >/dev/null
for route in supply-run camp-tour; do
    "$camploc" sim drive "$sample_camp_scene" -o "$out/$route" --route-name "$route" \
        --rate-hz 5 --seed 2 --odometry --motion rover >/dev/null
done

# Faults: whiteouts and the three odometry faults, each twice or more, on
# supply-run (seed 3), scored as windows of the replay (seconds from the
# first frame); the same drive with faultless odometry (faults-clean: the
# same frames) says what the faults themselves did.
whiteouts=(30:40 150:160)
dropouts=(60:62 180:182)
freezes=(90:95 210:215)
wilds=(120 240 270)
faults=()
fault_args=()
for w in "${whiteouts[@]}"; do faults+=("whiteout:$w"); done
for w in "${dropouts[@]}"; do faults+=("odometry-dropout:$w"); fault_args+=(--odometry-dropout "$w"); done
for w in "${freezes[@]}"; do faults+=("frozen-yaw-rate:$w"); fault_args+=(--odometry-freeze "$w"); done
for t in "${wilds[@]}"; do faults+=("wild-speed:$t:$t.4"); fault_args+=(--odometry-wild "$t"); done
whiteout_args=()
for w in "${whiteouts[@]}"; do whiteout_args+=(--whiteout "$w"); done
for d in faults faults-clean; do
    extra=()
    [[ $d == faults ]] && extra=("${fault_args[@]}")
    "$camploc" sim drive "$sample_camp_scene" -o "$out/$d" --route-name supply-run \
        --rate-hz 5 --seed 3 --odometry --motion rover "${whiteout_args[@]}" "${extra[@]}" \
        >/dev/null
done

# replay DRIVE LABEL TRACKER ODOMETRY [KEY: VALUE ...]: camplocd lock-step
# into $out/DRIVE-LABEL, then the report (text and CSV). TRACKER on|off is
# localizer.tracker; ODOMETRY yes plays the drive's odometry.log (an
# odometry: section), no leaves the tracker camera only; the KEY: VALUE
# items go into the localizer: section.
replay() {
    local drive=$1 label=$2 tracker=$3 odometry=$4
    shift 4
    local dir=$out/$drive-$label
    mkdir -p "$dir"
    {
        cat <<YAML
map: $out/site.map
camera:
  driver: recording
  recording: {path: $out/$drive, mode: lockstep}
can:
  transport: candump
  interface: can0
  log: {output: $dir/can.log}
YAML
        [[ $odometry == yes ]] && printf 'odometry:\n  protocol: j1939\n'
        echo "localizer:"
        echo "  stage2: true"
        echo "  tracker: $([[ $tracker == on ]] && echo true || echo false)"
        for item in "$@"; do echo "  $item"; done
    } >"$dir/camplocd.yaml"
    echo "== camplocd: $drive, $label"
    "$camplocd" -c "$dir/camplocd.yaml" 2>"$dir/camplocd.err"
    local plot=()
    [[ $drive == kidnap && $label == odometry ]] && plot=(--plot-time "$out/time.png")
    if [[ $drive == faults || $drive == faults-clean ]]; then
        local w
        for w in "${faults[@]}"; do plot+=(--window "$w"); done
    fi
    "$camploc" replay report --can "$dir/can.log" --recording "$out/$drive" \
        --map "$out/site.map" --csv "$dir/frames.csv" "${plot[@]}" >"$dir/report.txt"
}
for drive in kidnap supply-run camp-tour; do
    replay "$drive" off off no
    replay "$drive" camera on no
    replay "$drive" odometry on yes
done
replay faults odometry on yes
replay faults-clean odometry on yes
# Chosen on kidnap, camera only: the fix sigma scale and the sigma bound
# (the defaults, scale 2 and bound 3 m, are the "camera" run).
grid=("1 1.5" "2 1.5" "3 1.5" "1 3" "3 3" "2 2" "2 4" "2 6")
for g in "${grid[@]}"; do
    set -- $g
    replay kidnap "scale-$1-bound-$2" on no "tracker_fix_sigma_scale: $1" "tracker_max_sigma_m: $2"
done
# Chosen on kidnap, with odometry: the samples' sigmas (speed m/s, yaw rate
# rad/s; the defaults 0.4 and 0.05 are the "odometry" run) and the kidnapping
# check's distance (30 m).
odo_grid=("0.05 0.01" "0.2 0.03" "0.8 0.05")
for g in "${odo_grid[@]}"; do
    set -- $g
    replay kidnap "odometry-$1-$2" on yes "tracker_odometry_speed_sigma: $1" \
        "tracker_odometry_yaw_rate_sigma: $2"
done
for d in 10 20; do
    replay kidnap "odometry-kidnap-$d" on yes "tracker_kidnap_distance_m: $d"
done
# With odometry: how many of stage 2's cell answers of the place stage 1
# names instead end a track (0, never, the default, is the "odometry" run;
# 1 was the default before). Chosen looking at all three drives.
for n in 1 3; do
    for drive in kidnap supply-run camp-tour; do
        replay "$drive" "odometry-cells-$n" on yes "tracker_challenger_cell_answers_odometry: $n"
    done
done
# Chosen on kidnap, camera only: how long a track goes without a fix before
# stage 2 also looks where stage 1 says (0.5 s, the default, is the "camera"
# run; 0 never).
for a in 0 1 2; do
    replay kidnap "search-$a" on no "tracker_search_after_s: $a"
done
# Chosen on kidnap, with odometry: how far past its edge the tracked
# position goes before the place changes (0.2 m, the default, is the
# "odometry" run).
for h in 0 0.5 1; do
    replay kidnap "odometry-hysteresis-$h" on yes "place_hysteresis_m: $h"
done
# ... and 0.5 m (the default before) on the held-out drives.
for drive in supply-run camp-tour; do
    replay "$drive" "odometry-hysteresis-0.5" on yes "place_hysteresis_m: 0.5"
done

# figure DIR: one table row's cells from a report and its CSV.
figures() {
    local r=$1/report.txt
    local place edge poses cont median
    place=$(sed -n 's/^correct place  *\([0-9.]*\) %.*/\1/p' "$r")
    edge=$(sed -n 's/^correct place by distance.*0-3 m: \([0-9.]*\) %.*/\1/p' "$r")
    poses=$(sed -n 's/^pose on \([0-9.]*\) %.*/\1/p' "$r")
    cont=$(sed -n 's/^frames with a site position .*(\([0-9]*\) continuous poses.*/\1/p' "$r")
    median=$(sed -n 's/^continuous poses  *[0-9]*: position median \([0-9.]*\) m, p90 \([0-9.]*\) m, \([0-9.]*\) % within 3 sigma.*/\1 | \2 | \3/p' "$r")
    # Frames whose published pose was the tracker's prediction (Mode 6).
    local dr
    dr=$(awk -F, 'NR > 1 && $8 == 6' "$1/frames.csv" | wc -l)
    # Every published position, cell answers included: what the vehicle
    # controller gets.
    local all
    all=$(sed -n 's/^position error  *median \([0-9.]*\) m, p90 \([0-9.]*\) m.*/\1 | \2/p' "$r")
    echo "$place | $edge | $poses | $cont | $dr | $median | $all"
}

{
    echo "# The pose tracker on drives"
    echo
    echo "Generated by \`tools/tracking.sh\` (do not edit by hand; run it again)."
    echo "camplocd replays each drive of the sample camp in lock-step with the"
    echo "pose tracker off and on (\`localizer.tracker\`, on by default) against"
    echo "the demo's map; \`camploc replay report\` scores every frame."
    echo
    echo "The tracker (\`localize::PoseTracker\`, docs/architecture.md) is a"
    echo "Kalman filter on the rover's planar pose and velocity (with the"
    echo "odometry's speed scale and yaw-rate bias): stage-2 continuous poses"
    echo "applied at their frame's capture time through a chi-square gate"
    echo "(restarted after three rejected fixes in a row that agree among"
    echo "themselves on where the rover is), predicted with a"
    echo "constant-velocity model or, where the drive system sends it, with"
    echo "wheel speed and yaw rate from CAN. No tracked pose is published past"
    echo "a 3 m position sigma. While it tracks, the place is the one whose"
    echo "extent holds the tracked position (0.2 m hysteresis) and stage 2 runs"
    echo "there. Stage 1 confident of a place more than 30 m away makes that"
    echo "place the challenger: stage 2 runs there on every other frame, a fix"
    echo "confirming the track forgives stage 1, and a continuous pose of the"
    echo "challenger (stage 1 having named it twice) ends the track, which"
    echo "starts again there (a kidnapping); a cell answer there does too"
    echo "when the track is camera only, never when odometry carries it."
    echo
    echo "Tuned on: all on \`kidnap\`. The acceleration noise (0.5 m/s^2) from a"
    echo "3 x 3 grid (0.25 / 0.5 / 1 m/s^2 by sigma bound 0.75 / 1.5 / 3 m) with"
    echo "each fix's sigma as stage 2 gives it; then the fix sigma scale"
    echo "(\`localizer.tracker_fix_sigma_scale\`, 2: each stage-2 fix's sigma"
    echo "doubled in the tracker) and the sigma bound"
    echo "(\`localizer.tracker_max_sigma_m\`, 3 m) from the table below."
    echo "\`supply-run\` and \`camp-tour\` are held out: the same camp and map,"
    echo "other routes, seed 2 (camp-tour's replay showed why stage 1 ended good"
    echo "tracks, which led to the challenger below: it is held out for the"
    echo "settings, not for that design). Those choices were made when the"
    echo "drives moved in straight legs at constant speed; every drive here"
    echo "now moves as a tracked rover does (\`sim drive --motion rover\`), and"
    echo "the settings were not chosen again on these drives (the grids below"
    echo "are re-measured on them)."
    echo
    echo "| drive | tracker | correct place % | within 3 m of an edge % | pose on % of frames after the first | metric poses | of them dead reckoning | metric position median m | p90 m | within 3 sigma % | every published position: median m | p90 m |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
    for drive in kidnap supply-run camp-tour; do
        echo "| $drive | off | $(figures "$out/$drive-off") |"
        echo "| $drive | camera only | $(figures "$out/$drive-camera") |"
        echo "| $drive | camera + odometry | $(figures "$out/$drive-odometry") |"
    done
    echo
    echo "\"pose on\" counts every site position, cell answers included; the"
    echo "metric poses are the continuous ones (stage 2's own and the"
    echo "tracker's, which go out as continuous poses with their grown sigma;"
    echo "LocalizationStatus Mode 6, dead reckoning, marks the tracker's"
    echo "predictions on frames without a fix of their own)."
    echo
    echo "## Choosing the fix sigma scale and the sigma bound (kidnap only)"
    echo
    echo "Chosen when the drives still moved in straight legs at constant"
    echo "speed: stage 2's own sigmas come from one frame's inliers and, taken"
    echo "as they were, too few of the tracker's metric poses were within 3"
    echo "sigma; scale 2 was the smallest with at least 95 % there, and the 3 m"
    echo "bound let the tracked pose (its sigma published with it) replace the"
    echo "cell answers that widened fixes brought back. On the rover drives"
    echo "below (accelerating, braking, arcs) no setting reaches 95 % camera"
    echo "only: the constant-velocity model's noise (0.5 m/s^2, chosen on the"
    echo "straight legs) is too small for them, and it has not been chosen"
    echo "again. The position error of every published pose, the figure the"
    echo "vehicle controller lives with, is in the last two columns."
    echo
    echo "| fix sigma scale | sigma bound m | correct place % | within 3 m of an edge % | pose on % of frames after the first | metric poses | of them dead reckoning | metric position median m | p90 m | within 3 sigma % | every published position: median m | p90 m |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
    for g in "1 1.5" "2 1.5" "3 1.5" "1 3" "2 3" "3 3" "2 2" "2 4" "2 6"; do
        set -- $g
        local_dir=$out/kidnap-scale-$1-bound-$2
        [[ $g == "2 3" ]] && local_dir=$out/kidnap-camera
        echo "| $1 | $2 | $(figures "$local_dir") |"
    done
    echo
    echo "## Choosing the odometry's weights and the kidnapping distance (kidnap only)"
    echo
    echo "The simulated odometry (\`camploc sim drive --odometry\`: 50 Hz CCVS1 and"
    echo "VDC2, wheel speed 3 % fast, yaw-rate bias 0.005 rad/s, white noise"
    echo "0.02 m/s and 0.003 rad/s, slip 0.05 m/s while turning) is far less"
    echo "noisy than the weights (0.4 m/s, 0.05 rad/s), chosen when the drives"
    echo "still started, stopped and turned from one frame to the next (99.7 %"
    echo "within 3 sigma there, against 84.1 % for 0.05 / 0.01). On the rover"
    echo "drives the grid is flat in coverage (91-95 %) and the narrower"
    echo "weights give the lower errors; not chosen again. The kidnapping"
    echo "distance: stage 1 naming a place not next to the tracked one, a place"
    echo "20 m away across a corner, is not evidence of a kidnapping; only"
    echo "places beyond the distance below are challengers. It was chosen when"
    echo "one cell answer of a challenger ended a track with odometry (every"
    echo "published position's median 0.419 / 0.229 / 0.217 m for none / 20 /"
    echo "30 m); now that only a continuous pose of it does (below), the"
    echo "distance makes no difference on kidnap."
    echo
    echo "| speed sigma m/s | yaw-rate sigma rad/s | kidnapping distance m | correct place % | within 3 m of an edge % | pose on % of frames after the first | metric poses | of them dead reckoning | metric position median m | p90 m | within 3 sigma % | every published position: median m | p90 m |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    for g in "0.05 0.01" "0.2 0.03" "0.4 0.05" "0.8 0.05"; do
        set -- $g
        local_dir=$out/kidnap-odometry-$1-$2
        [[ $g == "0.4 0.05" ]] && local_dir=$out/kidnap-odometry
        echo "| $1 | $2 | 30 | $(figures "$local_dir") |"
    done
    for d in 10 20; do
        echo "| 0.4 | 0.05 | $d | $(figures "$out/kidnap-odometry-kidnap-$d") |"
    done
    echo
    echo "## Choosing when stage 1 ends a track (kidnap only)"
    echo
    echo "Stage 1 alone used to end a track when it named a place more than"
    echo "30 m away twice in a row: on the drives that dropped good tracks at"
    echo "places' edges, where stage 1 names a wrong place for many frames,"
    echo "and what followed were cell answers of the wrong place, tens of"
    echo "metres off (before this change, with odometry: kidnap 13.1 m,"
    echo "supply-run 13.6 m, camp-tour 54.9 m p90 of every published"
    echo "position). The cause was found on camp-tour's replay, so camp-tour"
    echo "is not a clean held-out drive for this choice; supply-run still is."
    echo "Now stage 2 has to see the challenger too: one continuous pose"
    echo "there beyond the track's gate (\`localizer.tracker_challenger_fixes\`,"
    echo "1, chosen on the straight-leg drives from 1 / 2 / 3 verified views:"
    echo "p90 of every published position on kidnap 6.8 m against 11.1 and"
    echo "11.5 m), or cell answers there (a verified view without a"
    echo "continuous pose). Cell answers are weak evidence: their sigma is"
    echo "7-9 m, and where stage 1 names a wrong place for many frames stage 2"
    echo "verifies views of that place too, for as many frames (inliers alike"
    echo "for right and wrong views: a median of 13-14). With one cell answer"
    echo "enough, 18 of the 20 track ends on supply-run and camp-tour with"
    echo "odometry were good tracks (error under 1 m), the other two 1.8 and"
    echo "25.6 m off, all ended by a cell answer of a wrong place, and"
    echo "then cell answers 50-170 m off until stage 2 had a continuous pose"
    echo "again. A track the drive system's odometry carries (a wheel speed"
    echo "within the last second) now ends on cell answers only as"
    echo "\`localizer.tracker_challenger_cell_answers_odometry\` says (default"
    echo "0, never); a camera-only one still on one"
    echo "(\`localizer.tracker_challenger_cell_answers\`, 1). This was chosen"
    echo "looking at all three drives, so none of them is held out for it:"
    echo
    echo "| drive | cell answers that end a track with odometry | correct place % | within 3 m of an edge % | pose on % of frames after the first | metric poses | of them dead reckoning | metric position median m | p90 m | within 3 sigma % | every published position: median m | p90 m | kidnapping: frames to the right place |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    for drive in kidnap supply-run camp-tour; do
        for n in 0 1 3; do
            local_dir=$out/$drive-odometry-cells-$n
            [[ $n == 0 ]] && local_dir=$out/$drive-odometry
            reloc=$(sed -n 's/^relocalization after kidnapping: frame [0-9]* to place [0-9]*: \([0-9]*\) frames.*/\1/p' "$local_dir/report.txt")
            echo "| $drive | $n$([[ $n == 0 ]] && echo ' (never)') | $(figures "$local_dir") | ${reloc:--} |"
        done
    done
    echo
    echo "Never costs the kidnapping's recovery with odometry: after the"
    echo "teleport the rover stands still, stage 2 verifies views of the new"
    echo "place on most frames but gives a continuous pose there only after"
    echo "about 50, and meanwhile the old track goes out as relocalizing with"
    echo "a sigma of about 63 m (within 3 sigma of the truth). Camera only the"
    echo "recovery is as before."
    echo
    echo "![error and 3 sigma over the kidnap drive, tracker on with odometry](tracking-time.png)"
    echo
    echo "## When stage 2 also looks where stage 1 says (kidnap only, camera only)"
    echo
    echo "A track without fixes may lag behind the rover (its velocity came"
    echo "from one fix and a prior, or the rover stopped or turned), and its"
    echo "place's views are then not the ones the camera sees: stage 2 keeps"
    echo "failing there while stage 1 names the right place, a neighbour, which"
    echo "does not challenge the track. After \`localizer.tracker_search_after_s\`"
    echo "without a fix, stage 2 runs in stage 1's place on every other frame."
    echo "Found on the bench's sparse map (20 survey views a place, 8 m/s), where"
    echo "it took the lock-step continuous poses' median from 9.0 to 6.6 m; on"
    echo "the sample camp's drives, whose tracks seldom go half a second without"
    echo "a fix, it changes little:"
    echo
    echo "| seconds without a fix | correct place % | within 3 m of an edge % | pose on % of frames after the first | metric poses | of them dead reckoning | metric position median m | p90 m | within 3 sigma % | every published position: median m | p90 m |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|"
    for a in 0 0.5 1 2; do
        local_dir=$out/kidnap-search-$a
        [[ $a == 0.5 ]] && local_dir=$out/kidnap-camera
        echo "| $a$([[ $a == 0 ]] && echo ' (never)') | $(figures "$local_dir") |"
    done
    echo
    echo "0.5 s gives the lowest p90 of the metric poses and the lowest median"
    echo "of every published position on kidnap. On the held-out drives, camera"
    echo "only, against never (the last run of this script before it): supply-run"
    echo "correct place 85.8 -> 86.1 %, within 3 m of an edge 72.9 -> 74.6 %;"
    echo "camp-tour correct place 80.0 -> 79.4 %, pose on 93.6 -> 92.3 %: a cost"
    echo "there, where stage 2 in stage 1's place finds nothing and the tracked"
    echo "place is asked half as often."
    echo
    echo "## How far past an edge the place changes (chosen on kidnap, with odometry)"
    echo
    echo "While it tracks, the published place is the one whose extent holds"
    echo "the tracked position, changed only once the position is"
    echo "\`localizer.place_hysteresis_m\` past the edge (so that a rover"
    echo "driving along an edge does not flip between two places). Every"
    echo "frame from the edge to there names the place the rover has left;"
    echo "with odometry the tracked position is a decimetre or so off, so the"
    echo "0.5 m set by hand before cost about two frames at every crossing."
    echo "Chosen on kidnap from the rows below (0.2 m: most of what 0 gains,"
    echo "some margin against flipping); supply-run and camp-tour are held out"
    echo "(0.2 m, the default, against 0.5 m):"
    echo
    echo "| drive | hysteresis m | correct place % | within 3 m of an edge % | pose on % of frames after the first | metric poses | of them dead reckoning | metric position median m | p90 m | within 3 sigma % | every published position: median m | p90 m |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
    for h in 0 0.2 0.5 1; do
        local_dir=$out/kidnap-odometry-hysteresis-$h
        [[ $h == 0.2 ]] && local_dir=$out/kidnap-odometry
        echo "| kidnap | $h | $(figures "$local_dir") |"
    done
    for drive in supply-run camp-tour; do
        echo "| $drive (held out) | 0.2 | $(figures "$out/$drive-odometry") |"
        echo "| $drive (held out) | 0.5 | $(figures "$out/$drive-odometry-hysteresis-0.5") |"
    done
    echo
    echo "## Kidnapping"
    echo
    for t in off camera odometry; do
        echo "- $t: $(sed -n 's/^relocalization after kidnapping: //p' "$out/kidnap-$t/report.txt")"
    done
    echo
    echo "From stage 1's second frame naming the challenger to the end of the"
    echo "track (or a fix that confirms it), TrackerStatus says relocalizing"
    echo "and the old track's pose goes out with half its distance to the"
    echo "challenger's centroid added to its sigma (about 63 m here), so only"
    echo "the teleport's own frame claims a small sigma for a pose 126 m off;"
    echo "before, all 13 frames to the track's end did (sigma 0.09-0.5 m). That"
    echo "widening moved no position; it raised the share within 3 sigma"
    echo "(kidnap camera only 87.5 -> 91.5 %, with odometry 92.0 -> 94.3 %;"
    echo "held out, camp-tour with odometry 84.0 -> 85.2 %, where 129 of its"
    echo "3256 published poses were in doubt, supply-run unchanged; measured"
    echo "when cell answers still ended tracks with odometry). The recovery"
    echo "itself is slow: stage 2 verifies no view of the new place on the 13"
    echo "frames from the teleport and gives its first continuous pose within"
    echo "1 m of the truth 24 frames after it (without the tracker, or camera"
    echo "only); with odometry the track waits for a continuous pose of the"
    echo "new place (above)."
    echo
    echo "## Whiteouts and odometry faults (held out)"
    echo
    echo "\`supply-run\` again, seed 3, with 10 s whiteouts from 30 s and 150 s"
    echo "(\`sim drive --whiteout\`) and the drive system's odometry failing"
    echo "three ways, each more than once: no messages for 2 s (from 60 s and"
    echo "180 s), the yaw rate frozen for 5 s (from 90 s and 210 s), one"
    echo "60 m/s wheel speed (at 120 s, 240 s and 270 s)"
    echo "(\`--odometry-dropout\`, \`--odometry-freeze\`, \`--odometry-wild\`);"
    echo "camera + odometry, defaults. Each window is scored on its own by"
    echo "\`camploc replay report --window\`: whether there was a track just"
    echo "before it, the poses captured in it, how soon TrackerStatus said the"
    echo "odometry was not ok (2 stale, 3 out of range, 4 stuck), the frames"
    echo "after it to the tracker's next fix, and the largest jump of the"
    echo "published continuous pose beyond the rover's own motion (to 2 s"
    echo "after the window). The second table is the same drive (the same"
    echo "frames, whiteouts included) with faultless odometry: what is left"
    echo "when the faults are taken away."
    for d in faults faults-clean; do
        echo
        [[ $d == faults ]] && echo "With the faults:" || echo "The same windows, odometry without faults:"
        echo
        echo "| window | track before | frames | with a site position | of them dead reckoning | position median m | max m | within 3 sigma % | odometry not ok after s | state | frames to a fix after | largest jump m |"
        echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
        sed -n 's/^window \([^ ]*\) \([0-9.]*-[0-9.]*\) s: \([0-9]*\) frames, \([0-9]*\) with a site position (\([0-9]*\) dead reckoning), \([a-z ]*\) before\(.*\)$/\1 \2|\6|\3|\4|\5|\7/p' \
            "$out/$d-odometry/report.txt" | while IFS='|' read -r name before frames poses dead rest; do
            local_med=$(sed -n 's/.*position median \([0-9.]*\) m, max \([0-9.]*\) m, \([0-9.]*\) % within 3 sigma.*/\1 | \2 | \3/p' <<<"$rest")
            [[ -n $local_med ]] || local_med="- | - | -"
            noticed=$(sed -n 's/.*odometry not ok after \([0-9.]*\) s (state \([0-9]\)).*/\1 | \2/p' <<<"$rest")
            [[ -n $noticed ]] || noticed="ok throughout | -"
            again=$(sed -n 's/.*tracking again \([0-9]*\) frames after.*/\1/p' <<<"$rest")
            jump=$(sed -n 's/.*largest jump \([0-9.]*\) m.*/\1/p' <<<"$rest")
            echo "| $name s | $before | $frames | $poses | $dead | $local_med | $noticed | ${again:-never} | ${jump:--} |"
        done
        echo
        echo "Whole drive: $(sed -n 's/^position error  *\(median .*\)/every published position \1/p' "$out/$d-odometry/report.txt");"
        echo "$(sed -n 's/^pose on \([0-9.]*\) %.*/pose on \1 % of the frames after the first/p' "$out/$d-odometry/report.txt")."
    done
    echo
    echo "## What limits it"
    echo
    echo "Camera only, stage 2 gives continuous poses on stretches of the drive"
    echo "(the places' reference views are few and far apart on the tracks"
    echo "between places): between them are gaps of 10 s and more that a"
    echo "constant-velocity model cannot bridge within its 3 m bound, so there"
    echo "the daemon publishes stage 2's cell answers. With the drive system's"
    echo "odometry (docs/daemon.md, Odometry; played from the recording through"
    echo "the bus's receive side) the track goes on through those gaps until"
    echo "the fixes or stage 1 with stage 2 say the rover is elsewhere; the"
    echo "frames left without a metric pose are those before the first fix and"
    echo "after a track ends, until stage 2 gives a continuous pose again, and"
    echo "their cell answers are where the large errors are. Stage 2 also"
    echo "verifies views of wrong places (few inliers, consistent over"
    echo "frames); a track started from such fixes is wrong with a small"
    echo "sigma until stage 1 and stage 2 elsewhere end it."
    echo "The simulated drives move as a tracked rover does (\`sim drive"
    echo "--motion rover\`: 0.5 m/s^2 up and down, arcs within 60 degrees of the"
    echo "new heading, turns on the spot beyond, stops at every place); slopes"
    echo "are not simulated, and the odometry's slip is white noise while"
    echo "turning, not the side slip of a real track on snow."
} >docs/tracking.md
cp "$out/time.png" docs/tracking-time.png
echo "wrote docs/tracking.md and docs/tracking-time.png"
