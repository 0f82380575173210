#!/bin/sh
# demo.sh BUILD - what graft does today, end to end, with files to open in
# ParaView or Gmsh under BUILD/demo/:
#   1. convert the bundled tetrahedral box (data/box-tets.ugrid + .mapbc) to
#      VTU, Gmsh MSH and SU2 and check each copy;
#   2. make the wing + pylon + nacelle half model with `graft shape`, mesh its
#      surface with `graft surf`, and check the surface;
#   3. the baseline hybrid mesh of that half model with `graft mesh` (prism
#      layers, tetrahedra, symmetry plane y = 0) and a VTU of it.
set -e
b=${1:-build}
g="$b/graft"
d="$b/demo"
mkdir -p "$d"
echo "== 1. bundled mesh: convert and check"
for f in box-tets.vtu box-tets.msh box-tets.su2; do
    "$g" convert data/box-tets.ugrid "$d/$f"
    "$g" check --quiet "$d/$f" && echo "   $d/$f: valid"
done
echo "== 2. surface mesh of a wing + pylon + nacelle half model"
"$g" shape wbn --half -o "$d/wbn-half.stl"
"$g" surf "$d/wbn-half.stl" --size 0.08 -o "$d/wbn-surf.vtu"
"$g" surf "$d/wbn-half.stl" --size 0.08 -o "$d/wbn-surf.stl" 2>/dev/null
"$g" check --allow-open "$d/wbn-surf.stl"
echo "== 3. baseline hybrid mesh of the half model (data/wbn-half.params)"
"$g" mesh "$d/wbn-half.stl" -o "$d/wbn-mesh.ugrid" --params data/wbn-half.params
"$g" convert "$d/wbn-mesh.ugrid" "$d/wbn-mesh.vtu"
echo "== open $d/box-tets.vtu, $d/wbn-surf.vtu and $d/wbn-mesh.vtu in ParaView (colour by 'zone'),"
echo "   or $d/box-tets.msh in Gmsh."
