#!/usr/bin/env bash
# Shows that the fuzz harnesses can fail: each mutant below plants one real bug of the kind the
# harnesses exist to catch (a wrap-around where the code saturates, an init() that accepts an
# out-of-range parameter) into a copy of one core source file, builds the matching harness
# against it, and fuzzes from the seed corpus for at most SECONDS (default 20). Every mutant
# must be caught; the real sources are never touched.
#
#   core/fuzz/selftest.sh [SECONDS] [BUILD_DIR]
#
# A mutant whose pattern no longer occurs in the source (the code was rewritten) is reported
# and skipped; the script fails if none applies.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
core="$(dirname "$here")"
root="$(dirname "$core")"
secs="${1:-20}"
build="${2:-$root/build/fuzz}/selftest"
mkdir -p "$build"

# harness | file under core/ | literal text | replacement | what the bug is
mutants=(
  "fuzz_cql|include/cfql/fixed.h|(d > (uint32_t)(UINT16_MAX - a))|(0)|compact QL increase wraps past UINT16_MAX"
  "fuzz_cfql|include/cfql/fixed.h|return (d > room) ? (uint16_t)UINT16_MAX : (uint16_t)(a + d);|(void)room; return (uint16_t)(a + d);|CFQL increase wraps past UINT16_MAX"
  "fuzz_fql|src/fql.c|(p->actions[k][i] > CFQL_SPEED_LIMIT)|(0)|FQL init accepts wheel speeds above the limit"
  "fuzz_ql|src/ql.c|p->alpha <= 1.0f|p->alpha <= 2.0f|QL init accepts alpha > 1"
)

applied=0
failed=0
for m in "${mutants[@]}"; do
    IFS='|' read -r harness src pattern replacement what <<<"$m"
    dir="$build/$harness-$(basename "$src")"
    rm -rf "$dir" && mkdir -p "$dir/corpus"
    cp -r "$core/src" "$core/include" "$dir/"
    if ! grep -qF -- "$pattern" "$dir/$src"; then
        echo "selftest: SKIP $what (pattern gone from core/$src)"
        continue
    fi
    applied=$((applied + 1))
    PAT="$pattern" REP="$replacement" perl -0pi -e 's/\Q$ENV{PAT}\E/$ENV{REP}/' "$dir/$src"
    clang -std=c99 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
        -I"$dir/include" "$here/$harness.c" "$dir"/src/*.c -o "$dir/fuzz" -lm
    cp "$here/corpus/$harness"/* "$dir/corpus/" 2>/dev/null || true
    if "$dir/fuzz" -max_total_time="$secs" -artifact_prefix="$dir/" "$dir/corpus" >"$dir/log" 2>&1; then
        echo "selftest: MISSED $what ($harness ran $secs s without a finding)" >&2
        failed=1
    else
        why=$(grep -m1 -E "invariant violated|runtime error" "$dir/log" | sed 's/.*: //' || true)
        echo "selftest: caught $what: $why"
    fi
done
if [ "$applied" -eq 0 ]; then
    echo "selftest: no mutant applies any more; update core/fuzz/selftest.sh" >&2
    exit 1
fi
exit $failed
