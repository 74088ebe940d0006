#!/usr/bin/env bash
# Renders the data of the guidance drive test (tests/daemon/guidance_drive_test.cpp)
# with the camp simulator, once per build tree:
#   make-guidance-drive.sh CAMPLOC SCENE OUT
#   make-guidance-drive.sh --check SCENE OUT
# - OUT/survey, OUT/site.map: every place of the sample camp, 20 images each
#   along the tracks between places (the demo's survey, tools/demo.sh) and its
#   topological map as the demo built it before (the HSV histogram fused with
#   HOG, each weighted 0.1; stage 1 only: no geometric models). Untempered
#   (weight 1), its likelihoods put the first frame at the wrong place with
#   confidence 1.00 (a 7-nat lead; docs/topological.md). Not the demo's
#   current options ($sample_camp_stage1 of tools/sample-camp.sh: soft
#   histogram 0.2 + HOG 0.4, variance floor 0.02, BIC): with them the first
#   frame of to-fuel is again route-dome-garage with confidence 0.992 (and
#   1.00 for the next ticks), and the share of localized frames on route
#   falls from 0.928 to 0.891 (to-fuel) and from 0.843 to 0.800 (kidnap,
#   after the re-plan); docs/guidance.md;
# - OUT/to-fuel: a drive from the far end of the camp (the place with the
#   longest safe route to the fuel station, as `camploc route` finds it) along
#   that route to the fuel station, 5 frames/s;
# - OUT/kidnap: the same start, teleported after two legs to the main dome
#   (a place that is not on the route), then along the route `camploc route`
#   plans from there to the fuel station.
# OUT/stamp records the checksums of this script and the scene; an unchanged
# stamp skips the work (changes to the simulator itself are not followed:
# remove OUT to render again). --check renders nothing: it passes when OUT
# holds this script's data for SCENE with an up-to-date stamp (data another
# build tree rendered, CAMPLOC_GUIDANCE_DRIVE_DATA in tests/daemon.cmake) and
# fails saying so otherwise.
set -euo pipefail
if [[ "$1" == --check ]]; then
    camploc="" scene=$2 out=$3
else
    camploc=$1 scene=$2 out=$3
fi
stamp=$(cat "$0" "$scene" | sha256sum | cut -d' ' -f1)
if [[ -f "$out/stamp" && "$(cat "$out/stamp")" == "$stamp" ]]; then
    echo "guidance drive data up to date in $out"
    exit 0
fi
if [[ -z "$camploc" ]]; then
    echo "FAIL: no up-to-date guidance drive data in $out (missing, or rendered by another" \
        "version of this script or of $scene): run the fixture test" \
        "daemon.guidance_drive_data in the build tree that renders it, or configure this" \
        "one without CAMPLOC_GUIDANCE_DRIVE_DATA" >&2
    exit 1
fi
rm -rf "$out"
mkdir -p "$out"
jobs=${JOBS:-2}

# The places of the route `camploc route` plans, comma-separated.
route_places() {
    "$camploc" route "$scene" --goal fuel "$@" \
        | sed -n 's/^places: //p' | sed -e 's/ ([0-9]*)//g' -e 's/ -> /,/g'
}

"$camploc" sim survey "$scene" -o "$out/survey" --images-per-place 20 --no-grids --clean \
    --sampling drive -j "$jobs" --seed 1
"$camploc" map build --survey "$out/survey/manifest.csv" --site "$out/survey/site.yaml" \
    --out "$out/site.map" --descriptor colour-hist-1x1-hsv-norm --weight 0.1 \
    --descriptor hog --weight 0.1

to_fuel=$(route_places)
"$camploc" sim drive "$scene" -o "$out/to-fuel" --route "$to_fuel" --rate-hz 5 --seed 2

# Two legs of the same route, then carried to the main dome.
first_legs=$(echo "$to_fuel" | cut -d, -f1-3)
from_dome=$(route_places --from main-dome)
"$camploc" sim drive "$scene" -o "$out/kidnap" --route "$first_legs,*$from_dome" \
    --rate-hz 5 --seed 3
echo "$to_fuel" > "$out/to-fuel-route.txt"
echo "$first_legs,*$from_dome" > "$out/kidnap-route.txt"
echo "$stamp" > "$out/stamp"
