build-clang/obj/src/io/format.o: src/io/format.c src/core/ctx.h \
  include/graft.h src/io/formats.h src/io/ioutil.h src/mesh/mesh.h \
  src/mesh/validate.h

src/core/ctx.h:

include/graft.h:

src/io/formats.h:

src/io/ioutil.h:

src/mesh/mesh.h:

src/mesh/validate.h:
