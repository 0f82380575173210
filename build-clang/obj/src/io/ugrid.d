build-clang/obj/src/io/ugrid.o: src/io/ugrid.c src/core/ctx.h \
  include/graft.h src/io/formats.h src/io/ioutil.h

src/core/ctx.h:

include/graft.h:

src/io/formats.h:

src/io/ioutil.h:
