build-clang/obj/src/core/ctx.o: src/core/ctx.c src/core/ctx.h \
  include/graft.h

src/core/ctx.h:

include/graft.h:
