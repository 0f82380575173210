#!/bin/sh
# foam.sh BUILD - OpenFOAM's checkMesh on graft meshes (through Gmsh MSH 2.2
# and gmshToFoam, ../shared/tools/foamcheck.sh); skipped when checkMesh, gmsh
# or the shared tools are absent.  Must be "Mesh OK": a box with prism layers,
# and a closed NACA wing with multiple marching directions at its trailing
# edge (--convex_angle 60: fans there, ridge ends at the tip corners).  With
# one direction at the trailing edge (--convex_angle 0) the wing is not:
# skewed prisms there (checkMesh max skewness 6-19).
b=${1:-build}
fc=../shared/tools/foamcheck.sh
if ! command -v checkMesh >/dev/null 2>&1 || ! command -v gmsh >/dev/null 2>&1 || [ ! -f "$fc" ]; then
    echo "SKIP foam: checkMesh, gmsh or $fc not available"
    echo "foam: 0 passed, 0 failed, 1 skipped"
    exit 0
fi
d="$b/tmp/foam"
mkdir -p "$d"
"$b/graft" shape box --size 0.25 -o "$d/box.stl" 2>/dev/null &&
"$b/graft" mesh "$d/box.stl" -o "$d/box.msh" --first_height 5e-3 --layers 3 --surface_size 0.25 \
    --farfield 0.75 --gradation 1.5 >/dev/null 2>&1 || {
    echo "FAIL foam: graft could not make the box mesh"; echo "foam: 0 passed, 1 failed, 0 skipped"; exit 1; }
pass=0 fail=0
foam_one() { # name: checkMesh on $d/$1.msh
    "$b/graft" convert "$d/$1.msh" "$d/${1}22.msh" --msh 22 >/dev/null 2>&1 &&
    bash "$fc" "$d/${1}22.msh" > "$d/$1.log" 2>&1
    if [ $? -eq 0 ]; then
        pass=$((pass + 1))
    else
        cat "$d/$1.log"
        echo "FAIL foam: checkMesh does not say Mesh OK on $1"
        fail=$((fail + 1))
    fi
}
foam_one box
if "$b/graft" shape naca --size 0.2 -o "$d/naca.stl" 2>/dev/null &&
   "$b/graft" mesh "$d/naca.stl" -o "$d/naca.msh" --first_height 2e-3 --layers 4 \
       --surface_size 0.2 --farfield 2 --gradation 1.5 --convex_angle 60 >/dev/null 2>&1; then
    foam_one naca
else
    echo "FAIL foam: graft could not make the NACA mesh"
    fail=$((fail + 1))
fi
echo "foam: $pass passed, $fail failed, 0 skipped"
[ $fail -eq 0 ]
