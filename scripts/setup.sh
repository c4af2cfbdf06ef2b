#!/usr/bin/env bash
# Installs everything cfql needs on a fresh Debian machine: the AVR toolchain and simavr (for the
# integer-only proof and the MCU benchmarks), the Arduino IDE's build engine and AVR core (to build
# the Arduino sketches as the IDE does), Chromium (the report is checked in a real browser), clang
# (libFuzzer), cmake, and the Python package with its
# test extras. Safe to run again: it skips what is already there.
set -euo pipefail
cd "$(dirname "$0")/.."

DEBS="gcc-avr avr-libc binutils-avr simavr libsimavr-dev libelf-dev clang cmake make pkg-config
      arduino-builder arduino-core-avr chromium"
missing=""
for pkg in $DEBS; do
    dpkg -s "$pkg" >/dev/null 2>&1 || missing="$missing $pkg"
done
if [ -n "$missing" ]; then
    if [ "$(id -u)" -eq 0 ]; then
        echo "setup: installing Debian packages:$missing"
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -qq
        apt-get install -y -qq $missing >/dev/null
    else
        echo "setup: please install these Debian packages (as root):$missing" >&2
        exit 1
    fi
fi

PY="${PYTHON:-python3}"
"$PY" -m pip install -q --upgrade pip >/dev/null 2>&1 || true
# The SPDX license string of pyproject.toml needs setuptools >= 77, also for in-place builds
# (python3 setup.py build_ext --inplace) that use the installed setuptools.
"$PY" -m pip install -q --upgrade "setuptools>=77"
"$PY" -m pip install -q -e ".[test${CFQL_EXTRAS:+,$CFQL_EXTRAS}]"
echo "setup: done ($("$PY" -c 'import cfql; print("cfql", cfql.__version__)'))"
