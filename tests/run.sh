#!/bin/sh
# run.sh TEST... - run each test binary (and the repository checks), sum
# their "N passed, N failed, N skipped" lines.  A binary that is missing
# (did not build), crashes or times out counts as one failure.
pass=0; fail=0; skip=0
tally() { # $1 = output file, $2 = exit code, $3 = name
    line=$(grep -E '[0-9]+ passed, [0-9]+ failed' "$1" | tail -n 1)
    if [ -n "$line" ]; then
        p=$(echo "$line" | sed -E 's/.* ([0-9]+) passed.*/\1/; s/^([0-9]+) passed.*/\1/')
        f=$(echo "$line" | sed -E 's/.* ([0-9]+) failed.*/\1/')
        s=$(echo "$line" | sed -nE 's/.* ([0-9]+) skipped.*/\1/p')
        pass=$((pass + p)); fail=$((fail + f)); skip=$((skip + ${s:-0}))
        if [ "$2" -ne 0 ] && [ "$f" -eq 0 ]; then fail=$((fail + 1)); echo "FAIL $3: exit $2"; fi
    else
        fail=$((fail + 1)); echo "FAIL $3: no result line (exit $2)"
    fi
}
out=${BUILD:-build}/tmp/run.out
mkdir -p "${BUILD:-build}/tmp"
for t in "$@"; do
    name=$(basename "$t")
    if [ ! -x "$t" ]; then
        echo "FAIL $name: did not build"; fail=$((fail + 1)); continue
    fi
    case "$t" in
    */replay/*) timeout 600 "$t" "fuzz/corpus/$name" > "$out" 2>&1 ;;
    *) timeout 900 "$t" > "$out" 2>&1 ;;
    esac
    rc=$?
    grep -E '^(FAIL|SKIP)' "$out" | head -20
    tally "$out" "$rc" "$name"
    tail -n 1 "$out"
done
sh tests/layers.sh > "$out" 2>&1; rc=$?; grep FAIL "$out"; tally "$out" "$rc" layers
sh tests/geom/predicates_consistency.sh "${BUILD:-build}" > "$out" 2>&1; rc=$?; grep -A3 FAIL "$out"; tally "$out" "$rc" predicates_consistency
sh tests/fortran/run.sh "${BUILD:-build}" > "$out" 2>&1; rc=$?; grep -E 'FAIL|SKIP' "$out"; tally "$out" "$rc" test_fortran
sh tests/vol/foam.sh "${BUILD:-build}" > "$out" 2>&1; rc=$?; grep -E "FAIL|SKIP" "$out"; tally "$out" "$rc" foam
sh tests/amalgamation.sh "${BUILD:-build}" > "$out" 2>&1; rc=$?; grep -E 'FAIL|error' "$out" | head; tally "$out" "$rc" amalgamation
echo "$pass passed, $fail failed, $skip skipped"
[ "$fail" -eq 0 ]
