build-clang/obj/src/io/stl.o: src/io/stl.c src/core/ctx.h include/graft.h \
  src/io/formats.h src/io/ioutil.h

src/core/ctx.h:

include/graft.h:

src/io/formats.h:

src/io/ioutil.h:
