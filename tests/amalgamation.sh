#!/bin/sh
# amalgamation.sh BUILD - build/graft.c + graft.h must compile alone with
# cc -std=c99 -c (catches static names that collide across modules).
b=${1:-build}
make --no-print-directory -s BUILD="$b" "$b/graft.c" >/dev/null || { echo "FAIL make amalgamation"; echo "amalgamation: 0 passed, 1 failed"; exit 1; }
if ${CC:-cc} -std=c99 -pedantic -Wall -c "$b/graft.c" -I"$b" -o "$b/tmp/graft_amalg.o" 2> "$b/tmp/amalg.err"; then
    echo "amalgamation: 1 passed, 0 failed, 0 skipped"
else
    head -20 "$b/tmp/amalg.err"; echo "FAIL amalgamation does not compile"
    echo "amalgamation: 0 passed, 1 failed, 0 skipped"; exit 1
fi
