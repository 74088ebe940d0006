#!/usr/bin/env bash
# Soak: camplocd in lock-step replay for a long run (default 100,000 frames,
# both stages) on a looped simulated drive of the sample camp, while its
# resident memory and open file descriptors are sampled from /proc. Prints
# the growth between the end of the warm-up (the first lap of the recording)
# and the end of the run, and PASS or FAIL against the targets: resident
# memory growth under 2 MB and no file-descriptor growth. Writes the samples
# (CSV) and a summary to out/soak/, and with --docs regenerates docs/soak.md.
#
#   tools/soak.sh [--frames N] [--build DIR] [--sample-s S] [--width W --height H] [--docs]
#
# Long: at 640x240 with both stages a frame takes 30-50 ms on one core, so
# 100,000 frames take about an hour; --frames 5000 is a quick check.
# Exit status: 0 when both targets are met, 1 when one is missed, 2 on bad use.
set -euo pipefail
cd "$(dirname "$0")/.."

command="tools/soak.sh $*"  # for docs/soak.md
# The commit measured, taken before docs/soak.md is rewritten (which dirties the tree).
commit=$(git describe --always --dirty 2>/dev/null || echo "unknown")
frames=100000
build=build
sample_s=5
width=640
height=240
docs=0
usage() { sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; }
while (($#)); do
    case "$1" in
        --frames) frames="$2"; shift 2 ;;
        --build) build="$2"; shift 2 ;;
        --sample-s) sample_s="$2"; shift 2 ;;
        --width) width="$2"; shift 2 ;;
        --height) height="$2"; shift 2 ;;
        --docs) docs=1; shift ;;
        -h|--help) usage; exit 0 ;;
        *) echo "soak.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    esac
done
[[ "$frames" =~ ^[0-9]+$ ]] && ((frames >= 1000)) ||
    { echo "soak.sh: --frames must be an integer >= 1000, got '$frames'" >&2; exit 2; }

jobs=${JOBS:-$(nproc)}
start_s=$(date +%s)
step() { echo; echo "== [$(($(date +%s) - start_s)) s] $*"; }
camploc=$build/tools/camploc
camplocd=$build/daemon/camplocd
for b in "$camploc" "$camplocd"; do
    [[ -x "$b" ]] || { echo "soak.sh: $b is missing; build it first:" \
        "cmake --build $build --target camploc camplocd" >&2; exit 2; }
done

. tools/sample-camp.sh
out=out/soak
rm -rf "$out"
mkdir -p "$out"

# The demo's survey and drive (tools/demo.sh) and a map with both stages, so
# the soak exercises the product's code paths, not a toy configuration; the
# stage-1 descriptor is the plain colour-hist-1x1-hsv-norm (the demo's fused
# map came later; a leak does not depend on the descriptor).
step "survey, map and the kidnap drive (${width}x${height}) -> $out/"
sample_camp_survey "$out/survey" >/dev/null
sample_camp_map "$out/survey" "$out/site.map" --descriptor colour-hist-1x1-hsv-norm >/dev/null
sample_camp_drive "$out/drive" 5 --width "$width" --height "$height" >/dev/null
lap=$(($(wc -l < "$out/drive/index.tsv") - 1))
((lap > 0)) || { echo "soak.sh: the drive has no frames" >&2; exit 1; }

# The CAN output goes to /dev/null: a 100,000-frame log is ~30 MB and the
# soak is about the daemon, not the disk.
cat > "$out/camplocd.yaml" <<CONF
map: site.map
log: {level: notice}
camera:
  driver: recording
  recording: {path: drive, mode: lockstep, loop: true}
can:
  transport: candump
  log: {output: /dev/null}
localizer: {stage2: true}
CONF

step "camplocd -c $out/camplocd.yaml --max-ticks $frames (recording of $lap frames, looped)"
"$camplocd" -c "$out/camplocd.yaml" --max-ticks "$frames" 2> "$out/camplocd.log" &
pid=$!
trap 'kill "$pid" 2>/dev/null || true' EXIT

# One sample: seconds since start, resident set (kB), open descriptors.
samples="$out/samples.csv"
echo "elapsed_s,rss_kb,fds" > "$samples"
sample() {
    local rss fds
    rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/$pid/status" 2>/dev/null) || return 1
    fds=$(find "/proc/$pid/fd" -mindepth 1 -maxdepth 1 2>/dev/null | wc -l) || return 1
    [[ -n "$rss" ]] || return 1
    echo "$(($(date +%s) - t0)),$rss,$fds" >> "$samples"
}
t0=$(date +%s)
last_report=0
while kill -0 "$pid" 2>/dev/null; do
    sample || break
    now=$(($(date +%s) - t0))
    if ((now - last_report >= 60)); then
        last_report=$now
        tail -n1 "$samples" | awk -F, '{ printf "  %5d s  RSS %7.1f MB  fds %d\n", $1, $2 / 1024, $3 }'
    fi
    sleep "$sample_s"
