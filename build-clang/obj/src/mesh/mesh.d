build-clang/obj/src/mesh/mesh.o: src/mesh/mesh.c src/mesh/mesh.h \
  include/graft.h src/core/ctx.h

src/mesh/mesh.h:

include/graft.h:

src/core/ctx.h:
