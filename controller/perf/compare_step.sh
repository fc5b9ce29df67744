#!/bin/sh
# Controller step before / after, side by side in one invocation: this tree's bench_step.c
# linked against a baseline revision's controller + mechanics sources (default: main) and
# against this tree's, both compiled here with the CMake Release flags. Wall clock: the two
# binaries alternated ROUNDS times (median ns per step, by row). Instructions: callgrind,
# counted inside fbc_step only (--toggle-collect), per step, by row.
# Usage (repository root, after `make`): controller/perf/compare_step.sh [BASE_REV [ROUNDS [REPEATS]]]
set -eu
BASE=${1:-main}
ROUNDS=${2:-3}
REPEATS=${3:-20}
ROOT=$(pwd)
W=$(mktemp -d /tmp/compare_step.XXXXXX)
FLAGS="-O3 -DNDEBUG -Wall -Wextra -include $ROOT/plant_fmu/fmi/glibc_compat.h -std=gnu11"
mkdir -p "$W/base"
git -C "$ROOT" archive "$BASE" controller/src controller/include mechanics/src mechanics/include | tar -x -C "$W/base"
for side in base new; do
    S=$ROOT
    [ "$side" = base ] && S=$W/base
    cc $FLAGS -I"$S/controller/include" -I"$S/mechanics/include" -I"$ROOT/build/generated" \
        "$ROOT/controller/perf/bench_step.c" "$S"/controller/src/*.c "$S/mechanics/src/fivebar_mechanics.c" \
        -lm -o "$W/bench_$side"
done
echo "baseline: $BASE ($(git -C "$ROOT" rev-parse --short "$BASE")), new: $(git -C "$ROOT" rev-parse --short HEAD)$(git -C "$ROOT" diff --quiet HEAD -- controller mechanics || echo ' + uncommitted changes'); load: $(cut -d' ' -f1-3 /proc/loadavg)"
r=1
while [ "$r" -le "$ROUNDS" ]; do
    for side in base new; do
        echo "round $r, $side:"
        "$W/bench_$side" "$REPEATS" | grep '^| [a-z]' | grep -v '^| variant' || true
    done
    r=$((r + 1))
done
# the closed loop's outputs (fbc_output and the estimator's, every step), byte for byte
echo "outputs of the closed loop, base against new:"
for row in 0 1 2 3 4 5; do  # rows both sides have
    "$W/bench_base" 0 "$row" dump > "$W/dump.base"
    "$W/bench_new" 0 "$row" dump > "$W/dump.new"
    if cmp -s "$W/dump.base" "$W/dump.new"; then r="identical ($(wc -c < "$W/dump.new") bytes)"
    else r="differ: $(cmp -l "$W/dump.base" "$W/dump.new" | wc -l) of $(wc -c < "$W/dump.new") bytes"; fi
    echo "row $row: $r"
done
# instructions per fbc_step: the closed-loop recording and one replay (2 x 601 steps); the
# bench's exit status (the 2 us budget, meaningless under valgrind) is ignored
echo "instructions per fbc_step (callgrind):"
for row in $(seq 0 $(($("$W/bench_new" 0 -1 rows) - 1))); do
    line=""
    for side in base new; do
        # a row the baseline does not have (the sequential decision, API 8): new only
        [ "$side" = base ] && [ "$row" -ge "$("$W/bench_base" 0 -1 rows)" ] && { line=" base -"; continue; }
        valgrind --tool=callgrind --toggle-collect=fbc_step --callgrind-out-file=/dev/null \
            "$W/bench_$side" 1 "$row" > "$W/out.$side.$row" 2> "$W/cg.$side.$row" || true
        ir=$(sed -n 's/.*Collected : *//p' "$W/cg.$side.$row")
        line="$line $side $((ir / 1202))"
    done
    echo "row $row ($(grep '^| [a-z]' "$W/out.new.$row" | grep -v '^| variant' | cut -d'|' -f2 | sed 's/^ *//; s/ *$//')):$line"
done
rm -rf "$W"
