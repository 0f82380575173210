build-clang/obj/src/cli/cmd_check.o: src/cli/cmd_check.c src/cli/cli.h \
  include/graft.h

src/cli/cli.h:

include/graft.h:
