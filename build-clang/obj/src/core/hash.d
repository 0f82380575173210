build-clang/obj/src/core/hash.o: src/core/hash.c src/core/hash.h \
  include/graft.h src/core/ctx.h

src/core/hash.h:

include/graft.h:

src/core/ctx.h:
