#!/bin/sh
# predicates_consistency.sh [BUILD] - build tests/geom/pred_digest.c with
# src/geom/predicates.c under gcc -O0/-O3 and clang -O0/-O3 (all with
# -ffp-contract=off) and compare the digests of signs and values over the
# same deterministic inputs: an exact predicate must give the same answer
# whatever the compiler.  Absent compilers are skipped.
b=${1:-${BUILD:-build}}
dir="$b/tmp/pred_consistency"
mkdir -p "$dir"
pass=0; fail=0; skip=0; ref=""; refname=""
for cc in gcc clang; do
    for opt in -O0 -O3; do
        name="$cc$opt"
        if ! command -v "$cc" >/dev/null 2>&1; then
            echo "SKIP $name: $cc not found"; skip=$((skip + 1)); continue
        fi
        exe="$dir/pred_digest_$cc$opt"
        if ! "$cc" -std=c99 -pedantic $opt -ffp-contract=off -Iinclude -Isrc \
            tests/geom/pred_digest.c src/geom/predicates.c -lm -o "$exe" 2> "$dir/$name.err"; then
            echo "FAIL $name: does not compile"; head -5 "$dir/$name.err"
            fail=$((fail + 1)); continue
        fi
        if ! "$exe" 30000 > "$dir/$name.out" 2>&1; then
            echo "FAIL $name: pred_digest exited with an error"; fail=$((fail + 1)); continue
        fi
        if [ -z "$ref" ]; then
            ref="$dir/$name.out"; refname=$name; pass=$((pass + 1))
            sed "s/^/  $name: /" "$ref"
        elif cmp -s "$ref" "$dir/$name.out"; then
            pass=$((pass + 1))
        else
            echo "FAIL $name: digests differ from $refname"
            diff "$ref" "$dir/$name.out" | sed 's/^/  /'
            fail=$((fail + 1))
        fi
    done
done
echo "predicates_consistency: $pass passed, $fail failed, $skip skipped"
[ "$fail" -eq 0 ]
