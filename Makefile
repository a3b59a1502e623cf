# zoomcal: the one entry point.
#
#   make deps      install missing Debian packages (apt-get as root, sudo otherwise)
#   make / all     build/lib/libzoomcal.{a,so}, build/bin/zoomcal, build/bin/zc-*
#   make test      every cmocka suite and fuzz-corpus replay, plain and under ASan+UBSan
#   make demo      the main job on built-in data
#   make bench     side-by-side benchmarks against OpenCV / GSL
#   make cross     lib (and firmware_tools' pure core) for Cortex-M4F, sizes and stack use
#   make fuzz      libFuzzer harnesses for FUZZ_TIME seconds each
#   make install PREFIX=/usr/local
#   make clean
#
# Layout conventions (so a new file needs no Makefile change):
#   lib/src/*.c                       -> libzoomcal (C99, libm only)
#   firmware_tools/core/*.c           -> pure, freestanding decoders/codecs (also cross-built)
#   firmware_tools/io/*.c             -> device I/O (libgpiod, V4L2, termios)
#   firmware_tools/tools/<name>.c     -> build/bin/<name> (one main each)
#   calibrate/**/*.cpp but main.cpp   -> the host core (C++17, Eigen, OpenCV)
#   calibrate/main.cpp                -> build/bin/zoomcal
#   tests/lib/test_*.c                -> cmocka suites against libzoomcal
#   tests/firmware_tools/test_*.c     -> cmocka suites against firmware_tools
#   tests/calibrate/test_*.cpp        -> cmocka suites against the host core
#   tests/fuzz/fuzz_<part>_<name>.c|cpp, corpus in tests/fuzz/corpus/<part>_<name>/
#   bench/bench_*.c|cpp               -> benchmark programs run by `make bench`
#   */*.mk, tests/*/*.mk              -> per-part additions, included below

SHELL := /bin/bash
.DEFAULT_GOAL := all

BUILD ?= build
SAN ?= 0
PREFIX ?= /usr/local
FUZZ_TIME ?= 60
CC := gcc
CXX := g++
CROSS_CC := arm-none-eabi-gcc
PKG_CONFIG ?= pkg-config

# Debian packages, by what needs them. `make`, `make demo` and `make install` install only the
# build set (DEPS_BUILD); `make test`, `make bench`, `make cross` and `make fuzz` install all of them;
# `make deps` installs all of them too.
DEPS_BUILD_PACKAGES := build-essential pkg-config libeigen3-dev libopencv-dev libgpiod-dev libv4l-dev \
	libpng-dev libjpeg62-turbo-dev gnuplot-nox liblensfun-dev liblensfun-data-v1 \
	libtbb-dev liblapack-dev libblas-dev libglx-dev zlib1g-dev
DEPS_TEST_PACKAGES := libcmocka-dev libgsl-dev gcc-arm-none-eabi libnewlib-arm-none-eabi \
	binutils-arm-none-eabi qemu-system-arm clang libclang-rt-14-dev libmrcal-dev \
	chromium python3-opencv python3-yaml python3-mrcal python3-jsonschema
DEPS_PACKAGES := $(DEPS_BUILD_PACKAGES) $(DEPS_TEST_PACKAGES)

ifeq ($(NODEPS),1)
DEPS :=
DEPS_ALL :=
else
DEPS := deps-build
DEPS_ALL := deps
endif

# `make test` (and demo) run in parallel by default: with no -j given, this many jobs, one more
# than the cores: several test programs wait on timeouts and pseudo-terminals for seconds with
# the processor idle (a slow camera's reply), and a compile then takes the core.
JOBS ?= $(shell echo $$(( $$(nproc 2>/dev/null || echo 1) + 1 )))

# -g1: line tables (what backtraces and sanitizer reports print) without the full debug info,
# which cost a quarter of every C++ compile. The sanitized build is compiled with -Og: ASan+UBSan
# at -O2 took 3-4x as long to compile (33 s against 8 s for one adjustment file) for tests that
# run only about 1.5x faster. Either may be overridden: make OPT='-O0 -g'.
ifeq ($(SAN),1)
OPT ?= -Og -g1
else
OPT ?= -O2 -g1
endif
WARN := -Wall -Wextra -Werror
ifeq ($(SAN),1)
SANFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
else
SANFLAGS :=
endif

CFLAGS := -std=c99 $(WARN) $(OPT) $(SANFLAGS) -MMD -MP
CXXFLAGS := -std=c++17 $(WARN) $(OPT) $(SANFLAGS) -MMD -MP
# Host programs link with gold (binutils, beside the default linker) where the compiler driver
# accepts it: a test program against the host core's archive links in 0.5 s instead of 1.2-1.6 s,
# and `make test` links about 120 of them.
FAST_LD := $(shell $(CC) -fuse-ld=gold -Wl,--version >/dev/null 2>&1 && echo -fuse-ld=gold)
LDFLAGS := $(SANFLAGS) $(FAST_LD)

LIB_INC := -Ilib/include
# pkg-config is evaluated lazily (=), so `make deps` can run before the packages exist.
PC = $(shell $(PKG_CONFIG) --cflags $(1) 2>/dev/null)
PL = $(shell $(PKG_CONFIG) --libs $(1) 2>/dev/null)
CMOCKA_CFLAGS = $(call PC,cmocka)
CMOCKA_LIBS = $(call PL,cmocka)
HOST_PKGS := eigen3 opencv4
# Eigen and OpenCV as system headers (-isystem): their own warnings are theirs, and stay silent
# also when they come from the precompiled header.
HOST_CFLAGS = $(patsubst -I%,-isystem %,$(call PC,$(HOST_PKGS)))
# The OpenCV modules zoomcal uses (Debian's libopencv-dev provides them and opencv4.pc).
# zoomcal itself reads and writes images through libpng/libjpeg (calibrate/io/image_codec.h), not
# OpenCV's imgcodecs, whose Debian build loads ~120 shared libraries (GDAL) at every start-up.
# Tests and benchmarks also link imgcodecs, as the peer their results are checked against.
HOST_LIBS = -lopencv_calib3d -lopencv_features2d -lopencv_flann -lopencv_imgproc -lopencv_core -lpng -ljpeg
PEER_LIBS = -lopencv_imgcodecs
# The zoomcal binary takes OpenCV's modules from their static archives (Debian's libopencv-*-dev
# ship them beside the shared libraries), the rest of HOST_LIBS and the archives' own
# dependencies shared: at every start the dynamic loader then maps and relocates five large
# libraries fewer (36,000 relocations), a fifth of `zoomcal --version`'s 18 ms. Tests and
# benchmarks link the shared modules (the same code).
OPENCV_STATIC_DEPS = -ltbb -llapack -lblas -lz -lGLX -ldl -lpthread
CAL_BIN_LIBS = -Wl,-Bstatic $(filter -lopencv_%,$(HOST_LIBS)) -Wl,-Bdynamic $(filter-out -lopencv_%,$(HOST_LIBS)) \
	$(OPENCV_STATIC_DEPS)
FW_PKGS := libgpiod libv4l2
FW_CFLAGS = $(call PC,$(FW_PKGS))
FW_LIBS = $(call PL,$(FW_PKGS)) -lutil
GSL_LIBS = $(call PL,gsl)
GSL_CFLAGS = $(call PC,gsl)

# ---------------------------------------------------------------- sources
LIB_SRCS := $(wildcard lib/src/*.c)
LIB_HDRS := $(wildcard lib/include/zoomcal/*.h)
LIB_OBJS := $(LIB_SRCS:%.c=$(BUILD)/obj/%.o)
LIB_A := $(BUILD)/lib/libzoomcal.a
LIB_SO := $(BUILD)/lib/libzoomcal.so

FW_CORE_SRCS := $(wildcard firmware_tools/core/*.c)
FW_IO_SRCS := $(wildcard firmware_tools/io/*.c)
FW_TOOL_SRCS := $(wildcard firmware_tools/tools/*.c)
FW_OBJS := $(FW_CORE_SRCS:%.c=$(BUILD)/obj/%.o) $(FW_IO_SRCS:%.c=$(BUILD)/obj/%.o)
FW_A := $(if $(FW_OBJS),$(BUILD)/lib/libzcfw.a)
FW_TOOLS := $(patsubst firmware_tools/tools/%.c,$(BUILD)/bin/%,$(FW_TOOL_SRCS))
FW_INC := -Ifirmware_tools

CAL_ALL_SRCS := $(filter-out calibrate/main.cpp,$(shell find calibrate -name '*.cpp' 2>/dev/null | sort))
# The costliest to compile first (seconds under ASan+UBSan, measured: 27, 21, 16, 10, 8, 6, 5, 5,
# 4, 4 of about 210 for all 67), so that make starts them while the cores are free and the
# archive every test program waits for is not held up by one of them started last.
CAL_HEAVY_SRCS := $(filter $(CAL_ALL_SRCS),calibrate/linalg/dense.cpp calibrate/adjust/opencv_export.cpp \
	calibrate/adjust/adjustment.cpp calibrate/adjust/initial.cpp calibrate/cmd_calibrate.cpp \
	calibrate/report/figures.cpp calibrate/table/export_table.cpp calibrate/table/builder.cpp \
	calibrate/zoom/zoom_grid.cpp calibrate/cmd_simulate.cpp)
CAL_SRCS := $(CAL_HEAVY_SRCS) $(filter-out $(CAL_HEAVY_SRCS),$(CAL_ALL_SRCS))
CAL_OBJS := $(CAL_SRCS:%.cpp=$(BUILD)/obj/%.o)
CAL_A := $(if $(CAL_OBJS),$(BUILD)/lib/libzccalib.a)
CAL_BIN := $(if $(wildcard calibrate/main.cpp),$(BUILD)/bin/zoomcal)
CAL_INC := -Icalibrate $(FW_INC)

# ---------------------------------------------------------------- tests
TEST_LIB_SRCS := $(wildcard tests/lib/test_*.c)
TEST_FW_SRCS := $(wildcard tests/firmware_tools/test_*.c)
TEST_CAL_SRCS := $(wildcard tests/calibrate/test_*.cpp)
TEST_LIB_BINS := $(TEST_LIB_SRCS:%.c=$(BUILD)/%)
TEST_FW_BINS := $(TEST_FW_SRCS:%.c=$(BUILD)/%)
# The longest programs (a minute or more under the sanitizers) first, so that none of them is
# started last and runs alone at the end of `make test`.
TEST_CAL_FIRST := test_detect test_jitter test_zoom_grid test_crossfit test_adjust_tele test_adjust_robust \
	test_export_snooping test_detect_real test_simulate
TEST_CAL_ALL := $(TEST_CAL_SRCS:%.cpp=$(BUILD)/%)
TEST_CAL_SLOW := $(foreach t,$(TEST_CAL_FIRST),$(filter %/$(t),$(TEST_CAL_ALL)))
TEST_CAL_BINS := $(TEST_CAL_SLOW) $(filter-out $(TEST_CAL_SLOW),$(TEST_CAL_ALL))

FUZZ_SRCS := $(wildcard tests/fuzz/fuzz_*.c tests/fuzz/fuzz_*.cpp)
FUZZ_NAMES := $(basename $(notdir $(FUZZ_SRCS)))
FUZZ_REPLAY_BINS := $(FUZZ_NAMES:%=$(BUILD)/fuzz-replay/%)

# Parts append to these in their .mk files.
TEST_BINS := $(TEST_CAL_BINS) $(TEST_LIB_BINS) $(TEST_FW_BINS) $(FUZZ_REPLAY_BINS)
TEST_EXTRA :=
ALL_EXTRA :=
BENCH_EXTRA :=
DEMO_DEPS :=

BENCH_SRCS := $(wildcard bench/bench_*.c bench/bench_*.cpp)
BENCH_BINS := $(patsubst bench/%,$(BUILD)/bench/%,$(basename $(BENCH_SRCS)))

-include $(wildcard lib/*.mk firmware_tools/*.mk calibrate/*.mk tables/*.mk tests/*/*.mk bench/*.mk)

.PHONY: all deps deps-build test test-variants run-tests demo demo-build bench bench-run cross cross-report fuzz fuzz-run install clean FORCE
all: $(LIB_A) $(LIB_SO) $(FW_TOOLS) $(CAL_BIN) $(ALL_EXTRA)

deps:
	@scripts/deps.sh $(DEPS_PACKAGES)
deps-build:
	@scripts/deps.sh $(DEPS_BUILD_PACKAGES)

# ---------------------------------------------------------------- compile rules
# -O3: the batch loops of model.c run ~2x faster when vectorized (bench/bench_model.cpp).
$(BUILD)/obj/lib/%.o: lib/%.c $(MAKEFILE_LIST) | $(DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -O3 -fPIC $(LIB_INC) -Ilib/src -c $< -o $@

$(BUILD)/obj/firmware_tools/core/%.o: firmware_tools/core/%.c | $(DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) $(LIB_INC) $(FW_INC) -c $< -o $@

$(BUILD)/obj/firmware_tools/%.o: firmware_tools/%.c | $(DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -D_DEFAULT_SOURCE $(LIB_INC) $(FW_INC) $(FW_CFLAGS) -c $< -o $@

# One precompiled header per build (calibrate/pch.h: Eigen, OpenCV, the standard library),
# included first in every C++ compile of calibrate/, tests/ and bench/ (-include). GCC uses the
# .gch when the flags match and otherwise parses the header itself, so a mismatch is only slower.
PCH := $(BUILD)/obj/pch/zc_pch.h
PCH_USE = -include $(PCH)
$(PCH).gch: calibrate/pch.h calibrate/adjust/eigen.h | $(DEPS)
	@mkdir -p $(@D)
	cp calibrate/pch.h $(PCH)
	$(CXX) $(CXXFLAGS) $(LIB_INC) $(CAL_INC) $(HOST_CFLAGS) -x c++-header $(PCH) -o $@

$(BUILD)/obj/calibrate/%.o: calibrate/%.cpp | $(DEPS) $(PCH).gch
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) $(LIB_INC) $(CAL_INC) $(HOST_CFLAGS) $(PCH_USE) -c $< -o $@

$(LIB_A): $(LIB_OBJS)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(LIB_SO): $(LIB_OBJS)
	@mkdir -p $(@D)
	$(CC) -shared $(LDFLAGS) -Wl,-soname,libzoomcal.so.0 -o $@ $^ -lm

ifneq ($(FW_A),)
$(FW_A): $(FW_OBJS)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^
endif

ifneq ($(CAL_A),)
$(CAL_A): $(CAL_OBJS)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^
endif

# Objects linked directly, not from the archive, so every subcommand registrar is kept.
$(BUILD)/bin/zoomcal: $(BUILD)/obj/calibrate/main.o $(CAL_OBJS) $(FW_A) $(LIB_A)
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -o $@ $^ $(CAL_BIN_LIBS) -lm

$(BUILD)/bin/%: $(BUILD)/obj/firmware_tools/tools/%.o $(FW_A) $(LIB_A)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ $(FW_LIBS) -lm

# ---------------------------------------------------------------- tests
$(BUILD)/obj/tests/%.o: tests/%.c | $(DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -D_DEFAULT_SOURCE $(LIB_INC) -Ilib/src $(FW_INC) -Itests $(CMOCKA_CFLAGS) $(FW_CFLAGS) -c $< -o $@

$(BUILD)/obj/tests/%.o: tests/%.cpp | $(DEPS) $(PCH).gch
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) $(LIB_INC) $(CAL_INC) -Itests $(CMOCKA_CFLAGS) $(HOST_CFLAGS) $(PCH_USE) -c $< -o $@

$(BUILD)/tests/lib/%: $(BUILD)/obj/tests/lib/%.o $(LIB_A)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ $(CMOCKA_LIBS) -lm

$(BUILD)/tests/firmware_tools/%: $(BUILD)/obj/tests/firmware_tools/%.o $(FW_A) $(LIB_A)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ $(CMOCKA_LIBS) $(FW_LIBS) -lm

$(BUILD)/tests/calibrate/%: $(BUILD)/obj/tests/calibrate/%.o $(CAL_A) $(FW_A) $(LIB_A)
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -o $@ $^ $(CMOCKA_LIBS) $(PEER_LIBS) $(HOST_LIBS) -lm

# Fuzz harnesses replayed over their corpus by a plain driver (gcc, so also under ASan+UBSan).
FUZZ_PART_LIBS = $(if $(filter fuzz_fw_%,$(1)),$(FW_A) $(LIB_A),$(if $(filter fuzz_calib_%,$(1)),$(CAL_A) $(FW_A) $(LIB_A),$(LIB_A)))
FUZZ_PART_LDLIBS = $(if $(filter fuzz_fw_%,$(1)),$(FW_LIBS),$(if $(filter fuzz_calib_%,$(1)),$(PEER_LIBS) $(HOST_LIBS),))

.SECONDARY:
.SECONDEXPANSION:
$(BUILD)/fuzz-replay/%: $(BUILD)/obj/tests/fuzz/%.o $(BUILD)/obj/tests/fuzz/replay_main.o $$(call FUZZ_PART_LIBS,$$*)
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -o $@ $^ $(call FUZZ_PART_LDLIBS,$*) -lm

$(BUILD)/obj/tests/fuzz/replay_main.o: tests/fuzz/replay_main.c | $(DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -D_DEFAULT_SOURCE -c $< -o $@

# `make test`: both variants (plain, and ASan+UBSan in build/san) built and run at the same time,
# every test program a make job of its own (`<binary>.ran`), so tests start as soon as they are
# built and the cores stay busy. Without -j on the command line, JOBS jobs (cores + 1); each
# test's output is printed as one block when it ends (scripts/run-test.sh), then a summary; -k: a
# failing check does not stop the others.
test: | $(DEPS_ALL)
	@j=$$(case " $(MAKEFLAGS) " in *" -j"*) ;; *) echo -j$(JOBS);; esac); \
	  $(MAKE) $$j --no-print-directory NODEPS=1 test-variants

test-variants:
	@$(MAKE) --no-print-directory -k -Otarget NODEPS=1 BUILD=build run-tests & plain=$$!; \
	  $(MAKE) --no-print-directory -k -Otarget NODEPS=1 BUILD=build/san SAN=1 run-tests & san=$$!; \
	  rc=0; wait $$plain || rc=1; wait $$san || rc=1; exit $$rc

# Leaks inside third-party libraries (lensfun's database) are not the project's: suppressed by
# name for every sanitized program the tests run (tests/lsan.supp).
export LSAN_OPTIONS ?= suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0
# AddressSanitizer keeps freed blocks poisoned in a quarantine (256 MB by default) so that a
# later use of them is caught; the tests run with 32 MB: a block is still caught while it is
# among the last 32 MB freed (a dangling pointer in a test is used well within that). Each
# sanitized program otherwise touched up to 256 MB of fresh memory, and on a virtual machine
# whose first touch of a page costs about 10 us that was a fifth to a third of the sanitized
# tests' time (test_detect 6.3 -> 4.8 s, its resident memory 896 -> 304 MB).
export ASAN_OPTIONS ?= quarantine_size_mb=32

TEST_RUNS := $(TEST_BINS:%=%.ran)
%.ran: % FORCE
	@ZC_SOURCE_DIR=$(CURDIR) ZC_SHARED_DIR=$(abspath $(CURDIR)/../shared) scripts/run-test.sh "$(BUILD)" $< $@

# The end-to-end checks first: each is one long job (a script running the tool tens of times),
# started as soon as the tool is linked rather than after every test program, so that the last
# minute is not one sanitized script running alone.
run-tests: $(TEST_EXTRA) $(TEST_RUNS)
	@scripts/test-summary.sh "$(BUILD)" $(TEST_BINS)

FORCE:

# ---------------------------------------------------------------- bench
$(BUILD)/bench/%: bench/%.cpp $(CAL_A) $(FW_A) $(LIB_A) | $(DEPS) $(PCH).gch
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) $(LIB_INC) $(CAL_INC) $(HOST_CFLAGS) $(GSL_CFLAGS) $(PCH_USE) -o $@ $< $(CAL_A) $(FW_A) $(LIB_A) $(PEER_LIBS) $(HOST_LIBS) $(GSL_LIBS) -lm

$(BUILD)/bench/%: bench/%.c $(FW_A) $(LIB_A) | $(DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -D_DEFAULT_SOURCE $(LIB_INC) $(FW_INC) -o $@ $< $(FW_A) $(LIB_A) $(FW_LIBS) -lm

bench: | $(DEPS_ALL)
	@$(MAKE) --no-print-directory NODEPS=1 bench-run
bench-run: $(BENCH_BINS) $(BENCH_EXTRA)
	@set -e; for b in $(BENCH_BINS); do echo "== $$b"; ZC_SOURCE_DIR=$(CURDIR) $$b; done

# ---------------------------------------------------------------- demo
$(BUILD)/demo/%: demo/%.c $(LIB_A) | $(DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -D_DEFAULT_SOURCE $(LIB_INC) -o $@ $< $(LIB_A) -lm

DEMO_DEPS += $(BUILD)/demo/model_demo
# Built with every core, as `make test` is (no -j given: JOBS jobs), then run.
demo: | $(DEPS)
	@j=$$(case " $(MAKEFLAGS) " in *" -j"*) ;; *) echo -j$(JOBS);; esac); \
	  $(MAKE) $$j --no-print-directory NODEPS=1 demo-build
	@BUILD=$(BUILD) scripts/demo.sh
demo-build: all $(DEMO_DEPS)

# ---------------------------------------------------------------- cross (Cortex-M4F)
CROSS_FLAGS := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -DZC_REAL_FLOAT \
	-std=c99 $(WARN) -Os -ffunction-sections -fdata-sections -fstack-usage -fcallgraph-info=su -ffreestanding
CROSS_DIR := $(BUILD)/cross
CROSS_LIB_OBJS := $(LIB_SRCS:lib/src/%.c=$(CROSS_DIR)/lib/%.o)
CROSS_FW_OBJS := $(FW_CORE_SRCS:firmware_tools/core/%.c=$(CROSS_DIR)/fw/%.o)

$(CROSS_DIR)/lib/%.o: lib/src/%.c $(LIB_HDRS) | $(DEPS)
	@mkdir -p $(@D)
	$(CROSS_CC) $(CROSS_FLAGS) $(LIB_INC) -Ilib/src -c $< -o $@

$(CROSS_DIR)/fw/%.o: firmware_tools/core/%.c $(LIB_HDRS) | $(DEPS)
	@mkdir -p $(@D)
	$(CROSS_CC) $(CROSS_FLAGS) $(LIB_INC) $(FW_INC) -c $< -o $@

$(CROSS_DIR)/libzoomcal.a: $(CROSS_LIB_OBJS)
	rm -f $@ && arm-none-eabi-ar rcs $@ $^

$(CROSS_DIR)/libzcfw.a: $(CROSS_FW_OBJS)
	rm -f $@ && arm-none-eabi-ar rcs $@ $^

cross: | $(DEPS_ALL)
	@$(MAKE) --no-print-directory NODEPS=1 cross-report
cross-report: $(CROSS_DIR)/libzoomcal.a $(if $(CROSS_FW_OBJS),$(CROSS_DIR)/libzcfw.a)
	@scripts/cross-report.sh $(CROSS_DIR)/libzoomcal.a lib $(CROSS_DIR)/lib 16384 512
	@if [ -f $(CROSS_DIR)/libzcfw.a ]; then scripts/cross-report.sh $(CROSS_DIR)/libzcfw.a firmware_tools/core $(CROSS_DIR)/fw 16384 1024; fi

# ---------------------------------------------------------------- fuzz (clang libFuzzer)
FUZZ_DIR := $(BUILD)/fuzz
FUZZ_CFLAGS := -g -O1 -fsanitize=fuzzer,address,undefined $(LIB_INC) -Ilib/src $(FW_INC) $(CAL_INC)

$(FUZZ_DIR)/%: tests/fuzz/%.c $(LIB_SRCS) $(FW_CORE_SRCS) | $(DEPS)
	@mkdir -p $(@D)
	clang -std=c99 $(FUZZ_CFLAGS) -o $@ $< $(LIB_SRCS) $(if $(filter fuzz_fw_%,$*),$(FW_CORE_SRCS)) -lm

fuzz: | $(DEPS_ALL)
	@$(MAKE) --no-print-directory NODEPS=1 fuzz-run
fuzz-run: $(FUZZ_NAMES:%=$(FUZZ_DIR)/%)
	@set -e; for n in $(FUZZ_NAMES); do \
	  mkdir -p $(FUZZ_DIR)/corpus-$$n tests/fuzz/corpus/$$n; \
	  echo "== fuzzing $$n for $(FUZZ_TIME) s"; \
	  $(FUZZ_DIR)/$$n -max_total_time=$(FUZZ_TIME) -timeout=5 $(FUZZ_DIR)/corpus-$$n tests/fuzz/corpus/$$n; \
	done

# ---------------------------------------------------------------- install
install: all
	install -d $(DESTDIR)$(PREFIX)/include/zoomcal $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/bin
	install -m 644 $(LIB_HDRS) $(DESTDIR)$(PREFIX)/include/zoomcal/
	install -m 644 $(LIB_A) $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(LIB_SO) $(DESTDIR)$(PREFIX)/lib/libzoomcal.so.0
	ln -sf libzoomcal.so.0 $(DESTDIR)$(PREFIX)/lib/libzoomcal.so
	$(if $(strip $(CAL_BIN) $(FW_TOOLS)),install -m 755 $(CAL_BIN) $(FW_TOOLS) $(DESTDIR)$(PREFIX)/bin/)
	sed -e 's|@PREFIX@|$(PREFIX)|g' lib/zoomcal.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/zoomcal.pc

clean:
	rm -rf build

-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)
