build-clang/obj/src/io/su2.o: src/io/su2.c src/core/ctx.h include/graft.h \
  src/io/formats.h src/io/ioutil.h

src/core/ctx.h:

include/graft.h:

src/io/formats.h:

src/io/ioutil.h:
