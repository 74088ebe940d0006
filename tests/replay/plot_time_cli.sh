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

if ! "$camploc" "${report[@]}" --plot-time "$out/time.png" >"$out/report.txt" 2>"$out/report.err"; then
    fail "plot_written: expected exit 0, got: $(head -c 400 "$out/report.err")"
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

before=$(md5sum "$out/can.log")
rc=0
"$camploc" "${report[@]}" --plot-time "$out/./can.log" >/dev/null 2>"$out/refusal.err" || rc=$?
if [[ $rc -eq 0 ]]; then
    fail "plot_over_can_log: expected a refusal (non-zero exit), it exited 0"
elif ! grep -Eq -- "--plot-time .*can.log: is the input --can" "$out/refusal.err"; then
    fail "plot_over_can_log: expected '--plot-time ...: is the input --can', got: $(head -c 400 "$out/refusal.err")"
elif [[ $(md5sum "$out/can.log") != "$before" ]]; then
    fail "plot_over_can_log: the CAN log changed"
else
    echo "ok plot_over_can_log (exit $rc)"
fi
rc=0
"$camploc" "${report[@]}" --plot-time "$out/drive/index.tsv" >/dev/null 2>"$out/refusal2.err" || rc=$?
if [[ $rc -eq 0 ]] || ! grep -Eq -- "--plot-time .*index.tsv: is the input --recording" "$out/refusal2.err"; then
    fail "plot_over_index: expected a refusal naming --recording, got exit $rc: $(head -c 400 "$out/refusal2.err")"
else
    echo "ok plot_over_index (exit $rc)"
fi

if ((failures > 0)); then
    echo "FAIL: $failures checks failed"
    exit 1
fi
echo "ok: replay report --plot-time holds"
