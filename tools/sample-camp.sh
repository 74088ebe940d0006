# The sample camp's survey, map and kidnap drive as the demo makes them.
# Sourced by tools/demo.sh, tools/soak.sh and tools/bench-daemon.sh, so the
# three measure the same data; they set $camploc (the tool) and $jobs first.
# tools/demo.sh has why each option is what it is. The bench's camplocd camp
# through vivid (tests/qemu-bench/scenarios/21-v4l2-daemon.prepare) sources it for
# $sample_camp_stage1 only. Two camps keep other options on purpose, measured
# worse with these (docs/topological.md, "The demo's map"): the guidance
# drive test's (tests/daemon/make-guidance-drive.sh) and the bench's small
# 320x120 camp (tests/qemu-bench/prepare-camp.sh).

sample_camp_scene=config/sites/sample-camp.scene.yaml
# The demo's stage-1 map: the normalised HSV histogram with soft bins (which
# survives a camera's YUYV colour path) fused with HOG, the channels'
# likelihoods weighted 0.2 and 0.4, variance floor 0.02 of the pooled variance,
# 1-6 mixture components per place by BIC (docs/topological.md, "Soft
# histograms, the variance floor and BIC").
sample_camp_stage1=(--descriptor colour-hist-1x1-hsv-norm-soft --weight 0.2 --descriptor hog
                    --weight 0.4 --variance-floor 0.02 --bic --max-components 6)

# sample_camp_survey OUT: every place, 20 posed images each along the tracks
# (drive sampling), overcast (--clean), no geometric grids.
sample_camp_survey() {
    "$camploc" sim survey "$sample_camp_scene" -o "$1" --images-per-place 20 --no-grids --clean \
        --sampling drive -j "$jobs" --seed 1
}

# sample_camp_map SURVEY MAP [STAGE-1 OPTION...]: both stages; the stage-1
# options default to the demo's.
sample_camp_map() {
    local survey=$1 map=$2
    shift 2
    (($# > 0)) || set -- "${sample_camp_stage1[@]}"
    "$camploc" map build --survey "$survey/manifest.csv" --site "$survey/site.yaml" --out "$map" \
        "$@" --geometric --geo-max-views 12 --geo-max-keypoints 1800
}

# sample_camp_drive OUT RATE_HZ [OPTION...]: the `kidnap` route.
sample_camp_drive() {
    local out=$1 rate=$2
    shift 2
    "$camploc" sim drive "$sample_camp_scene" -o "$out" --route-name kidnap --rate-hz "$rate" \
        --seed 1 "$@"
}
