build-clang/obj/src/cli/cmd_shape.o: src/cli/cmd_shape.c src/cli/cli.h \
  include/graft.h

src/cli/cli.h:

include/graft.h:
