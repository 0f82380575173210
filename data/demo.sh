#!/bin/sh
# demo.sh BUILD - the demo: convert and check a bundled mesh.
set -e
b=${1:-build}
mkdir -p "$b/demo"
echo "graft demo: (pending: the demo mesh lands with the format readers)"
