build-clang/obj/src/cli/cmd_convert.o: src/cli/cmd_convert.c \
  src/cli/cli.h include/graft.h

src/cli/cli.h:

include/graft.h:
