# libalign / alignd / alignctl
#
#   make            lib/libalign.a lib/libalign.so client/alignctl daemon/alignd
#   make test       build and run every test
#   make check      the tests again under AddressSanitizer + UndefinedBehaviorSanitizer
#   make install    PREFIX=/usr/local DESTDIR=
#   make demo       the main job (see README.md)
#   make bench      benchmarks and plots (not part of test)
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
HDRS     := $(wildcard include/*.h include/align/*.h lib/*.h client/*.h daemon/*.h)

PROGS    := $(ALIGNCTL) $(if $(DMN_SRC),$(ALIGND))

.PHONY: all test check install uninstall clean demo bench unit integ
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

$(ALIGND): $(DMN_OBJ) $(LIBA)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(LDFLAGS) -o $@ $(DMN_OBJ) $(LIBA) $(UV_LIBS) $(LIBDEPS)

$(O)/daemon/%.o: CFLAGS += $(UV_CFLAGS)

$(O)/tests/%: tests/%.c $(LIBA) $(HDRS) tests/testutil.h
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(CPPFLAGS) $(CFLAGS) $(CMOCKA_CFLAGS) -o $@ $< $(LIBA) $(CMOCKA_LIBS) $(LIBDEPS)

# Unit tests, then integration drivers; each binary's exit code decides.
unit: $(UNIT_BIN)
	@set -e; for t in $(UNIT_BIN); do echo "== $$t"; ./$$t; done

integ: all $(PROGS)
	@set -e; for t in $(INTEG); do echo "== $$t"; \
	  ALIGNCTL=$(CURDIR)/$(ALIGNCTL) ALIGND=$(CURDIR)/$(ALIGND) LIBA=$(CURDIR)/$(LIBA) \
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
