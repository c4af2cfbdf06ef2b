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

# harness | source | literal text | replacement | what the bug is
# (fuzz_sim's source is the simulator kernel, src/cfql/sim/kernel.c; the others' are core/src.)
mutants=(
  "fuzz_cql|cql.c|(magnitude > (uint32_t)(UINT16_MAX - *q))|(0)|compact QL increase wraps past UINT16_MAX"
  "fuzz_cfql|cfql.c|*q = (d > room) ? (uint16_t)UINT16_MAX : (uint16_t)(*q + d);|*q = (uint16_t)(*q + d); (void)room;|CFQL increase wraps past UINT16_MAX"
  "fuzz_fql|fql.c|(p->actions[k][i] > CFQL_SPEED_LIMIT)|(0)|FQL init accepts wheel speeds above the limit"
  "fuzz_ql|ql.c|p->alpha <= 1.0f|p->alpha <= 2.0f|QL init accepts alpha > 1"
  "fuzz_sim|kernel.c|            if (hit[i]) {|            if (0) {|simulator applies a move into an obstacle"
  "fuzz_sim|kernel.c|    v = v >= s->adc_max ? s->adc_max : v;|    (void)s;|simulator ADC reading is not clamped to adc_max"
)

applied=0
failed=0
for m in "${mutants[@]}"; do
    IFS='|' read -r harness src pattern replacement what <<<"$m"
    dir="$build/$harness-$src-$applied"
    rm -rf "$dir" && mkdir -p "$dir/src" "$dir/corpus"
    if [ "$harness" = fuzz_sim ]; then
        origin="$root/src/cfql/sim"
        cp "$origin/kernel.c" "$origin/kernel.h" "$dir/src/"
    else
        origin="$core/src"
        cp "$core"/src/*.c "$dir/src/"
    fi
    if ! grep -qF -- "$pattern" "$dir/src/$src"; then
        echo "selftest: SKIP $what (pattern gone from $origin/$src)"
        continue
    fi
    applied=$((applied + 1))
    PAT="$pattern" REP="$replacement" perl -0pi -e 's/\Q$ENV{PAT}\E/$ENV{REP}/' "$dir/src/$src"
    clang -std=c99 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
        -I"$dir/src" -I"$core/include" "$here/$harness.c" "$dir"/src/*.c -o "$dir/fuzz" -lm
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
