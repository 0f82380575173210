build-clang/obj/src/cli/cmd_stretch.o: src/cli/cmd_stretch.c \
  src/cli/cli.h include/graft.h

src/cli/cli.h:

include/graft.h:
