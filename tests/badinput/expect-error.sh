#!/usr/bin/env bash
# expect-error.sh REGEX COMMAND...
# Runs COMMAND and passes only when it exits non-zero (but was not killed by
# a signal: no crash) and its output (stdout and stderr) matches REGEX
# (grep -E). Prints what it expected and what it got otherwise.
set -uo pipefail
regex=$1
shift
out=$("$@" 2>&1)
rc=$?
echo "$out"
if [ "$rc" -eq 0 ]; then
    echo "FAIL: '$*' exited 0; expected a non-zero exit and a message matching: $regex"
    exit 1
fi
if [ "$rc" -gt 128 ]; then
    echo "FAIL: '$*' was killed by signal $((rc - 128)); expected a clean error exit"
    exit 1
fi
if ! grep -Eq -- "$regex" <<<"$out"; then
    echo "FAIL: '$*' exited $rc but its message does not match: $regex"
    exit 1
fi
echo "ok: exit $rc with the expected message"
