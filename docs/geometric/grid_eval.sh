#!/bin/sh
# Regenerates the grid ten-fold results of docs/geometric.md (section 5.2,
# Table B.1): renders the three survey grids of the sample camp with the
# simulator, then runs `camploc eval geo --grid` on each, without noise, with
# Gaussian noise of variance 0.003 and with noise + smoothing before SIFT.
# Run from the repository root after building camploc:
#   sh docs/geometric/grid_eval.sh [images-per-cell-heading] [survey-folder]
set -eu
per=${1:-4}
survey=${2:-build/grid-survey}
camploc=./build/tools/camploc
out=docs/geometric
# Extra options for every run (default: the real-time feature configuration,
# 300 SIFT features on the half-size image; 32 FLANN checks as these runs
# were made; the standpoint search over 5 cells, whose answer gives the cell;
# see docs/geometric.md).
extra_all=${GEO_EXTRA:---feature-downscale 0.5 --max-features 300 --index-checks 32 --standpoint-cells 5}
if [ ! -f "$survey/manifest.csv" ]; then
    $camploc sim survey config/sites/sample-camp.scene.yaml -o "$survey" \
        --places garage-west-bay,garage-east-bay,snow-patio --no-places --clean \
        --grid-images "$per"
fi
rm -f $out/grid_summary.csv
for grid in garage-1ft garage-3ft patio-1ft; do
    for cond in clean noise noise+smooth; do
        case $cond in
            clean) extra="" ;;
            noise) extra="--noise-variance 0.003" ;;
            noise+smooth) extra="--noise-variance 0.003 --smooth-sigma-px 1.0" ;;
        esac
        tag=$(echo "$cond" | tr '+' '-')
        # shellcheck disable=SC2086
        $camploc eval geo --survey "$survey" --grid $grid --label "$cond" $extra $extra_all \
            --csv $out/grid-$grid-$tag.csv --summary-csv $out/grid_summary.csv \
            --summary-plot $out/grid_summary.png
    done
done
