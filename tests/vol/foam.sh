#!/bin/sh
# foam.sh BUILD - OpenFOAM's checkMesh on a graft mesh (through Gmsh MSH 2.2
# and gmshToFoam, ../shared/tools/foamcheck.sh); skipped when checkMesh, gmsh
# or the shared tools are absent.  A box with prism layers must be "Mesh OK".
# Wings are not yet: their single-direction trailing-edge prisms give skewed
# faces (checkMesh max skewness 6-16), see README.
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
    --farfield 0.75 --gradation 1.5 >/dev/null 2>&1 &&
"$b/graft" convert "$d/box.msh" "$d/box22.msh" --msh 22 >/dev/null 2>&1 || {
    echo "FAIL foam: graft could not make the box mesh"; echo "foam: 0 passed, 1 failed, 0 skipped"; exit 1; }
if bash "$fc" "$d/box22.msh" > "$d/box.log" 2>&1; then
    echo "foam: 1 passed, 0 failed, 0 skipped"
else
    cat "$d/box.log"
    echo "FAIL foam: checkMesh does not say Mesh OK on the box"
    echo "foam: 0 passed, 1 failed, 0 skipped"
    exit 1
fi
