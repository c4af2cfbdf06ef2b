#!/usr/bin/env bash
# Every test of the project, fastest first. Run by `make test` after setup, and by CI.
#   CFQL_FUZZ_SECONDS   total libFuzzer time (default 60)
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"
step() { echo; echo "=== $* ==="; }

step "lint: ruff"
"$PY" -m ruff check .

step "C core: host unit tests under ASan + UBSan (ctest)"
cmake -S core -B build/core-asan -DCFQL_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug >/dev/null
cmake --build build/core-asan -j2 >/dev/null
ctest --test-dir build/core-asan -j2 --output-on-failure

step "C core: integer-only proof and footprint on ATtiny85 / ATmega328P (avr-gcc)"
"$PY" core/scripts/avr_check.py

step "C core: every compile-time option combination under ASan + UBSan"
"$PY" core/scripts/test_options.py

step "C core: libFuzzer (${CFQL_FUZZ_SECONDS:-60} s) and regression replay"
bash core/fuzz/run.sh "${CFQL_FUZZ_SECONDS:-60}"
bash core/fuzz/selftest.sh 20

step "MCU benchmark (simavr) against bench/results/mcu.json"
"$PY" bench/check_mcu.py

step "Python: pytest (all tests, slow ones included)"
"$PY" -m pytest -q -p no:cacheprovider
