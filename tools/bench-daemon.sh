#!/usr/bin/env bash
# The daemon targets of docs/daemon.md, measured on the sample camp with the
# demo's map (both stages): a 30 frames/s drive at 640x240, replayed
#  1. in lock-step (throughput, CPU time, maximum RSS), then
#  2. in real time (the recording paced by its timestamps and looped, the
#     loop at 10 Hz, stage 2 on its worker) for TICKS ticks (default 6000 =
#     10 minutes): deadline misses, tick-to-publish and capture-to-publish.
# Prints figures and the load average; asserts nothing.
# Usage: [TICKS=N] [LOCKSTEP_FRAMES=N] [CAMPLOC=tool] [CAMPLOCD=daemon] \
#        tools/bench-daemon.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=out/bench-daemon
jobs=${JOBS:-$(nproc)}
ticks=${TICKS:-6000}
lockstepFrames=${LOCKSTEP_FRAMES:-1000}
. tools/sample-camp.sh
camploc=${CAMPLOC:-$build/tools/camploc}
camplocd=${CAMPLOCD:-$build/daemon/camplocd}
rm -rf "$out"
mkdir -p "$out"
load() { cut -d' ' -f1-3 /proc/loadavg; }

# The demo's survey and map (tools/demo.sh has why these options).
echo "== survey and map (as tools/demo.sh)"
sample_camp_survey "$out/survey" >/dev/null
sample_camp_map "$out/survey" "$out/site.map" >/dev/null
echo "== drive: route 'kidnap' at 30 frames/s, 640x240"
sample_camp_drive "$out/drive" 30 >/dev/null
frames=$(($(wc -l < "$out/drive/index.tsv") - 1))
echo "recording:    $frames frames ($(du -sh "$out/drive" | cut -f1))"

config() {  # MODE LOOP -> a camplocd configuration on stdout
    cat <<CONF
map: site.map
log: {level: info}
loop: {rate_hz: 10}
camera:
  driver: recording
  recording: {path: drive, mode: $1, loop: $2}
can:
  transport: candump
  log: {output: can-$1.log}
localizer: {stage2: true}
CONF
}

config lockstep false > "$out/lockstep.yaml"
n=$((lockstepFrames < frames ? lockstepFrames : frames))
echo
echo "== lock-step: camplocd -c $out/lockstep.yaml --max-ticks $n (load average $(load))"
start=$(date +%s.%N)
/usr/bin/time -f "%M %e %U %S" -o "$out/time-lockstep.txt" \
    "$camplocd" -c "$out/lockstep.yaml" --max-ticks "$n" 2> "$out/camplocd-lockstep.log"
end=$(date +%s.%N)
read -r rssKb _ user sys < "$out/time-lockstep.txt"
echo "frames:       $n"
echo "wall time:    $(printf '%.2f' "$(echo "$end - $start" | bc)") s (includes map load and start-up)"
echo "throughput:   $(printf '%.1f' "$(echo "$n / ($end - $start)" | bc -l)") frames/s"
echo "CPU time:     user ${user} s, system ${sys} s"
echo "max RSS:      $((rssKb / 1024)) MB"
echo "load average: $(load)"
grep -o 'stopped after.*' "$out/camplocd-lockstep.log" | sed 's/, /\n  /g'

config realtime true > "$out/realtime.yaml"
echo
echo "== real time: camplocd -c $out/realtime.yaml --max-ticks $ticks (10 Hz: $((ticks / 10)) s;" \
    "load average $(load))"
/usr/bin/time -f "%M %e %U %S" -o "$out/time-realtime.txt" \
    "$camplocd" -c "$out/realtime.yaml" --max-ticks "$ticks" 2> "$out/camplocd-realtime.log"
read -r rssKb elapsed user sys < "$out/time-realtime.txt"
echo "ticks:        $ticks in ${elapsed} s"
echo "CPU time:     user ${user} s, system ${sys} s"
echo "max RSS:      $((rssKb / 1024)) MB"
echo "load average: $(load) (at the end)"
grep -o 'stopped after.*' "$out/camplocd-realtime.log" | sed 's/, /\n  /g'
