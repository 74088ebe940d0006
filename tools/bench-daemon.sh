#!/usr/bin/env bash
# Lock-step throughput, per-stage latency and resident memory of camplocd on a
# simulated drive of the sample camp at 640x240 (both stages on when the map
# carries geometric models, i.e. when `camploc map build` has --geometric).
# Prints figures; asserts nothing. Usage: tools/bench-daemon.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=out/bench-daemon
jobs=${JOBS:-$(nproc)}
scene=config/sites/sample-camp.scene.yaml
camploc=$build/tools/camploc
camplocd=$build/daemon/camplocd
rm -rf "$out"
mkdir -p "$out"

echo "== survey (all places, 12 images each, grids at 1 image per cell and heading)"
"$camploc" sim survey "$scene" -o "$out/survey" --images-per-place 12 --grid-images 1 \
    -j "$jobs" --seed 1 >/dev/null
geometric=()
if "$camploc" map build --help | grep -q -- '--geometric'; then
    geometric=(--geometric)
fi
echo "== map build ${geometric[*]:-(stage 1 only: this build has no --geometric)}"
"$camploc" map build --survey "$out/survey/manifest.csv" --site "$out/survey/site.yaml" \
    --out "$out/site.map" "${geometric[@]}" >/dev/null
echo "== drive: route 'short' at 10 Hz, 640x240"
"$camploc" sim drive "$scene" -o "$out/drive" --route-name short --rate-hz 10 --seed 1 >/dev/null
frames=$(($(wc -l < "$out/drive/index.tsv") - 1))

cat > "$out/camplocd.yaml" <<CONF
map: site.map
log: {level: info}
camera:
  driver: recording
  recording: {path: drive, mode: lockstep}
can:
  transport: candump
  log: {output: can.log}
localizer: {stage2: true}
CONF
echo "== camplocd -c $out/camplocd.yaml (lock-step, $frames frames)"
start=$(date +%s.%N)
/usr/bin/time -f "%M %e %U %S" -o "$out/time.txt" "$camplocd" -c "$out/camplocd.yaml" \
    2> "$out/camplocd.log"
end=$(date +%s.%N)
read -r rssKb elapsed user sys < "$out/time.txt"
echo "frames:       $frames"
echo "wall time:    $(printf '%.2f' "$(echo "$end - $start" | bc)") s (includes map load and start-up)"
echo "throughput:   $(printf '%.1f' "$(echo "$frames / ($end - $start)" | bc -l)") frames/s"
echo "CPU time:     user ${user} s, system ${sys} s"
echo "max RSS:      $((rssKb / 1024)) MB"
echo "camplocd's summary:"
grep -o 'stopped after.*' "$out/camplocd.log" | sed 's/, /\n  /g'
