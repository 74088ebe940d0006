#!/usr/bin/env bash
# cli.output_refusals: the camploc commands that write a folder or a file
# refuse a non-empty output folder without --force, clear only their own
# files with it, and refuse an output that is one of their inputs (however
# the path is spelled).
#   output_refusals_cli.sh CAMPLOC SCENE OUT
set -euo pipefail
camploc=$1 scene=$2 out=$3
rm -rf "$out" && mkdir -p "$out"
small=(--width 64 --height 32)
failures=0

# expect_refusal NAME PATTERN COMMAND...: the command exits non-zero and its
# stderr matches PATTERN (grep -E).
expect_refusal() {
    local name=$1 pattern=$2
    shift 2
    local rc=0
    "$@" >"$out/$name.out" 2>"$out/$name.err" || rc=$?
    if [[ $rc -eq 0 ]]; then
        echo "FAIL $name: expected a refusal (non-zero exit), it exited 0"
        failures=$((failures + 1))
    elif ! grep -Eq -- "$pattern" "$out/$name.err"; then
        echo "FAIL $name: expected stderr to match '$pattern', got: $(head -c 400 "$out/$name.err")"
        failures=$((failures + 1))
    else
        echo "ok $name (exit $rc)"
    fi
}

# expect_file NAME PATH: PATH exists (something a refusal must have kept).
expect_file() {
    if [[ -e $2 ]]; then
        echo "ok $1"
    else
        echo "FAIL $1: expected $2 to exist"
        failures=$((failures + 1))
    fi
}

survey() {
    "$camploc" sim survey "$scene" --places main-dome --images-per-place 2 --no-grids --clean \
        "${small[@]}" -j 1 --seed 1 "$@" >/dev/null
}

# sim survey: a non-empty folder is refused; --force removes the survey's own
# files (a stale image of an earlier survey goes) and keeps anything else.
mkdir -p "$out/survey/images/old-place"
touch "$out/survey/images/old-place/00000.png" "$out/survey/notes.txt"
expect_refusal survey_non_empty "--out .*survey: the folder exists and is not empty.*--force" \
    survey -o "$out/survey"
expect_file survey_refusal_keeps_files "$out/survey/images/old-place/00000.png"
survey -o "$out/survey" --force
if [[ -e $out/survey/images/old-place/00000.png || ! -e $out/survey/notes.txt ||
    ! -s $out/survey/manifest.csv ]]; then
    echo "FAIL survey_force: expected the stale image gone, notes.txt kept, a new manifest"
    failures=$((failures + 1))
else
    echo "ok survey_force"
fi

# sim drive: the same for a recording folder.
drive() {
    "$camploc" sim drive "$scene" --route main-dome,route-dome-garage --speed-mps 50 \
        --rate-hz 1 "${small[@]}" --seed 1 "$@" >/dev/null
}
drive -o "$out/drive"
expect_refusal drive_non_empty "--out .*drive: the folder exists and is not empty" \
    drive -o "$out/drive"
drive -o "$out/drive" --force
expect_file drive_force "$out/drive/index.tsv"

# An output that is an input, spelled another way.
cp "$scene" "$out/scene.yaml"
printf 'loop: 0 1\n' >"$out/routes.csv"
inputs=("$out/scene.yaml" "$out/routes.csv" "$out/survey/manifest.csv" "$out/survey/site.yaml"
        "$out/drive/index.tsv" "$out/drive/recording.yaml")
before=$(md5sum "${inputs[@]}")
expect_refusal site_over_scene "--out .*: is the input scene" \
    "$camploc" sim site "$out/scene.yaml" -o "$out/./survey/../scene.yaml"
expect_refusal map_over_manifest "--out .*manifest.csv: is the input --survey" \
    "$camploc" map build --survey "$out/survey/manifest.csv" --site "$out/survey/site.yaml" \
    --out "$out/survey/../survey/manifest.csv"
expect_refusal map_over_site "--out .*: is the input --site" \
    "$camploc" map build --survey "$out/survey/manifest.csv" --site "$out/survey/site.yaml" \
    --out "$out/survey/./site.yaml"
