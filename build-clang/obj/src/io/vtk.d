build-clang/obj/src/io/vtk.o: src/io/vtk.c src/core/ctx.h include/graft.h \
  src/io/formats.h src/io/ioutil.h

src/core/ctx.h:

include/graft.h:

src/io/formats.h:

src/io/ioutil.h:
