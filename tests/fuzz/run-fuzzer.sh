#!/usr/bin/env bash
# run-fuzzer.sh FUZZER WORK_CORPUS SEED_CORPUS RUNS [MAX_LEN]
# Runs a libFuzzer target for a fixed number of executions, starting from the
# seed corpus (read only) and keeping what it finds in WORK_CORPUS. Prints
# the executions, the time and the corpus size; fails on any crash, leak or
# sanitizer report (libFuzzer exits non-zero and writes the input as crash-*).
set -euo pipefail
fuzzer=$1 work=$2 seeds=$3 runs=$4 max_len=${5:-4096}
mkdir -p "$work"
start=$(date +%s)
cd "$work"
"$fuzzer" -runs="$runs" -seed=1 -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 "$work" "$seeds" 2>&1 | tail -n 25
echo "fuzz: $(basename "$fuzzer"): $runs executions in $(($(date +%s) - start)) s, corpus $(ls "$work" | wc -l) files, no crash"
