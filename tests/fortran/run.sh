#!/bin/sh
# run.sh BUILD - compile include/graft.f90 and the Fortran test against
# libgraft.a with gfortran; skipped when gfortran is absent.
b=${1:-build}
if ! command -v gfortran >/dev/null 2>&1; then
    echo "SKIP test_fortran: gfortran not installed"
    echo "test_fortran: 0 passed, 0 failed, 1 skipped"
    exit 0
fi
d="$b/fortran"
mkdir -p "$d" "$b/tmp"
gfortran -std=f2008 -Wall -J "$d" -c include/graft.f90 -o "$d/graft.o" &&
gfortran -std=f2008 -Wall -I "$d" tests/fortran/test_fortran.f90 "$d/graft.o" "$b/libgraft.a" \
    $FORTRAN_LDFLAGS -lm -o "$d/test_fortran" || {
    echo "FAIL test_fortran: does not compile"; echo "test_fortran: 0 passed, 1 failed, 0 skipped"; exit 1; }
"$d/test_fortran" "$b/tmp"
