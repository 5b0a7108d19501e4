#!/usr/bin/env bash
# Debian packages the tests need beyond Python: the C FMI host fmusim in ../shared/interop
# (libxml2, libminizip1, libsundials-cvode6), and double-conversion for the compiled loop's CSV (libdouble-conversion-dev:
# Python's repr ten times faster; without it the loop calls repr's own C function). Installed when missing and apt-get can run
# (as root or with sudo); otherwise the tests that need them say so and skip.
set -u
PACKAGES="libxml2 libminizip1 libsundials-cvode6 libdouble-conversion-dev"
missing=""
for p in $PACKAGES; do
    dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
command -v apt-get >/dev/null 2>&1 || { echo "note: no apt-get; the fmusim tests will skip (missing:$missing)"; exit 0; }
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo -n"
echo "installing Debian packages:$missing"
{ $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing; } >/dev/null 2>&1 \
    || echo "note: could not install$missing; the fmusim tests will skip"
exit 0
