#!/bin/sh
# layers.sh - dependencies point one way:
#   core < geom < mesh < io, surf < vol < remesh < cli
# (io never includes a mesher; meshers never include io).
pass=0; fail=0
allowed() {
    case "$1" in
    core) echo "core" ;;
    geom) echo "core geom" ;;
    mesh) echo "core geom mesh" ;;
    io) echo "core geom mesh io" ;;
    surf) echo "core geom mesh surf" ;;
    vol) echo "core geom mesh surf vol" ;;
    remesh) echo "core geom mesh surf vol remesh" ;;
    cli) echo "core geom mesh io surf vol remesh cli" ;;
    esac
}
for room in core geom mesh io surf vol remesh cli; do
    ok=$(allowed "$room")
    for f in src/$room/*.c src/$room/*.h; do
        [ -f "$f" ] || continue
        for inc in $(sed -nE 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"([a-z]+)\/.*/\1/p' "$f"); do
            case " $ok " in
            *" $inc "*) ;;
            *) fail=$((fail + 1)); echo "FAIL $f includes $inc/ (room $room may use: $ok)" ;;
            esac
        done
    done
done
[ "$fail" -eq 0 ] && pass=1
echo "layers: $pass passed, $fail failed, 0 skipped"
[ "$fail" -eq 0 ]
