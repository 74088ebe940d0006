#!/usr/bin/env bash
# cli.replay_report_plot_time: `camploc replay report --plot-time` writes a
# PNG of the error over time on a simulated drive (its CAN log written by
# replay_can_log_writer), and refuses an output that is one of its inputs.
#   plot_time_cli.sh CAMPLOC WRITER SCENE OUT
set -euo pipefail
camploc=$1 writer=$2 scene=$3 out=$4
rm -rf "$out" && mkdir -p "$out"
failures=0
fail() {
    echo "FAIL $1"
    failures=$((failures + 1))
}

"$camploc" sim site "$scene" -o "$out/site.yaml" >/dev/null
"$camploc" sim drive "$scene" --route main-dome,route-dome-garage --speed-mps 4 --rate-hz 2 \
    --width 64 --height 32 --seed 1 -o "$out/drive" >/dev/null
"$writer" "$out/drive" "$out/can.log"
report=(replay report --can "$out/can.log" --recording "$out/drive" --site "$out/site.yaml")

rc=0
"$camploc" "${report[@]}" --plot-time "$out/time.png" >"$out/report.txt" 2>"$out/report.err" ||
    rc=$?
if [[ $rc -ne 0 ]]; then
    fail "plot_written: expected exit 0, got $rc: $(head -c 400 "$out/report.err")"
elif [[ ! -s $out/time.png ]]; then
    fail "plot_written: expected a non-empty $out/time.png"
else
    # A PNG: its signature, then the IHDR width and height (1200 x 520).
    header=$(od -An -tx1 -N24 "$out/time.png" | tr -d ' \n')
    if [[ $header != 89504e470d0a1a0a0000000d49484452000004b000000208 ]]; then
        fail "plot_png: expected a 1200x520 PNG header, got $header"
    else
        echo "ok plot_written ($(stat -c %s "$out/time.png") bytes)"
    fi
fi

# expect_refusal NAME PATTERN PATH: --plot-time PATH exits non-zero, its
# stderr matches PATTERN (grep -E) and PATH is unchanged.
expect_refusal() {
    local name=$1 pattern=$2 path=$3 rc=0 before
    before=$(md5sum <"$path")
    "$camploc" "${report[@]}" --plot-time "$path" >/dev/null 2>"$out/$name.err" || rc=$?
    if [[ $rc -eq 0 ]]; then
        fail "$name: expected a refusal (non-zero exit), it exited 0"
    elif ! grep -Eq -- "$pattern" "$out/$name.err"; then
        fail "$name: expected stderr to match '$pattern', got: $(head -c 400 "$out/$name.err")"
    elif [[ $(md5sum <"$path") != "$before" ]]; then
        fail "$name: $path changed"
    else
        echo "ok $name (exit $rc)"
    fi
}
expect_refusal plot_over_can_log "--plot-time .*can.log: is the input --can" "$out/./can.log"
expect_refusal plot_over_index "--plot-time .*index.tsv: is the input --recording" \
    "$out/drive/index.tsv"
expect_refusal plot_over_site "--plot-time .*site.yaml: is the input --site" "$out/site.yaml"

# --window: a stretch scored on its own, and a malformed one refused with the
# form it expects.
rc=0
"$camploc" "${report[@]}" --window start:0:5 >"$out/window.txt" 2>"$out/window.err" || rc=$?
if [[ $rc -ne 0 ]]; then
    fail "window: expected exit 0, got $rc: $(head -c 400 "$out/window.err")"
elif ! grep -Eq '^window start 0-5 s: [0-9]+ frames, [0-9]+ with a site position' "$out/window.txt"; then
    fail "window: expected a 'window start 0-5 s: N frames, ...' line, got: $(grep -i window "$out/window.txt" | head -c 400)"
else
    echo "ok window ($(grep '^window' "$out/window.txt" | head -c 120))"
fi
rc=0
"$camploc" "${report[@]}" --window 5:0 >/dev/null 2>"$out/window-bad.err" || rc=$?
if [[ $rc -eq 0 ]]; then
    fail "window_bad: expected a refusal of --window 5:0, it exited 0"
elif ! grep -q "LABEL:START_S:END_S" "$out/window-bad.err"; then
    fail "window_bad: expected stderr to name LABEL:START_S:END_S, got: $(head -c 400 "$out/window-bad.err")"
else
    echo "ok window_bad (exit $rc)"
fi

if ((failures > 0)); then
    echo "FAIL: $failures checks failed"
    exit 1
fi
echo "ok: replay report --plot-time holds"
