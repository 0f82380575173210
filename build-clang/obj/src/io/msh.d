build-clang/obj/src/io/msh.o: src/io/msh.c src/core/ctx.h include/graft.h \
  src/io/formats.h src/io/ioutil.h

src/core/ctx.h:

include/graft.h:

src/io/formats.h:

src/io/ioutil.h:
