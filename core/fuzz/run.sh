#!/usr/bin/env bash
# Build and run the libFuzzer harnesses of the cfql core and of the simulator
# kernel (fuzz_sim: src/cfql/sim/kernel.c), then replay every regression input.
#
#   core/fuzz/run.sh [SECONDS] [BUILD_DIR]   fuzz all harnesses for SECONDS in total
#                                            (default 60), split evenly; then replay
#   core/fuzz/run.sh --replay [BUILD_DIR]    only replay core/fuzz/regressions/
#
# Each harness is built with clang -fsanitize=fuzzer,address,undefined and starts
# from a copy of its seed corpus core/fuzz/corpus/<harness>/ (the repo copy is
# never modified). A crash input is copied to core/fuzz/regressions/<harness>/ and
# the script exits 1; commit that file: the replay step then runs it forever after.
# The replay build uses replay_main.c (no libFuzzer), with ASan + UBSan, so it works
# with gcc too (CC=gcc core/fuzz/run.sh --replay).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
core="$(dirname "$here")"
root="$(dirname "$core")"
harnesses="fuzz_ql fuzz_cql fuzz_fql fuzz_cfql fuzz_robot fuzz_sim"

mode=fuzz
if [ "${1:-}" = "--replay" ]; then
    mode=replay
    shift
fi
total="${1:-60}"
build="${2:-$root/build/fuzz}"
if [ "$mode" = replay ]; then
    build="${1:-$root/build/fuzz}"
fi
mkdir -p "$build"

san="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
cflags="-std=c99 -Wall -Wextra -Werror -g -O1 -I$core/include"
sources=$(ls "$core"/src/*.c)
kernel="$root/src/cfql/sim"

# The sources and include flags a harness builds with: the core, or the simulator kernel.
sources_of() {
    if [ "$1" = fuzz_sim ]; then
        echo "-I$kernel $kernel/kernel.c"
    else
        echo "$sources"
    fi
}

replay() {
    local cc="${CC:-clang}" failed=0 n=0
    for h in $harnesses; do
        # shellcheck disable=SC2086
        if ! "$cc" $cflags $san "$here/$h.c" "$here/replay_main.c" $(sources_of "$h") -o "$build/replay_$h" -lm; then
            echo "fuzz: cannot build the replay runner of $h" >&2
            return 1
        fi
        local dir="$here/regressions/$h"
        [ -d "$dir" ] || continue
        for input in "$dir"/*; do
            [ -f "$input" ] || continue
            n=$((n + 1))
            if ! "$build/replay_$h" "$input" >/dev/null 2>"$build/replay.log"; then
                echo "fuzz: REGRESSION FAILS: $h $input" >&2
                tail -n 20 "$build/replay.log" >&2
                failed=1
            fi
        done
    done
    echo "fuzz: replayed $n regression input(s), $([ $failed = 0 ] && echo all pass || echo FAILURES)"
    return $failed
}

if [ "$mode" = replay ]; then
    replay
    exit $?
fi

count=$(echo $harnesses | wc -w)
per=$(( total / count ))
[ "$per" -ge 1 ] || per=1
status=0
for h in $harnesses; do
    # shellcheck disable=SC2086
    clang $cflags $san -fsanitize=fuzzer "$here/$h.c" $(sources_of "$h") -o "$build/$h" -lm
    work="$build/work_$h"
    rm -rf "$work" && mkdir -p "$work/corpus" "$work/artifacts"
    if [ -d "$here/corpus/$h" ]; then
        cp "$here/corpus/$h"/* "$work/corpus/" 2>/dev/null || true
    fi
    # -rss_limit_mb and -timeout make a hang or a leak a finding too.
    if "$build/$h" -max_total_time="$per" -timeout=10 -rss_limit_mb=1024 -print_final_stats=1 \
        -artifact_prefix="$work/artifacts/" "$work/corpus" >"$work/log" 2>&1; then
        runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/log" | grep -o '[0-9]*$' || echo "?")
        cov=$(grep -o 'cov: [0-9]*' "$work/log" | tail -n 1 | grep -o '[0-9]*' || echo "?")
        echo "fuzz: $h ok: $runs inputs in ${per} s, coverage $cov edges, corpus $(ls "$work/corpus" | wc -l) files"
    else
        status=1
        mkdir -p "$here/regressions/$h"
        for crash in "$work/artifacts"/*; do
            [ -f "$crash" ] || continue
            cp "$crash" "$here/regressions/$h/"
            echo "fuzz: $h FOUND A CRASH: saved core/fuzz/regressions/$h/$(basename "$crash")" >&2
        done
        grep -E "invariant violated|runtime error|ERROR: " "$work/log" | head -n 5 >&2 || true
    fi
done
replay || status=1
exit $status