image=$(sed -n '2s/,.*//p' "$out/survey/manifest.csv")
expect_refusal map_over_image "--out .*: is the input survey image" \
    "$camploc" map build --survey "$out/survey/manifest.csv" --site "$out/survey/site.yaml" \
    --out "$out/survey/$image"
expect_refusal record_over_input "--out .*drive: is the input --input" \
    "$camploc" record --driver recording --input "$out/drive" --out "$out/drive/../drive" --force
expect_file record_refusal_keeps_input "$out/drive/index.tsv"
expect_refusal record_into_input "--out .*: is inside the input --input" \
    "$camploc" record --driver recording --input "$out/drive" --out "$out/drive/copy"
expect_refusal report_over_can_log "--csv .*: is the input --can" \
    "$camploc" replay report --can "$out/drive/index.tsv" --recording "$out/drive" \
    --site "$out/survey/site.yaml" --csv "$out/drive/index.tsv"
expect_refusal report_tum_over_map_site "--tum .*site.yaml: is the input --site" \
    "$camploc" replay report --can "$out/drive/index.tsv" --recording "$out/drive" \
    --site "$out/survey/site.yaml" --tum "$out/survey/./site.yaml"
expect_refusal report_tum_gt_over_index "--tum-gt .*index.tsv: is the input --(can|recording)" \
    "$camploc" replay report --can "$out/drive/index.tsv" --recording "$out/drive" \
    --site "$out/survey/site.yaml" --tum "$out/t.tum" --tum-gt "$out/drive/index.tsv"
expect_refusal route_over_site "--png .*: is the input site" \
    "$camploc" route "$out/survey/site.yaml" --goal main-dome --png "$out/survey/site.yaml"
# The evaluations: eval topo's prefix (each file it names), eval vpr's and
# eval geo's outputs against the dataset or survey they read. The datasets
# folder here is a stand-in: the refusal comes before anything is loaded.
topo() {
    "$camploc" eval topo --survey "$out/survey/manifest.csv" --site "$out/survey/site.yaml" \
        --routes "$out/routes.csv" --threads 1 "$@"
}
expect_refusal topo_over_manifest "--out .*manifest.csv: is the input --survey" \
    topo --out "$out/survey/./manifest"
expect_refusal topo_over_routes "--out .*routes.csv: is the input --routes" \
    topo --out "$out/./routes"
expect_refusal topo_route_png_over_image "--out .*: is inside the input --survey .*images" \
    topo --out "$out/survey/images/x"
mkdir -p "$out/datasets/nordland" "$out/datasets/strecha/fountain-P11"
for opt in --csv --pr-csv --pr-png --frames-csv; do
    expect_refusal "vpr_into_dataset_${opt#--}" "^camploc: $opt .*: is inside the input --dataset" \
        env CAMPLOC_DATASETS="$out/datasets" "$camploc" eval vpr --threads 1 \
        "$opt" "$out/datasets/nordland/out"
done
expect_refusal geo_into_dataset "^camploc: --plot .*: is inside the input --dataset" \
    env CAMPLOC_DATASETS="$out/datasets" "$camploc" eval geo --dataset strecha \
    --datasets "$out/datasets" --plot "$out/datasets/strecha/fountain-P11/plot.png"
expect_refusal geo_grid_over_manifest "^camploc: --csv .*manifest.csv: is the input --survey" \
    "$camploc" eval geo --grid none --survey "$out/survey" --csv "$out/survey/manifest.csv"
expect_refusal geo_grid_over_image "^camploc: --summary-csv .*: is inside the input --survey" \
    "$camploc" eval geo --grid none --survey "$out/survey" --summary-csv "$out/survey/images/s.csv"
expect_refusal geo_summary_plot_over_csv "^camploc: --summary-plot .*: is the input --summary-csv" \
    "$camploc" eval geo --grid none --survey "$out/survey" --summary-csv "$out/sum.csv" \
    --summary-plot "$out/./sum.csv"

# Every refusal left the inputs as they were.
if [[ $(md5sum "${inputs[@]}") != "$before" ]]; then
    echo "FAIL inputs_intact: an input changed: $(md5sum "${inputs[@]}")"
    failures=$((failures + 1))
else
    echo "ok inputs_intact"
fi
if ((failures > 0)); then
    echo "FAIL: $failures checks failed"
    exit 1
fi
echo "ok: all output refusals hold"
