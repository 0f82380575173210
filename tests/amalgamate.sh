#!/bin/sh
# amalgamate.sh SRC.c... - print one C file: graft.h, then each source with
# its private headers inlined at their first use.  Feature macros go first.
awk '
function resolve(inc, from,   d) {
    if ((getline _t < ("src/" inc)) >= 0) { close("src/" inc); return "src/" inc }
    if (inc == "graft.h") return "GRAFT_H"
    d = from; sub(/[^\/]*$/, "", d)
    if ((getline _t < (d inc)) >= 0) { close(d inc); return d inc }
    return ""
}
function emit(path,   line, inc, f) {
    if (path in seen) return
    seen[path] = 1
    print "/* ---- " path " ---- */"
    while ((getline line < path) > 0) {
        if (line ~ /^#define _POSIX_C_SOURCE/) continue
        if (line ~ /^#[ \t]*include[ \t]*"/) {
            inc = line; sub(/^#[ \t]*include[ \t]*"/, "", inc); sub(/".*/, "", inc)
            f = resolve(inc, path)
            if (f == "GRAFT_H") { print "#include \"graft.h\""; continue }
            if (f != "") { emit(f); continue }
        }
        print line
    }
    close(path)
}
BEGIN {
    print "/* graft.c - amalgamation of the graft library (see graft.h). */"
    print "#define _POSIX_C_SOURCE 200809L"
    for (i = 1; i < ARGC; i++) emit(ARGV[i])
    exit
}' "$@"
