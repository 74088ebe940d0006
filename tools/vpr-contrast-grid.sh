#!/usr/bin/env bash
# Nordland: the forward filter and Viterbi with and without SeqSLAM's local
# contrast enhancement over a grid of settings, both seasons as reference.
# Writes docs/topological/vpr-nordland-contrast-grid.csv (one row per run) and
# prints a Markdown table of it. About 5 s per run, 54 runs.
#
#   tools/vpr-contrast-grid.sh [--build DIR] [--out CSV]
set -euo pipefail

build=build
out=docs/topological/vpr-nordland-contrast-grid.csv
usage() {
    sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'
}
while [[ $# -gt 0 ]]; do
    case "$1" in
    --build) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) echo "vpr-contrast-grid.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
    esac
done
camploc="$build/tools/camploc"
if [[ ! -x "$camploc" ]]; then
    echo "vpr-contrast-grid.sh: $camploc not found; build first (cmake --build $build)" >&2
    exit 1
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
rows="$tmp/rows.csv"
echo "reference,transition_variance,likelihood_scale,local_contrast,ml_exact,forward_exact,viterbi_exact,queries" >"$rows"

run() { # reference variance scale contrast
    local ref="$1" v="$2" sc="$3" w="$4" flag=()
    [[ "$ref" == winter ]] && flag=(--winter-reference)
    "$camploc" eval vpr --dataset nordland "${flag[@]}" --threads 2 --route-step 1 \
        --transition-variance "$v" --likelihood-scale "$sc" --local-contrast "$w" \
        --csv "$tmp/run.csv" >/dev/null 2>"$tmp/err" || {
        cat "$tmp/err" >&2
        exit 1
    }
    # run.csv: dataset,descriptor,place_size,places,method,queries,correct_exact,...
    awk -F, -v ref="$ref" -v v="$v" -v sc="$sc" -v w="$w" '
        NR > 1 { c[$5] = $7; q = $6 }
        END { printf "%s,%s,%s,%s,%s,%s,%s,%s\n", ref, v, sc, w, c["ml"], c["hmm-forward"], c["viterbi"], q }
    ' "$tmp/run.csv" >>"$rows"
    tail -n 1 "$rows" >&2
}

for ref in summer winter; do
    for v in 0.1 0.2 0.3; do
        run "$ref" "$v" 0.0001 0
        for w in 20 30 50 100; do
            for sc in 0.3 0.5; do
                run "$ref" "$v" "$sc" "$w"
            done
        done
    done
done
mkdir -p "$(dirname "$out")"
cp "$rows" "$out"
echo "wrote $out" >&2

echo "| reference | variance | scale | local contrast | ML exact | forward exact | Viterbi exact |"
echo "|---|---|---|---|---|---|---|"
awk -F, 'NR > 1 {
    printf "| %s | %s | %s | %s | %.1f%% | %.1f%% | %.1f%% |\n", $1, $2, $3, ($4 == 0 ? "off" : $4),
        100 * $5 / $8, 100 * $6 / $8, 100 * $7 / $8 }' "$out"
