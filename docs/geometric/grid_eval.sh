#!/bin/sh
# Regenerates the grid ten-fold results of docs/geometric.md (section 5.2,
# Table B.1): renders the three survey grids of the sample camp with the
# simulator, then runs `camploc eval geo --grid` on each, without noise, with
# Gaussian noise of variance 0.003 and with noise + smoothing before SIFT.
# Run from the repository root after building camploc:
#   sh docs/geometric/grid_eval.sh [images-per-cell-heading] [survey-folder]
# Environment: GEO_EXTRA replaces the options below; GEO_GRIDS and GEO_CONDS
# limit the runs (e.g. GEO_GRIDS=garage-1ft GEO_CONDS="clean noise"); GEO_OUT
# writes the CSVs and the summary elsewhere (for trials that must not
# overwrite the committed results).
set -eu
per=${1:-4}
survey=${2:-build/grid-survey}
camploc=./build/tools/camploc
out=${GEO_OUT:-docs/geometric}
grids=${GEO_GRIDS:-garage-1ft garage-3ft patio-1ft}
conds=${GEO_CONDS:-clean noise noise+smooth}
mkdir -p "$out"
# Extra options for every run (default: the real-time feature configuration,
# 300 SIFT features on the half-size image; 32 FLANN checks as these runs
# were made; see docs/geometric.md).
extra_all=${GEO_EXTRA:---feature-downscale 0.5 --max-features 300 --index-checks 32}
# The standpoint search, whose answer gives the cell: over 5 cells without
# noise, 8 with noise (5 left the 1 ft garage at 94.2% with noise, 8 reached
# 96.7%; docs/geometric.md). GEO_STANDPOINT_CLEAN / GEO_STANDPOINT_NOISE
# change them (0: off).
sp_clean=${GEO_STANDPOINT_CLEAN:-5}
sp_noise=${GEO_STANDPOINT_NOISE:-8}
if [ ! -f "$survey/manifest.csv" ]; then
    $camploc sim survey config/sites/sample-camp.scene.yaml -o "$survey" \
        --places garage-west-bay,garage-east-bay,snow-patio --no-places --clean \
        --grid-images "$per"
fi
rm -f "$out/grid_summary.csv"
for grid in $grids; do
    for cond in $conds; do
        case $cond in
            clean) extra="--standpoint-cells $sp_clean" ;;
            noise) extra="--noise-variance 0.003 --standpoint-cells $sp_noise" ;;
            noise+smooth) extra="--noise-variance 0.003 --smooth-sigma-px 1.0 --standpoint-cells $sp_noise" ;;
            *) echo "unknown condition $cond" >&2; exit 2 ;;
        esac
        tag=$(echo "$cond" | tr '+' '-')
        # shellcheck disable=SC2086
        $camploc eval geo --survey "$survey" --grid $grid --label "$cond" $extra $extra_all \
            --csv $out/grid-$grid-$tag.csv --summary-csv $out/grid_summary.csv \
            --summary-plot $out/grid_summary.png
    done
done
