#!/usr/bin/env bash
# Installs everything cfql needs on a fresh Debian machine: the AVR toolchain and simavr (for the
# integer-only proof and the MCU benchmarks), the Arduino IDE's build engine and AVR core (to build
# the Arduino sketches as the IDE does), Chromium (the report is checked in a real browser), clang
# (libFuzzer), cmake, and the Python package with its
# test extras. Safe to run again: it skips what is already there.
#
#   scripts/setup.sh --reproduce   only what `cfql reproduce` needs (`make reproduce`): a C compiler
#                                  for the core's bindings and the `reproduce` extra (NumPy, SciPy,
#                                  cffi, tqdm, matplotlib, Pillow, MuJoCo); no AVR, Arduino, browser or
#                                  test tools.
set -euo pipefail
cd "$(dirname "$0")/.."

EXTRA="test${CFQL_EXTRAS:+,$CFQL_EXTRAS}"
DEBS="gcc-avr avr-libc binutils-avr simavr libsimavr-dev libelf-dev clang cmake make pkg-config
      arduino-builder arduino-core-avr chromium"
if [ "${1:-}" = "--reproduce" ]; then
    EXTRA="reproduce"
    DEBS="gcc make"
fi
if [ -n "${CFQL_SETUP_DRY_RUN:-}" ]; then  # Say what would be installed, install nothing.
    echo "debian:" $DEBS
    echo "extra: $EXTRA"
    exit 0
fi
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
"$PY" -m pip install -q -e ".[$EXTRA]"
echo "setup: done ($("$PY" -c 'import cfql; print("cfql", cfql.__version__)'))"