done
set +e
wait "$pid"
rc=$?
set -e
trap - EXIT
elapsed=$(($(date +%s) - t0))
if ((rc != 0)); then
    echo "soak.sh: camplocd exited with status $rc; its log:" >&2
    tail -n 20 "$out/camplocd.log" >&2
    exit 1
fi
ticks=$(grep -o 'stopped after [0-9]* ticks' "$out/camplocd.log" | grep -o '[0-9]*' | tail -n1)
[[ "$ticks" == "$frames" ]] ||
    { echo "soak.sh: camplocd reports ${ticks:-no} ticks, expected $frames" >&2; exit 1; }

# Warm-up: the first lap of the recording (every place, both stages and the
# kidnapping seen once) or 10 % of the run, whichever is longer, converted to
# seconds at the run's mean rate.
rate=$(awk -v n="$frames" -v s="$elapsed" 'BEGIN { printf "%.2f", n / (s > 0 ? s : 1) }')
warm=$(awk -v l="$lap" -v n="$frames" -v r="$rate" 'BEGIN {
    f = l > n / 10 ? l : n / 10; printf "%d", f / r }')
summary=$(awk -F, -v warm="$warm" '
    NR == 1 { next }
    { t[++n] = $1; rss[n] = $2; fd[n] = $3; if ($2 > peak) peak = $2 }
    END {
        w = 1
        for (i = 1; i <= n; i++) if (t[i] <= warm) w = i
        # Median of the last five samples against that of the five after the
        # warm-up, so a single transient allocation does not decide the result.
        m0 = med(rss, w, w + 4 < n ? w + 4 : n); m1 = med(rss, n - 4 > w ? n - 4 : w, n)
        printf "%d %d %d %d %d %d %d %d\n", n, t[w], m0, m1, peak, fd[w], fd[n], m1 - m0
    }
    function med(a, lo, hi,   k, j, v, tmp, c) {
        c = 0
        for (k = lo; k <= hi; k++) v[++c] = a[k]
        for (k = 1; k <= c; k++) for (j = k + 1; j <= c; j++) if (v[j] < v[k]) { tmp = v[k]; v[k] = v[j]; v[j] = tmp }
        return v[int((c + 1) / 2)]
    }' "$samples")
read -r n_samples warm_t rss_warm rss_end rss_peak fd_warm fd_end growth_kb <<< "$summary"

rss_ok=$((growth_kb < 2048))
fd_ok=$((fd_end <= fd_warm))
verdict() { (($1)) && echo PASS || echo FAIL; }
report="$out/summary.txt"
{
    echo "frames:            $frames lock-step ticks, both stages, ${width}x${height} (recording of $lap frames, looped)"
    echo "run time:          $elapsed s, $rate frames/s on $(nproc) cores (load average at the end $(cut -d' ' -f1 /proc/loadavg))"
    echo "samples:           $n_samples, every $sample_s s; warm-up until $warm_t s"
    echo "resident memory:   $((rss_warm / 1024)) MB after warm-up, $((rss_end / 1024)) MB at the end, peak $((rss_peak / 1024)) MB"
    echo "memory growth:     $growth_kb kB after warm-up (target < 2048 kB): $(verdict "$rss_ok")"
    echo "file descriptors:  $fd_warm after warm-up, $fd_end at the end (target: no growth): $(verdict "$fd_ok")"
    # What the daemon did: its last log line's stage counts (stage 2 must have run).
    echo "camplocd:          $(grep -o 'stage 2 p50.*busy)' "$out/camplocd.log" | tail -n 1)"
} > "$report"
step "result"
cat "$report"

if ((docs)); then
    {
        echo "# Soak"
        echo
        echo "The last result of \`$command\`"
        echo "(regenerated by that command; source tree at commit $commit):"
        echo "camplocd in lock-step replay, both stages (stage 2 on its two lock-step"
        echo "worker threads, \`localizer.stage2_worker\` at its default), on the demo's"
        echo "survey with a stage-1 map of colour-hist-1x1-hsv-norm and its \`kidnap\`"
        echo "drive looped, sampled from \`/proc\`"
        echo "every $sample_s s. Memory growth is the median of the last five samples"
        echo "minus the median of the five after the warm-up (the first lap of the"
        echo "recording or 10 % of the run, whichever is longer)."
        echo
        echo '```'
        cat "$report"
        echo '```'
        echo
        echo "Resident memory over the run (one row per tenth of the samples):"
        echo
        echo "| elapsed (s) | RSS (MB) | open fds |"
        echo "|---:|---:|---:|"
        awk -F, -v n="$n_samples" 'NR > 1 && ((NR - 2) % int(n / 10 > 1 ? n / 10 : 1) == 0 || NR == n + 1) {
            printf "| %d | %.1f | %d |\n", $1, $2 / 1024, $3 }' "$samples"
    } > docs/soak.md
    echo "wrote docs/soak.md"
fi
((rss_ok && fd_ok))
