#!/usr/bin/env bash
# deb-test.sh BUILD_DIR VERSION
# Builds the Debian package from BUILD_DIR (cpack -G DEB), installs it with
# dpkg -i, runs the installed camplocd and camploc, checks the files, then
# removes (dpkg -r) and purges (dpkg --purge) it and checks they are gone.
#
# It changes the machine's package database, so it runs only as root with
# dpkg present, and only when no camploc package is installed already (it
# would replace it); otherwise it skips (exit 77) and says why. Whatever
# happens midway, the trap purges the package, removes the user the package
# created (if it did not exist before) and the temporary folder.
set -euo pipefail
build=$(cd "$1" && pwd) version=$2
skip() {
    echo "SKIP: $*"
    exit 77
}
[ "$(id -u)" = 0 ] || skip "the package test installs a .deb and needs root (uid $(id -u))"
command -v dpkg >/dev/null || skip "dpkg not found: not a Debian system"
command -v dpkg-shlibdeps >/dev/null || skip "dpkg-shlibdeps not found (package dpkg-dev)"
if dpkg-query -W -f '${Status}' camploc 2>/dev/null | grep -q 'install ok'; then
    skip "a camploc package is installed on this machine already; not replacing it"
fi

work=$(mktemp -d /tmp/camploc-deb-test.XXXXXX)
user_existed=no
getent passwd camploc >/dev/null && user_existed=yes
cleanup() {
    dpkg --purge camploc >/dev/null 2>&1 || true
    if [ "$user_existed" = no ] && getent passwd camploc >/dev/null; then
        userdel camploc >/dev/null 2>&1 || true
        groupdel camploc >/dev/null 2>&1 || true
    fi
    rm -rf "$work"
}
trap cleanup EXIT

fail() {
    echo "FAIL: $*"
    exit 1
}

echo "== cpack -G DEB ($build)"
(cd "$build" && cpack -G DEB -B "$work" >"$work/cpack.log" 2>&1) ||
    { cat "$work/cpack.log"; fail "cpack -G DEB failed"; }
deb=$(ls "$work"/camploc_*.deb 2>/dev/null | head -n 1)
[ -n "$deb" ] || { cat "$work/cpack.log"; fail "cpack wrote no camploc_*.deb into $work"; }
echo "package: $(basename "$deb") ($(du -k "$deb" | cut -f1) KB)"

depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
for lib in libopencv-core libyaml-cpp libsystemd0 libgeographiclib libfmt; do
    grep -q "$lib" <<<"$depends" || fail "Depends lacks $lib (dpkg-shlibdeps did not run?)"
done
[ "$(dpkg-deb -f "$deb" Version)" = "$version" ] ||
    fail "package version $(dpkg-deb -f "$deb" Version), expected $version"
# Listings go to files first: grep -q on a pipe would stop reading early and
# the writer would die of SIGPIPE (a failure under pipefail).
dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles >"$work/conffiles"
grep -qx /etc/camploc/camplocd.yaml "$work/conffiles" ||
    fail "conffiles does not list /etc/camploc/camplocd.yaml"
dpkg-deb -c "$deb" >"$work/contents"

files=(/usr/bin/camplocd /usr/bin/camploc /usr/lib/systemd/system/camplocd.service
    /usr/lib/sysusers.d/camploc.conf /etc/camploc/camplocd.yaml
    /usr/share/camploc/camploc.dbc /usr/share/camploc/sites/sample-camp.scene.yaml
    /usr/share/camploc/sites/sample-camp.routes /usr/share/doc/camploc/README.md)
for f in "${files[@]}"; do
    grep -q " \.$f\$" "$work/contents" || fail "the package does not contain $f"
done

echo "== dpkg -i"
dpkg -i "$deb" || fail "dpkg -i $(basename "$deb") failed"
for f in "${files[@]}"; do
    [ -e "$f" ] || fail "$f missing after dpkg -i"
done
out=$(/usr/bin/camplocd --version) || fail "/usr/bin/camplocd --version failed"
echo "$out"
grep -q "^camplocd $version" <<<"$out" || fail "camplocd --version printed '$out', expected 'camplocd $version'"
/usr/bin/camploc --help >"$work/help.txt" || fail "/usr/bin/camploc --help failed"
grep -q "config" "$work/help.txt" || fail "camploc --help does not list its subcommands"
getent passwd camploc >/dev/null || fail "postinst did not create the user camploc"

echo "== dpkg -r"
dpkg -r camploc || fail "dpkg -r camploc failed"
for f in "${files[@]}"; do
    if [ "$f" = /etc/camploc/camplocd.yaml ]; then
        [ -e "$f" ] || fail "dpkg -r removed the conffile $f (only purge may)"
    else
        [ ! -e "$f" ] || fail "$f still there after dpkg -r"
    fi
done

echo "== dpkg --purge"
dpkg --purge camploc || fail "dpkg --purge camploc failed"
[ ! -e /etc/camploc/camplocd.yaml ] || fail "/etc/camploc/camplocd.yaml still there after purge"
if dpkg-query -W -f '${Status}' camploc 2>/dev/null | grep -Eq 'ok (installed|config-files)'; then
    fail "dpkg still lists camploc: $(dpkg-query -W -f '${Status}' camploc)"
fi
echo "package test passed: built, installed, ran, removed and purged $(basename "$deb")"
