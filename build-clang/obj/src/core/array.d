build-clang/obj/src/core/array.o: src/core/array.c src/core/array.h \
  include/graft.h src/core/ctx.h

src/core/array.h:

include/graft.h:

src/core/ctx.h:
