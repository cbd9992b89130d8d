# libalign / alignd / alignctl
#
#   make            lib/libalign.a lib/libalign.so client/alignctl daemon/alignd
#   make test       build and run every test
#   make check      the tests again under AddressSanitizer + UndefinedBehaviorSanitizer
#   make install    PREFIX=/usr/local DESTDIR=
#   make demo       the main job (see README.md)
#   make bench      benchmarks and plots (not part of test)
#   make fuzz       libFuzzer targets (clang), FUZZ_SECONDS each (default 60)
#
# WERROR=1 adds -Werror (CI).  SAN=1 builds into build/san with sanitizers.

PREFIX   ?= /usr/local
DESTDIR  ?=
CC       ?= cc
PKG      ?= pkg-config

ABI      := 0
VERSION  := 0.1.0

WARN     := -std=c11 -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes \
            -Wmissing-prototypes -Wno-unused-parameter
OPT      ?= -O2 -g
ifeq ($(WERROR),1)
WARN     += -Werror
endif
# Quiet by default; V=1 shows every command.
ifneq ($(V),1)
Q        := @
endif

EXR_CFLAGS := $(shell $(PKG) --cflags OpenEXR)
EXR_LIBS   := $(filter -lOpenEXRCore%,$(shell $(PKG) --libs OpenEXR)) -pthread
ZLIB_LIBS  := $(shell $(PKG) --libs zlib)
SODIUM_CFLAGS := $(shell $(PKG) --cflags libsodium)
SODIUM_LIBS   := $(shell $(PKG) --libs libsodium)
UV_CFLAGS  := $(shell $(PKG) --cflags libuv)
UV_LIBS    := $(shell $(PKG) --libs libuv)
CMOCKA_CFLAGS := $(shell $(PKG) --cflags cmocka)
CMOCKA_LIBS   := $(shell $(PKG) --libs cmocka)
# VolPack is optional: only `alignctl bench speed` compares against it.
ifneq ($(wildcard /usr/include/volpack.h),)
VOLPACK_CPPFLAGS := -DHAVE_VOLPACK
VOLPACK_LIBS     := -lvolpack
endif

ifeq ($(SAN),1)
O        := build/san
SANFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
OPT      := -O1 -g
LIBA     := $(O)/libalign.a
ALIGNCTL := $(O)/alignctl
ALIGND   := $(O)/alignd
else
O        := build/obj
SANFLAGS :=
LIBA     := lib/libalign.a
LIBSO    := lib/libalign.so.$(VERSION)
ALIGNCTL := client/alignctl
ALIGND   := daemon/alignd
endif

# gcc's -O2 vectorizes only loops of known trip counts; the ray caster's
# row loops are not, so the library asks for its cost model instead.
VECFLAGS := $(shell $(CC) -fvect-cost-model=dynamic -Werror -E -x c /dev/null >/dev/null 2>&1 && \
              echo -fvect-cost-model=dynamic)

CPPFLAGS += -Iinclude -D_DEFAULT_SOURCE
CFLAGS   += $(WARN) $(OPT) $(SANFLAGS) -fPIC -fvisibility=hidden $(EXR_CFLAGS) $(SODIUM_CFLAGS)
LDFLAGS  += $(SANFLAGS)
LIBDEPS  := $(EXR_LIBS) $(ZLIB_LIBS) $(SODIUM_LIBS) -lm

LIB_SRC  := $(sort $(wildcard lib/*.c))
LIB_OBJ  := $(LIB_SRC:%.c=$(O)/%.o)
CLI_SRC  := $(sort $(wildcard client/*.c))
CLI_OBJ  := $(CLI_SRC:%.c=$(O)/%.o)
DMN_SRC  := $(sort $(wildcard daemon/*.c))
DMN_OBJ  := $(DMN_SRC:%.c=$(O)/%.o)
UNIT_SRC := $(sort $(wildcard tests/test_*.c))
UNIT_BIN := $(UNIT_SRC:tests/%.c=$(O)/tests/%)
INTEG    := $(sort $(wildcard tests/it_*.sh))
# Fuzz targets (tests/fuzz/fuzz_NAME.c); replay_NAME is each one with a plain
# main() that runs it over files, built like the unit tests.
FUZZ_NAMES := wire nrrd angles tf conf
REPLAY_BIN := $(FUZZ_NAMES:%=$(O)/tests/fuzz/replay_%)
HDRS     := $(wildcard include/*.h include/align/*.h lib/*.h client/*.h daemon/*.h)

PROGS    := $(ALIGNCTL) $(if $(DMN_SRC),$(ALIGND))

.PHONY: all test check install uninstall clean demo bench unit integ fuzz
all: $(LIBA) $(LIBSO) $(PROGS)

$(O)/%.o: %.c $(HDRS)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@ $<

$(LIBA): $(LIB_OBJ)
	@mkdir -p $(dir $@)
	$(Q)rm -f $@
	@$(if $(Q),echo "  AR      $@")
	$(Q)ar rcs $@ $^

ifneq ($(SAN),1)
$(LIBSO): $(LIB_OBJ)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -shared -Wl,-soname,libalign.so.$(ABI) $(LDFLAGS) -o $@ $^ $(LIBDEPS)
	$(Q)ln -sf libalign.so.$(VERSION) lib/libalign.so.$(ABI)
	$(Q)ln -sf libalign.so.$(ABI) lib/libalign.so
endif

$(ALIGNCTL): $(CLI_OBJ) $(LIBA)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(LDFLAGS) -o $@ $(CLI_OBJ) $(LIBA) $(VOLPACK_LIBS) $(LIBDEPS)

$(O)/client/bench_volpack.o: CPPFLAGS += $(VOLPACK_CPPFLAGS)
$(O)/lib/%.o: CFLAGS += $(VECFLAGS)
# The column march's row loops vectorize only when sqrtf need not set errno
# and a value may be computed before it is chosen; neither changes a result.
$(O)/lib/render_batch.o: CFLAGS += -fno-math-errno -fno-trapping-math

$(ALIGND): $(DMN_OBJ) $(LIBA)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(LDFLAGS) -o $@ $(DMN_OBJ) $(LIBA) $(UV_LIBS) $(LIBDEPS)

$(O)/daemon/%.o: CFLAGS += $(UV_CFLAGS)

$(O)/tests/%: tests/%.c $(LIBA) $(HDRS) $(wildcard tests/*.h)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(CPPFLAGS) $(CFLAGS) $(CMOCKA_CFLAGS) -o $@ $< $(LIBA) $(CMOCKA_LIBS) $(LIBDEPS)

# The conf target also needs the daemon's parser.
FUZZ_SRC_conf := daemon/conf.c

$(O)/tests/fuzz/replay_%: tests/fuzz/fuzz_%.c tests/fuzz/replay.c tests/fuzz/fuzz.h $(LIBA) $(HDRS)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  REPLAY  $@")
	$(Q)$(CC) $(CPPFLAGS) -Idaemon $(CFLAGS) -o $@ $< tests/fuzz/replay.c $(FUZZ_SRC_$*) \
	  $(LIBA) $(LIBDEPS)

# Unit tests, then integration drivers; each binary's exit code decides.
unit: $(UNIT_BIN)
	@set -e; for t in $(UNIT_BIN); do echo "== $$t"; ./$$t; done

integ: all $(PROGS) $(REPLAY_BIN)
	@set -e; for t in $(INTEG); do echo "== $$t"; \
	  ALIGNCTL=$(CURDIR)/$(ALIGNCTL) ALIGND=$(CURDIR)/$(ALIGND) LIBA=$(CURDIR)/$(LIBA) \
	  FUZZ_REPLAY=$(CURDIR)/$(O)/tests/fuzz \
	  PREFIX_TEST=$(CURDIR)/$(O)/inst sh $$t; done

test: all
	@$(MAKE) --no-print-directory unit
	@$(MAKE) --no-print-directory integ

check:
	@$(MAKE) --no-print-directory SAN=1 test

demo: all
	./$(ALIGNCTL) model table1 && ./$(ALIGNCTL) demo

bench: all
	ALIGNCTL=$(CURDIR)/$(ALIGNCTL) sh tests/bench/run.sh

# libFuzzer: the library again with clang, coverage and ASan + UBSan, into
# build/fuzz; then each target for FUZZ_SECONDS, one process at a time, on a
# scratch corpus seeded from tests/fuzz/corpus and tests/fuzz/regress.
# Crashes, and single allocations above 256 MiB (no input of max_len bytes
# should cost that), are written to build/fuzz/crash/ and stop make.
FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 60
FZ           := build/fuzz
FUZZ_SAN     := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
FUZZ_CFLAGS  := $(WARN) -O1 -g $(FUZZ_SAN) $(EXR_CFLAGS)
# Inputs longer than these find nothing new and slow every run.
FUZZ_LEN_wire   := 65536
FUZZ_LEN_nrrd   := 65536
FUZZ_LEN_angles := 256
FUZZ_LEN_tf     := 8192
FUZZ_LEN_conf   := 8192

$(FZ)/%.o: %.c $(HDRS)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  FUZZCC  $@")
	$(Q)$(FUZZ_CC) $(CPPFLAGS) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link -c -o $@ $<

$(FZ)/libalign.a: $(LIB_SRC:%.c=$(FZ)/%.o)
	$(Q)rm -f $@
	$(Q)ar rcs $@ $^

$(FZ)/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz.h $(FZ)/libalign.a $(HDRS)
	@$(if $(Q),echo "  FUZZLD  $@")
	$(Q)$(FUZZ_CC) $(CPPFLAGS) -Idaemon $(FUZZ_CFLAGS) -fsanitize=fuzzer -o $@ $< \
	  $(FUZZ_SRC_$*) $(FZ)/libalign.a $(LIBDEPS)

# FUZZ_RUNS=N FUZZ_SEED=S instead runs N inputs from seed S: a pass bounded
# in work rather than time, near-repeatable, which is what CI wants.
FUZZ_BOUND = $(if $(FUZZ_RUNS),-runs=$(FUZZ_RUNS) -seed=$(or $(FUZZ_SEED),1),-max_total_time=$(FUZZ_SECONDS))

define fuzz_run
	@echo "== fuzz_$(1): $(if $(FUZZ_RUNS),$(FUZZ_RUNS) runs,$(FUZZ_SECONDS) s)"
	@mkdir -p $(FZ)/corpus/$(1) $(FZ)/crash
	$(Q)$(FZ)/fuzz_$(1) $(FUZZ_BOUND) -max_len=$(FUZZ_LEN_$(1)) \
	  -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=256 -print_final_stats=1 \
	  -artifact_prefix=$(FZ)/crash/$(1)- $(patsubst %,-dict=%,$(wildcard tests/fuzz/$(1).dict)) \
	  $(FZ)/corpus/$(1) tests/fuzz/corpus/$(1) $(wildcard tests/fuzz/regress/$(1))

endef

fuzz: $(FUZZ_NAMES:%=$(FZ)/fuzz_%)
	$(foreach n,$(FUZZ_NAMES),$(call fuzz_run,$(n)))

install: all
	install -d $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/include/align \
	  $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/sbin \
	  $(DESTDIR)$(PREFIX)/share/man/man1 $(DESTDIR)$(PREFIX)/share/man/man3 \
	  $(DESTDIR)$(PREFIX)/share/man/man5 $(DESTDIR)$(PREFIX)/share/man/man8
	install -m 644 lib/libalign.a $(DESTDIR)$(PREFIX)/lib/
	install -m 755 lib/libalign.so.$(VERSION) $(DESTDIR)$(PREFIX)/lib/
	ln -sf libalign.so.$(VERSION) $(DESTDIR)$(PREFIX)/lib/libalign.so.$(ABI)
	ln -sf libalign.so.$(ABI) $(DESTDIR)$(PREFIX)/lib/libalign.so
	install -m 644 include/align.h $(DESTDIR)$(PREFIX)/include/
	install -m 644 include/align/*.h $(DESTDIR)$(PREFIX)/include/align/
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|$(VERSION)|' \
	  -e 's|@PRIVLIBS@|$(LIBDEPS)|' lib/libalign.pc.in \
	  > $(DESTDIR)$(PREFIX)/lib/pkgconfig/libalign.pc
	install -m 755 $(ALIGNCTL) $(DESTDIR)$(PREFIX)/bin/
	if [ -f $(ALIGND) ]; then install -m 755 $(ALIGND) $(DESTDIR)$(PREFIX)/sbin/; fi
	for m in man/*.[1-8]; do s=$${m##*.}; install -m 644 $$m $(DESTDIR)$(PREFIX)/share/man/man$$s/; done

uninstall:
	rm -f $(DESTDIR)$(PREFIX)/lib/libalign.* $(DESTDIR)$(PREFIX)/lib/pkgconfig/libalign.pc
	rm -rf $(DESTDIR)$(PREFIX)/include/align $(DESTDIR)$(PREFIX)/include/align.h
	rm -f $(DESTDIR)$(PREFIX)/bin/alignctl $(DESTDIR)$(PREFIX)/sbin/alignd

clean:
	rm -rf build lib/libalign.a lib/libalign.so* $(ALIGNCTL) daemon/alignd
