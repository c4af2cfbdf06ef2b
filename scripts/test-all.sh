#!/usr/bin/env bash
# Every test of the project, in order of speed. Run by `make test` after setup, and by CI.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"
step() { echo; echo "=== $* ==="; }

step "lint (ruff)"
"$PY" -m ruff check .

step "C core: host unit tests under ASan + UBSan (ctest)"
cmake -S core -B build/core-asan -DCFQL_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug >/dev/null
cmake --build build/core-asan -j2 >/dev/null
ctest --test-dir build/core-asan --output-on-failure

step "Python tests (pytest)"
"$PY" -m pytest -q
