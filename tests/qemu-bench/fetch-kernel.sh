#!/usr/bin/env bash
# Puts the bench's kernel into its cache: Debian's linux-image package (the
# version the linux-image-amd64 metapackage names), downloaded from the
# archive and unpacked, never installed as this machine's kernel. The one
# place the bench downloads anything; tools/install-deps.sh runs it, and
# tests/qemu-bench/bench.sh only reads the cache (and says to run
# install-deps.sh when the kernel is not there).
#
#   tests/qemu-bench/fetch-kernel.sh [--cache DIR] [--check]
#
# --cache DIR  the bench cache (default $CAMPLOC_BENCH_CACHE, else
#              ~/.cache/camploc-bench); the unpacked package is DIR/<package>
#              and DIR/kernel-package names it
# --check      exit 1 (saying so) when the kernel is not in the cache yet
# Needs apt's package lists: runs `apt-get update` (with sudo when not root)
# when they are missing. Exit codes: 0 done, 1 --check and missing, 2 usage,
# other: the failing command's.
set -euo pipefail

cache="${CAMPLOC_BENCH_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/camploc-bench}"
check=0
while (($#)); do
    case "$1" in
        --cache) cache="$2"; shift 2 ;;
        --check) check=1; shift ;;
        -h|--help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "fetch-kernel: unknown argument $1 (see --help)" >&2; exit 2 ;;
    esac
done
log() { printf 'fetch-kernel: %s\n' "$*"; }

if ((check)); then
    kpkg=$(cat "$cache/kernel-package" 2>/dev/null || true)
    if [[ -n $kpkg && -f "$cache/$kpkg/.unpacked" ]]; then
        log "$kpkg is in $cache"
        exit 0
    fi
    log "no kernel in $cache"
    exit 1
fi

# The cache is shared by every bench on this machine (two worktrees, CI and a
# developer), so whatever is written into it happens under an exclusive flock
# on "$cache/lock" (bench.sh takes the same lock) and appears under its final
# name only when complete (unpacked under a temporary name in the cache, then
# mv, which is atomic within one file system). A run that waits for the lock
# finds the other's result and reuses it.
mkdir -p "$cache"
tmp=""
trap 'rm -rf "$tmp"' EXIT
exec {cache_lock}>"$cache/lock"
if ! flock -n "$cache_lock"; then
    log "waiting for another bench to release the cache lock $cache/lock"
    flock "$cache_lock"
fi
sudo=""
if [[ $(id -u) -ne 0 ]]; then
    sudo="sudo"
fi
kpkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/ {print $2; exit}')
if [[ -z "$kpkg" ]]; then
    log "apt has no package lists yet; running apt-get update"
    $sudo apt-get update -q >/dev/null
    kpkg=$(apt-cache depends linux-image-amd64 | awk '/Depends: linux-image-[0-9]/ {print $2; exit}')
fi
if [[ -z "$kpkg" ]]; then
    echo "fetch-kernel: apt names no linux-image package for linux-image-amd64" >&2
    exit 1
fi
kdir="$cache/$kpkg"
if [[ ! -f "$kdir/.unpacked" ]]; then
    log "fetching kernel package $kpkg from the Debian archive into $cache"
    tmp=$(mktemp -d "$cache/.unpack-$kpkg.XXXXXX")
    mkdir "$tmp/dl"
    # Downloads need no root; as root, apt's sandbox user could not write here.
    sandbox=()
    [[ $(id -u) -eq 0 ]] && sandbox=(-o APT::Sandbox::User=root)
    (cd "$tmp/dl" && apt-get download "${sandbox[@]}" "$kpkg" >/dev/null)
    dpkg-deb -x "$tmp"/dl/"$kpkg"_*.deb "$tmp/root"
    kver=$(ls "$tmp/root/lib/modules" | head -n 1)
    depmod -b "$tmp/root" "$kver"
    touch "$tmp/root/.unpacked"
    rm -rf "$kdir"  # an unfinished unpack by an older version of this script
    mv "$tmp/root" "$kdir"
    rm -rf "$tmp"
else
    log "$kpkg is already in $cache"
fi
name_tmp=$(mktemp "$cache/.kernel-package.XXXXXX") && chmod 644 "$name_tmp"
echo "$kpkg" >"$name_tmp"
mv "$name_tmp" "$cache/kernel-package"
