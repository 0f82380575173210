build-clang/obj/src/cli/cli.o: src/cli/cli.c src/cli/cli.h \
  include/graft.h

src/cli/cli.h:

include/graft.h:
