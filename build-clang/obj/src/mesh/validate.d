build-clang/obj/src/mesh/validate.o: src/mesh/validate.c \
  src/mesh/validate.h include/graft.h src/core/ctx.h src/mesh/mesh.h

src/mesh/validate.h:

include/graft.h:

src/core/ctx.h:

src/mesh/mesh.h:
