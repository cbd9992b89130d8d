# libalign / alignd / alignctl
#
#   make            lib/libalign.a lib/libalign.so client/alignctl daemon/alignd
#   make test       build and run every test
#   make check      the tests again under AddressSanitizer + UndefinedBehaviorSanitizer
#   make tsan       the tests that start threads, under ThreadSanitizer
#   make install    PREFIX=/usr/local DESTDIR= (LIBDIR, BINDIR, ... below)
#   make uninstall  the same variables: removes what install wrote
#   make demo       the main job (see README.md)
#   make bench      benchmarks and plots (not part of test)
#   make deb        Debian packages in DEBDIR (default build/deb)
#   make fuzz       libFuzzer targets (clang), FUZZ_SECONDS each (default 60)
#
# WERROR=1 adds -Werror (CI).  SAN=1 builds into build/san with sanitizers,
# TSAN=1 into build/tsan with ThreadSanitizer.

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
# The client's own dependencies, never the library's: PNG frames
# (client/frameout.c) and ParaView's JSON presets (client/tfjson.c).
PNG_CFLAGS := $(shell $(PKG) --cflags libpng)
PNG_LIBS   := $(shell $(PKG) --libs libpng)
JSON_CFLAGS := $(shell $(PKG) --cflags jansson)
JSON_LIBS   := $(shell $(PKG) --libs jansson)
CLI_LIBS   := $(PNG_LIBS) $(JSON_LIBS)
# NIfTI (niftilib; Debian's libnifti2-dev ships no pkg-config file) and
# bzip2 are alignctl's alone, so that libalign links nothing for them.
NIFTI_CFLAGS := -isystem /usr/include/nifti
NIFTI_LIBS   := -lnifti2 -lznz
BZ2_LIBS     := -lbz2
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
else ifeq ($(TSAN),1)
O        := build/tsan
SANFLAGS := -fsanitize=thread -fno-omit-frame-pointer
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

# gcc's generic tuning vectorizes table lookups with scalar loads; its
# AVX2 and AVX-512 builds of the column march (render_march.c) take the
# gather instructions instead: the same loads, a sixth of the instructions.
GATHERFLAGS := $(shell $(CC) -mtune-ctrl=use_gather -Werror -E -x c /dev/null >/dev/null 2>&1 && \
                 echo -mtune-ctrl=use_gather)

CPPFLAGS += -Iinclude -D_DEFAULT_SOURCE
CFLAGS   += $(WARN) $(OPT) $(SANFLAGS) -fPIC -fvisibility=hidden $(EXR_CFLAGS)
LDFLAGS  += $(SANFLAGS)
LIBDEPS  := $(EXR_LIBS) $(ZLIB_LIBS) -lm
# The wire protocol and authentication (lib/proto/): an internal archive,
# never installed, that alignd, alignctl and the tests link before
# libalign.a (it uses the library's internals); libsodium is its alone.
PROTO_CPPFLAGS := -Ilib/proto
PROTO_LIBS := $(SODIUM_LIBS)

LIB_SRC  := $(sort $(wildcard lib/*.c))
LIB_OBJ  := $(LIB_SRC:%.c=$(O)/%.o)
# On x86-64 the column march (lib/render_march.c) is built twice more, for
# AVX2 and for AVX-512 with 256-bit vectors (its registers and masks; the
# rows are too short for 512), and lib/render_batch.c runs the best the
# processor has.  All three must give the same bits, so no build may fuse
# a multiply and an add: -ffp-contract=off (gcc's default under -std=c11,
# not clang's, whose -mavx512f brings FMA).  The AVX-512 build has no -mfma
# of its own.
ifneq ($(findstring x86_64,$(shell $(CC) -dumpmachine)),)
MARCH_ISAS := avx2 avx512
MARCHFLAGS_avx2   := -mavx2
MARCHFLAGS_avx512 := -mavx2 -mavx512f -mavx512vl -mavx512bw -mavx512dq -mprefer-vector-width=256
LIB_OBJ  += $(MARCH_ISAS:%=$(O)/lib/render_march_%.o)
endif
PROTO_SRC := $(sort $(wildcard lib/proto/*.c))
PROTO_OBJ := $(PROTO_SRC:%.c=$(O)/%.o)
PROTOA   := $(O)/libalign_proto.a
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
HDRS     := $(wildcard include/*.h include/align/*.h lib/*.h lib/proto/*.h client/*.h daemon/*.h)

PROGS    := $(ALIGNCTL) $(if $(DMN_SRC),$(ALIGND))

.PHONY: all test check tsan tsan-run install uninstall clean demo bench unit integ fuzz deb deps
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

$(PROTOA): $(PROTO_OBJ)
	@mkdir -p $(dir $@)
	$(Q)rm -f $@
	@$(if $(Q),echo "  AR      $@")
	$(Q)ar rcs $@ $^

$(O)/lib/proto/%.o: CPPFLAGS += -Ilib $(PROTO_CPPFLAGS)
$(O)/lib/proto/%.o: CFLAGS += $(SODIUM_CFLAGS)

ifneq ($(LIBSO),)
$(LIBSO): $(LIB_OBJ)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -shared -Wl,-soname,libalign.so.$(ABI) $(LDFLAGS) -o $@ $^ $(LIBDEPS)
	$(Q)ln -sf libalign.so.$(VERSION) lib/libalign.so.$(ABI)
	$(Q)ln -sf libalign.so.$(ABI) lib/libalign.so
endif

# libalign_mpi: the node core over MPI (lib/mpi/, include/align_mpi.h),
# built only where mpicc is (Debian: libopenmpi-dev).  It holds the node
# core and the wire codec (internal archives, never exported: a version
# script exports only align_mpi_*) and links libalign.so for the rest, so
# a program that links both has one libalign, whose objects it passes to
# either.  align__fail (lib/fail.c) and the half rounding (lib/half.c) are
# the libalign internals the codec needs: the .so has its own copy of those
# stateless functions.
# alignctl links the same objects statically, and MPI, for render --mpi;
# without MPI it gets client/mpi/render_none.c, which says so.
MPICC    ?= mpicc
HAVE_MPI := $(if $(filter 1,$(SAN) $(TSAN)),,$(shell printf '\043include <mpi.h>\n' | \
              $(MPICC) -fsyntax-only -x c - >/dev/null 2>&1 && echo 1))
ifeq ($(HAVE_MPI),1)
MPI_SO   := lib/libalign_mpi.so.$(VERSION)
MPI_CORE := $(O)/lib/mpi/align_mpi.o $(patsubst %.c,$(O)/%.o,$(filter daemon/node%.c,$(DMN_SRC)))
MPI_OBJ  := $(MPI_CORE) $(filter-out $(O)/lib/proto/auth.o,$(PROTO_OBJ)) $(O)/lib/fail.o \
            $(O)/lib/parse.o $(O)/lib/half.o
CLI_MPI  := $(O)/client/mpi/render_mpi.o $(MPI_CORE)
CLI_LD   := $(MPICC)
all: $(MPI_SO)
$(O)/lib/mpi/align_mpi.o $(O)/client/mpi/render_mpi.o: $(O)/%.o: %.c include/align_mpi.h $(HDRS)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  MPICC   $@")
	$(Q)$(MPICC) $(CPPFLAGS) $(PROTO_CPPFLAGS) -Idaemon -Iclient $(CFLAGS) -c -o $@ $<
$(MPI_SO): $(MPI_OBJ) $(LIBSO)
	@$(if $(Q),echo "  LD      $@")
	@printf '{ global: align_mpi_*; local: *; };\n' >$(O)/libalign_mpi.map
	$(Q)$(MPICC) -shared -Wl,-soname,libalign_mpi.so.$(ABI) -Wl,--version-script=$(O)/libalign_mpi.map \
	  $(LDFLAGS) -o $@ $(MPI_OBJ) $(LIBSO) $(ZLIB_LIBS)
	$(Q)ln -sf libalign_mpi.so.$(VERSION) lib/libalign_mpi.so.$(ABI)
	$(Q)ln -sf libalign_mpi.so.$(ABI) lib/libalign_mpi.so
else
CLI_MPI  := $(O)/client/mpi/render_none.o
CLI_LD   := $(CC)
endif

$(ALIGNCTL): $(CLI_OBJ) $(CLI_MPI) $(PROTOA) $(LIBA)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CLI_LD) $(LDFLAGS) -o $@ $(CLI_OBJ) $(CLI_MPI) $(PROTOA) $(LIBA) $(VOLPACK_LIBS) $(CLI_LIBS) $(NIFTI_LIBS) \
	  $(BZ2_LIBS) $(PROTO_LIBS) $(LIBDEPS)

$(O)/client/%.o: CPPFLAGS += $(PROTO_CPPFLAGS)
$(O)/client/mpi/%.o: CPPFLAGS += -Iclient
$(O)/client/%.o: CFLAGS += $(PNG_CFLAGS) $(JSON_CFLAGS)
$(O)/client/bench_volpack.o: CPPFLAGS += $(VOLPACK_CPPFLAGS)
$(O)/client/volfmt.o: CPPFLAGS += $(NIFTI_CFLAGS)
$(O)/lib/%.o: CFLAGS += $(VECFLAGS)
# The column march's row loops vectorize only when sqrtf need not set errno
# and a value may be computed before it is chosen; neither changes a result.
$(O)/lib/render_march.o $(O)/lib/render_march_%.o: CFLAGS += -fno-math-errno -fno-trapping-math \
  -ffp-contract=off $(GATHERFLAGS)
ifneq ($(MARCH_ISAS),)
$(O)/lib/render_batch.o: CPPFLAGS += -DALIGN_MARCH_X86
$(O)/lib/render_march_%.o: lib/render_march.c $(HDRS)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(CPPFLAGS) $(CFLAGS) $(MARCHFLAGS_$*) -DALIGN_MARCH_ISA=$* -c -o $@ $<
endif

$(ALIGND): $(DMN_OBJ) $(PROTOA) $(LIBA)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(LDFLAGS) -o $@ $(DMN_OBJ) $(PROTOA) $(LIBA) $(UV_LIBS) $(PROTO_LIBS) $(LIBDEPS)

$(O)/daemon/%.o: CPPFLAGS += $(PROTO_CPPFLAGS)
$(O)/daemon/%.o: CFLAGS += $(UV_CFLAGS)

# Unit tests of client pieces also build the piece and link what it needs.
CLIENT_SRC_test_frameout  := client/frameout.c client/seterr.c
CLIENT_LIBS_test_frameout := $(PNG_LIBS)
CLIENT_SRC_test_tfjson    := client/tfjson.c client/seterr.c
CLIENT_LIBS_test_tfjson   := $(JSON_LIBS)
# The node core, on an in-memory ring, with alignd's store.
CLIENT_SRC_test_node := $(filter daemon/node%.c,$(DMN_SRC)) daemon/store.c daemon/log.c
CLIENT_SRC_test_cli_input := client/input.c
CLIENT_SRC_test_ringclient := client/ringclient.c client/input.c client/cli.c
$(O)/tests/test_cli_input: $(CLIENT_SRC_test_cli_input)
$(O)/tests/test_frameout: $(CLIENT_SRC_test_frameout)
$(O)/tests/test_node: $(CLIENT_SRC_test_node)
$(O)/tests/test_tfjson: $(CLIENT_SRC_test_tfjson)
$(O)/tests/test_ringclient: $(CLIENT_SRC_test_ringclient)

$(O)/tests/%: tests/%.c $(PROTOA) $(LIBA) $(HDRS) $(wildcard tests/*.h)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(CPPFLAGS) $(PROTO_CPPFLAGS) -Iclient -Idaemon $(CFLAGS) $(CMOCKA_CFLAGS) $(if $(CLIENT_SRC_$*),$(PNG_CFLAGS) $(JSON_CFLAGS)) \
	  -o $@ $< $(CLIENT_SRC_$*) $(PROTOA) $(LIBA) $(CMOCKA_LIBS) $(CLIENT_LIBS_$*) $(PROTO_LIBS) $(LIBDEPS)

# The test rig's fault injector (tests/probe.c): a program of its own,
# built for the integration tests and never installed; it talks to a ring
# through the client's pieces.
PROBE     := $(O)/tests/probe
PROBE_SRC := client/cli.c client/opts.c client/input.c client/ringclient.c
$(PROBE): tests/probe.c $(PROBE_SRC) $(PROTOA) $(LIBA) $(HDRS)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(CPPFLAGS) $(PROTO_CPPFLAGS) -Iclient $(CFLAGS) -o $@ $< $(PROBE_SRC) \
	  $(PROTOA) $(LIBA) $(PROTO_LIBS) $(LIBDEPS)

# The conf target also needs the daemon's parser.
FUZZ_SRC_conf := daemon/conf.c

$(O)/tests/fuzz/replay_%: tests/fuzz/fuzz_%.c tests/fuzz/replay.c tests/fuzz/fuzz.h $(PROTOA) $(LIBA) $(HDRS)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  REPLAY  $@")
	$(Q)$(CC) $(CPPFLAGS) $(PROTO_CPPFLAGS) -Idaemon $(CFLAGS) -o $@ $< tests/fuzz/replay.c $(FUZZ_SRC_$*) \
	  $(PROTOA) $(LIBA) $(PROTO_LIBS) $(LIBDEPS)

# Unit tests, then integration drivers; each binary's exit code decides.
unit: $(UNIT_BIN)
	@set -e; for t in $(UNIT_BIN); do echo "== $$t"; ./$$t; done

integ: all $(PROGS) $(REPLAY_BIN) $(PROBE)
	@set -e; for t in $(INTEG); do echo "== $$t"; \
	  ALIGNCTL=$(CURDIR)/$(ALIGNCTL) ALIGND=$(CURDIR)/$(ALIGND) LIBA=$(CURDIR)/$(LIBA) \
	  PROBE=$(CURDIR)/$(PROBE) \
	  FUZZ_REPLAY=$(CURDIR)/$(O)/tests/fuzz \
	  PREFIX_TEST=$(CURDIR)/$(O)/inst sh $$t; done

test: all
	@$(MAKE) --no-print-directory unit
	@$(MAKE) --no-print-directory integ

check:
	@$(MAKE) --no-print-directory SAN=1 test

# ThreadSanitizer reports every unordered access to shared memory, where the
# tests' results show only races that changed them: the unit tests that
# start threads (test_threads: distinct objects at once, each renderer with
# threads of its own; test_frameout: the frame writer's thread).
TSAN_TESTS := test_threads test_frameout
tsan:
	@$(MAKE) --no-print-directory TSAN=1 tsan-run

tsan-run: $(TSAN_TESTS:%=$(O)/tests/%)
	@set -e; for t in $^; do echo "== $$t"; \
	  TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 $(TSAN_OPTIONS)" ./$$t; done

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

$(FZ)/lib/proto/%.o: CPPFLAGS += -Ilib $(PROTO_CPPFLAGS)
$(FZ)/lib/proto/%.o: FUZZ_CFLAGS += $(SODIUM_CFLAGS)

$(FZ)/libalign.a: $(LIB_SRC:%.c=$(FZ)/%.o)
	$(Q)rm -f $@
	$(Q)ar rcs $@ $^

$(FZ)/libalign_proto.a: $(PROTO_SRC:%.c=$(FZ)/%.o)
	$(Q)rm -f $@
	$(Q)ar rcs $@ $^

$(FZ)/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz.h $(FZ)/libalign_proto.a $(FZ)/libalign.a $(HDRS)
	@$(if $(Q),echo "  FUZZLD  $@")
	$(Q)$(FUZZ_CC) $(CPPFLAGS) $(PROTO_CPPFLAGS) -Idaemon $(FUZZ_CFLAGS) -fsanitize=fuzzer -o $@ $< \
	  $(FUZZ_SRC_$*) $(FZ)/libalign_proto.a $(FZ)/libalign.a $(PROTO_LIBS) $(LIBDEPS)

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

# Every file install writes is named here, so uninstall removes exactly
# those.  Each recipe line fails make on any error.  LIBDIR takes Debian's
# multiarch path (LIBDIR=/usr/lib/x86_64-linux-gnu); units go where systemd
# looks for those of PREFIX (/usr/local/lib/systemd/system, /usr/lib/...).
BINDIR     ?= $(PREFIX)/bin
SBINDIR    ?= $(PREFIX)/sbin
LIBDIR     ?= $(PREFIX)/lib
INCLUDEDIR ?= $(PREFIX)/include
MANDIR     ?= $(PREFIX)/share/man
DOCDIR     ?= $(PREFIX)/share/doc/libalign
UNITDIR    ?= $(PREFIX)/lib/systemd/system
D          := $(DESTDIR)

MAN_PAGES  := $(sort $(filter-out $(if $(HAVE_MPI),,man/libalign_mpi.3),$(wildcard man/*.[1-8])))
# A page of each function's name, linked to libalign(3), which names them all.
MAN3_LINKS := $(shell sed -n '/^\.Sh NAME/,/^\.Nd/s/^\.Nm \(align_[a-z0-9_]*\).*/\1/p' man/libalign.3)
EXAMPLES   := conf/alignd.conf conf/ring.conf conf/example.scene conf/example.angles \
              $(sort $(wildcard conf/*.tf))
UNITS      := conf/alignd@.service
HEADERS    := $(sort $(wildcard include/align/*.h))

INSTALLED  := $(LIBDIR)/libalign.a $(LIBDIR)/libalign.so.$(VERSION) \
              $(LIBDIR)/libalign.so.$(ABI) $(LIBDIR)/libalign.so $(LIBDIR)/pkgconfig/libalign.pc \
              $(INCLUDEDIR)/align.h $(HEADERS:include/%=$(INCLUDEDIR)/%) \
              $(BINDIR)/alignctl $(SBINDIR)/alignd \
              $(foreach m,$(MAN_PAGES),$(MANDIR)/man$(subst .,,$(suffix $(m)))/$(notdir $(m))) \
              $(MAN3_LINKS:%=$(MANDIR)/man3/%.3) \
              $(EXAMPLES:conf/%=$(DOCDIR)/examples/%) $(UNITS:conf/%=$(UNITDIR)/%)

# libalign_mpi, where it is built: the library, its header, its
# pkg-config file (Requires: Open MPI's own, ompi-c, where it has one;
# else mpicc's flags) and a page of each function's name.
ifeq ($(HAVE_MPI),1)
MPI_MAN3   := $(shell sed -n '/^\.Sh NAME/,/^\.Nd/s/^\.Nm \(align_mpi_[a-z0-9_]*\).*/\1/p' man/libalign_mpi.3)
MPI_PC     := $(firstword $(foreach p,ompi-c mpi-c,$(shell $(PKG) --exists $(p) && echo $(p))))
INSTALLED  += $(LIBDIR)/libalign_mpi.so.$(VERSION) $(LIBDIR)/libalign_mpi.so.$(ABI) \
              $(LIBDIR)/libalign_mpi.so $(LIBDIR)/pkgconfig/libalign_mpi.pc \
              $(INCLUDEDIR)/align_mpi.h $(MPI_MAN3:%=$(MANDIR)/man3/%.3)
install: install-mpi
.PHONY: install-mpi
install-mpi: all
	install -d $(D)$(LIBDIR)/pkgconfig $(D)$(INCLUDEDIR) $(D)$(MANDIR)/man3
	install -m 755 $(MPI_SO) $(D)$(LIBDIR)/
	ln -sf libalign_mpi.so.$(VERSION) $(D)$(LIBDIR)/libalign_mpi.so.$(ABI)
	ln -sf libalign_mpi.so.$(ABI) $(D)$(LIBDIR)/libalign_mpi.so
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@LIBDIR@|$(LIBDIR)|' -e 's|@INCLUDEDIR@|$(INCLUDEDIR)|' \
	  -e 's|@VERSION@|$(VERSION)|' -e 's|@MPIREQ@|$(if $(MPI_PC),$(comma) $(MPI_PC))|' \
	  -e 's|@MPICFLAGS@|$(if $(MPI_PC),, $(shell $(MPICC) --showme:compile))|' \
	  -e 's|@MPILIBS@|$(if $(MPI_PC),, $(shell $(MPICC) --showme:link))|' \
	  lib/mpi/libalign_mpi.pc.in > $(D)$(LIBDIR)/pkgconfig/libalign_mpi.pc
	install -m 644 include/align_mpi.h $(D)$(INCLUDEDIR)/
	set -e; for f in $(MPI_MAN3); do ln -sf libalign_mpi.3 $(D)$(MANDIR)/man3/$$f.3; done
endif
comma := ,

install: all
	install -d $(D)$(LIBDIR)/pkgconfig $(D)$(INCLUDEDIR)/align $(D)$(BINDIR) $(D)$(SBINDIR) \
	  $(D)$(DOCDIR)/examples $(D)$(UNITDIR) $(sort $(foreach m,$(MAN_PAGES),$(D)$(MANDIR)/man$(subst .,,$(suffix $(m)))))
	install -m 644 lib/libalign.a $(D)$(LIBDIR)/
	install -m 755 lib/libalign.so.$(VERSION) $(D)$(LIBDIR)/
	ln -sf libalign.so.$(VERSION) $(D)$(LIBDIR)/libalign.so.$(ABI)
	ln -sf libalign.so.$(ABI) $(D)$(LIBDIR)/libalign.so
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@LIBDIR@|$(LIBDIR)|' -e 's|@INCLUDEDIR@|$(INCLUDEDIR)|' \
	  -e 's|@VERSION@|$(VERSION)|' -e 's|@PRIVLIBS@|$(LIBDEPS)|' lib/libalign.pc.in \
	  > $(D)$(LIBDIR)/pkgconfig/libalign.pc
	install -m 644 include/align.h $(D)$(INCLUDEDIR)/
	install -m 644 $(HEADERS) $(D)$(INCLUDEDIR)/align/
	install -m 755 $(ALIGNCTL) $(D)$(BINDIR)/
	install -m 755 $(ALIGND) $(D)$(SBINDIR)/
	set -e; for m in $(MAN_PAGES); do \
	  install -m 644 $$m $(D)$(MANDIR)/man$${m##*.}/; done
	set -e; for f in $(MAN3_LINKS); do ln -sf libalign.3 $(D)$(MANDIR)/man3/$$f.3; done
	install -m 644 $(EXAMPLES) $(D)$(DOCDIR)/examples/
	sed 's|/usr/local/sbin/alignd|$(SBINDIR)/alignd|' $(UNITS) > $(D)$(UNITDIR)/$(notdir $(UNITS))
	chmod 644 $(D)$(UNITDIR)/$(notdir $(UNITS))
	@# A system install is usable at once: the loader learns the new library.
	if [ -z "$(DESTDIR)" ] && [ "$$(id -u)" -eq 0 ] && command -v ldconfig >/dev/null; then ldconfig; fi

# Debian packages (libalign0, libalign-dev, alignd, alignctl) from a staged
# install, with dpkg-deb: pkg/deb/build.sh.
DEBDIR ?= build/deb
deb: all
	sh pkg/deb/build.sh $(DEBDIR) $(VERSION)

# Only the directories that are ours alone go too.
uninstall:
	rm -f $(INSTALLED:%=$(D)%)
	rmdir $(D)$(INCLUDEDIR)/align $(D)$(DOCDIR)/examples $(D)$(DOCDIR) 2>/dev/null || true

clean:
	rm -rf build lib/libalign.a lib/libalign.so* lib/libalign_mpi.so* $(ALIGNCTL) daemon/alignd
