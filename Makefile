# graft - build, test, check, fuzz, bench, demo.  GNU make; C99, libc, libm.
#
#   make              build/libgraft.a and build/graft
#   make test         every test with our harness; last line "N passed, N failed"
#   make check        the same tests under AddressSanitizer + UBSan
#   make static       build/graft linked statically
#   make amalgamation build/graft.c + build/graft.h (compile alone)
#   make fuzz         libFuzzer targets (clang) in build/fuzz/
#   make bench        benchmarks, printed as ratios against references
#   make demo         the demo
CC      ?= cc
BUILD   ?= build
OPT     ?= -O2
WARN    := -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes \
           -Wdouble-promotion -Wundef
# -ffp-contract=off keeps the expansion arithmetic of the predicates exact.
CFLAGS  ?= $(OPT) -g
ALLCFLAGS := -std=c99 -pedantic $(WARN) -ffp-contract=off $(CFLAGS) $(EXTRA_CFLAGS)
CPPFLAGS := -Iinclude -Isrc
LDLIBS  := -lm -pthread

ROOMS   := core geom mesh io surf vol remesh
LIBSRC  := $(foreach r,$(ROOMS),$(sort $(wildcard src/$(r)/*.c)))
CLISRC  := $(sort $(wildcard src/cli/*.c))
LIBOBJ  := $(LIBSRC:%.c=$(BUILD)/obj/%.o)
CLIOBJ  := $(CLISRC:%.c=$(BUILD)/obj/%.o)
TESTSRC := $(sort $(wildcard tests/*/test_*.c))
TESTBIN := $(TESTSRC:tests/%.c=$(BUILD)/tests/%)
BENCHSRC:= $(sort $(wildcard tests/bench/bench_*.c))
BENCHBIN:= $(BENCHSRC:tests/bench/%.c=$(BUILD)/bench/%)
FUZZSRC := $(sort $(wildcard fuzz/fuzz_*.c))
REPLAYBIN := $(FUZZSRC:fuzz/%.c=$(BUILD)/replay/%)
HARNESS := $(BUILD)/obj/tests/harness.o

.PHONY: all test check static amalgamation fuzz bench demo clean tests-build

all: $(BUILD)/libgraft.a $(BUILD)/graft

$(BUILD)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) -Itests $(ALLCFLAGS) -MMD -MP -c $< -o $@

$(BUILD)/libgraft.a: $(LIBOBJ)
	@mkdir -p $(dir $@)
	rm -f $@
	ar rcs $@ $(LIBOBJ)

$(BUILD)/graft: $(CLIOBJ) $(BUILD)/libgraft.a
	$(CC) $(ALLCFLAGS) $(LDFLAGS) -o $@ $(CLIOBJ) $(BUILD)/libgraft.a $(LDLIBS)

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(HARNESS) $(BUILD)/libgraft.a
	@mkdir -p $(dir $@)
	$(CC) $(ALLCFLAGS) $(LDFLAGS) -o $@ $< $(HARNESS) $(BUILD)/libgraft.a $(LDLIBS)

$(BUILD)/bench/%: $(BUILD)/obj/tests/bench/%.o $(BUILD)/libgraft.a
	@mkdir -p $(dir $@)
	$(CC) $(ALLCFLAGS) $(LDFLAGS) -o $@ $< $(BUILD)/libgraft.a $(LDLIBS)

# Fuzz targets built with a plain main() that replays the seed corpus.
$(BUILD)/replay/%: $(BUILD)/obj/fuzz/%.o $(BUILD)/obj/fuzz/replay.o $(BUILD)/libgraft.a
	@mkdir -p $(dir $@)
	$(CC) $(ALLCFLAGS) $(LDFLAGS) -o $@ $< $(BUILD)/obj/fuzz/replay.o $(BUILD)/libgraft.a $(LDLIBS)

# Build what can be built (-k): a test that does not compile counts as failed.
tests-build:
	-@BUILD=$(BUILD) $(MAKE) -k --no-print-directory all $(TESTBIN) $(REPLAYBIN) 2>&1 | \
	  grep -E 'error:|warning:|Error [0-9]' || true

test: tests-build
	@BUILD=$(BUILD) FORTRAN_LDFLAGS="$(LDFLAGS)" sh tests/run.sh $(TESTBIN) $(REPLAYBIN)

check:
	@$(MAKE) --no-print-directory BUILD=$(BUILD)-check CC=$(CC) \
	  OPT="-O1" EXTRA_CFLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all $(EXTRA_CFLAGS)" \
	  LDFLAGS="-fsanitize=address,undefined" test

static:
	@$(MAKE) --no-print-directory LDFLAGS="-static" all
	@rm -f $(BUILD)/graft $(CLIOBJ)
	@$(MAKE) --no-print-directory LDFLAGS="-static" $(BUILD)/graft
	@file $(BUILD)/graft

# One C file and one header, private headers inlined once, in room order.
amalgamation: $(BUILD)/graft.c
$(BUILD)/graft.c: $(LIBSRC) $(wildcard src/*/*.h) include/graft.h
	@mkdir -p $(BUILD)
	cp include/graft.h $(BUILD)/graft.h
	sh tests/amalgamate.sh $(LIBSRC) > $@.tmp && mv $@.tmp $@

FUZZCC ?= clang
fuzz:
	@mkdir -p $(BUILD)/fuzz
	@for f in $(FUZZSRC); do n=$$(basename $$f .c); \
	  echo "$(FUZZCC) $$f -> $(BUILD)/fuzz/$$n"; \
	  $(FUZZCC) -std=c99 -g -O1 -ffp-contract=off -fsanitize=fuzzer,address,undefined \
	    $(CPPFLAGS) $$f $(LIBSRC) -o $(BUILD)/fuzz/$$n $(LDLIBS) || exit 1; done

bench: all $(BENCHBIN)
	@for b in $(BENCHBIN); do echo "== $$b"; ./$$b || exit 1; done

demo: all
	@sh data/demo.sh $(BUILD)

clean:
	rm -rf $(BUILD) $(BUILD)-check

-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)
