build-clang/obj/src/io/ioutil.o: src/io/ioutil.c src/io/ioutil.h \
  include/graft.h src/core/ctx.h

src/io/ioutil.h:

include/graft.h:

src/core/ctx.h:
