# illum — build, test, run.
#
#   make            build/illum, build/libillum.a (the renderer) and
#                   build/libillum-tools.a (the tools of the CLI)
#   make run        install missing Debian packages, build, render the board
#   make test       the same set-up, then every test: plain (with the check
#                   for estimate instructions), under ASan+UBSan, under
#                   ThreadSanitizer, the clang build (warnings as errors, the
#                   golden images and the kernels), NEON and the aarch64 core
#                   under qemu-user, the core on a bare-metal Cortex-M4F and
#                   with the Helium kernel on a Cortex-M55 (qemu-system-arm)
#   make deps       install missing Debian packages (apt-get; root or sudo)
#   make install    PREFIX=/usr/local DESTDIR=
#
# Build folders: BUILD (default build/). Objects of a sanitizer build go to
# build/asan, of the clang build to build/clang.

CC       ?= cc
CXX      ?= c++
BUILD    ?= build
PREFIX   ?= /usr/local
DESTDIR  ?=
OPT      ?= -O2
SANITIZE ?=

# Debian packages the full build and its tests need.
DEB_PACKAGES = build-essential pkg-config libopenexr-dev libcglm-dev libcmocka-dev \
               libpng-dev clang libtinygltf-dev nlohmann-json3-dev libsdl2-dev libdeflate-dev \
               libstb-dev

WARN     = -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes -Wmissing-prototypes
CPPFLAGS = -Iinclude -Isrc $(shell pkg-config --cflags cglm)
# -fno-math-errno: no libm call for sqrt and lrint (illum never reads errno).
# -ffp-contract=off: a*b + c rounds twice unless the code says fma (clang
# and gcc for non-ISO modes would fuse it where the target has FMA), so an
# image is the same on every compiler and CPU (SHADING.md §8).
FPFLAGS  = -fno-math-errno -ffp-contract=off
CFLAGS   = -std=c11 $(OPT) -g $(WARN) -D_POSIX_C_SOURCE=200809L $(FPFLAGS)
CXXFLAGS = -std=c++17 $(OPT) -g -Wall -Wextra -Wpedantic $(FPFLAGS)
ifneq ($(SANITIZE),)
SANFLAGS = -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
endif

# The file formats of the full library (not of the embedded core); libdeflate
# deflates the chunks of EXR's ZIP and ZIPS (exr.c).
EXR_CFLAGS = $(shell pkg-config --cflags OpenEXR)
EXR_LIBS   = -L$(shell pkg-config --variable=libdir OpenEXR) \
             -lOpenEXRCore$(shell pkg-config --variable=libsuffix OpenEXR)
PNG_CFLAGS = $(shell pkg-config --cflags libpng)
PNG_LIBS   = $(shell pkg-config --libs libpng)
# stb_image (libstb-dev) decodes glTF's PNG and JPEG textures (scene_gltf.cpp).
LIBS       = $(EXR_LIBS) $(PNG_LIBS) -ldeflate -lstb -lm -lpthread
# SDL2, for the window of `illum view` (src/cli/cli_view.c) alone: the
# program links it, the libraries and the core never do. -isystem: its
# headers are not held to our warnings.
SDL_CFLAGS = $(patsubst -I%,-isystem %,$(shell pkg-config --cflags sdl2))
SDL_LIBS   = $(shell pkg-config --libs sdl2)

ARCH := $(shell $(CC) -dumpmachine | cut -d- -f1)

# What is in which library is said by the folders:
#   src/*.c, src/*.cpp  the renderer: libillum.a (SIMD kernels of another
#                       architecture left out); the embedded core is the same
#                       files less the file formats (CORE_FORMATS below)
#   src/tools/          the tools of the CLI (image error, contact sheet, the
#                       analytic spheres): libillum-tools.a, on top of
#                       libillum.a, linked by the program and the tests of the
#                       tools
#   src/cli/            the program: main.c calls the commands (cli_*.c),
#                       which share cli.c
CLI_C    = $(wildcard src/cli/*.c)
CLI_OBJS = $(CLI_C:src/%.c=$(BUILD)/%.o)
TOOLS_C  = $(wildcard src/tools/*.c)
TOOLS_OBJS = $(TOOLS_C:src/%.c=$(BUILD)/%.o)
TOOLS_LIB  = $(BUILD)/libillum-tools.a
ALL_C    = $(wildcard src/*.c)
# The SIMD files, one per kernel (light_, xform_) and ISA.
SSE2_C   = $(wildcard src/*_sse2.c)
AVX2_C   = $(wildcard src/*_avx2.c)
AVX512_C = $(wildcard src/*_avx512.c)
NEON_C   = $(wildcard src/*_neon.c)
# Helium (M-profile MVE): only in the Cortex-M55 core (test-helium).
MVE_C    = $(wildcard src/*_mve.c)
ifeq ($(ARCH),aarch64)
LIB_C    = $(filter-out $(SSE2_C) $(AVX2_C) $(AVX512_C) $(MVE_C),$(ALL_C))
else
LIB_C    = $(filter-out $(NEON_C) $(MVE_C),$(ALL_C))
endif
LIB_CXX  = $(wildcard src/*.cpp)
LIB_OBJS = $(LIB_C:src/%.c=$(BUILD)/%.o) $(LIB_CXX:src/%.cpp=$(BUILD)/%.o)
TESTS    = $(patsubst tests/%.c,$(BUILD)/tests/%,$(wildcard tests/test_*.c))
TEST_SUPPORT = $(filter-out tests/test_%.c,$(wildcard tests/*.c))
# The tests of the tools (they link libillum-tools.a too).
TOOLS_TESTS = $(BUILD)/tests/test_analytic $(BUILD)/tests/test_compare $(BUILD)/tests/test_modes \
              $(BUILD)/tests/test_api
SRC_H    = $(wildcard src/*.h include/illum/*.h)

# Per-file ISA flags: each SIMD kernel is built for its own ISA and guarded
# in the file; everything else stays at the baseline.
$(SSE2_C:src/%.c=$(BUILD)/%.o):   ISAFLAGS = -msse2
$(AVX2_C:src/%.c=$(BUILD)/%.o):   ISAFLAGS = -mavx2 -mfma
$(AVX512_C:src/%.c=$(BUILD)/%.o): ISAFLAGS = -mavx512f -mavx2 -mfma
# shade_avx2.c and shade_avx512.c are shade.c built again.
$(BUILD)/shade_avx2.o $(BUILD)/shade_avx512.o: src/shade.c
$(BUILD)/exr.o:          EXTRA_CFLAGS = $(EXR_CFLAGS)
$(BUILD)/exr_read.o:     EXTRA_CFLAGS = $(EXR_CFLAGS)
$(BUILD)/png.o:          EXTRA_CFLAGS = $(PNG_CFLAGS)
$(BUILD)/cli/cli_view.o: EXTRA_CFLAGS = $(SDL_CFLAGS)

.PHONY: all lib run test check test-asan test-clang deps install clean
all: $(BUILD)/illum $(BUILD)/libillum.a

lib: $(BUILD)/libillum.a

$(BUILD)/libillum.a: $(LIB_OBJS)
	@rm -f $@
	ar rcs $@ $^

$(TOOLS_LIB): $(TOOLS_OBJS)
	@rm -f $@
	ar rcs $@ $^

$(BUILD)/illum: $(CLI_OBJS) $(TOOLS_LIB) $(BUILD)/libillum.a
	$(CXX) $(SANFLAGS) -o $@ $^ $(LIBS) $(SDL_LIBS)

$(BUILD)/%.o: src/%.c $(SRC_H) | $(BUILD)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(ISAFLAGS) $(EXTRA_CFLAGS) $(SANFLAGS) -c -o $@ $<

$(BUILD)/tools/%.o: src/tools/%.c $(SRC_H) $(wildcard src/tools/*.h)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(SANFLAGS) -c -o $@ $<

$(BUILD)/cli/%.o: src/cli/%.c $(SRC_H) $(wildcard src/cli/*.h src/tools/*.h)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(EXTRA_CFLAGS) $(SANFLAGS) -c -o $@ $<

$(BUILD)/%.o: src/%.cpp $(SRC_H) | $(BUILD)
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) $(SANFLAGS) -c -o $@ $<

$(TOOLS_TESTS): $(TOOLS_LIB) $(wildcard src/tools/*.h)
$(TOOLS_TESTS): private TEST_LIBS = $(TOOLS_LIB)
$(BUILD)/tests/%: tests/%.c $(TEST_SUPPORT) $(wildcard tests/*.h) $(BUILD)/libillum.a | $(BUILD)/tests
	$(CC) $(CPPFLAGS) $(CFLAGS) $(EXR_CFLAGS) $(SANFLAGS) $(shell pkg-config --cflags cmocka) \
	    -o $@ $< $(TEST_SUPPORT) $(TEST_LIBS) $(BUILD)/libillum.a $(shell pkg-config --libs cmocka) $(LIBS) -lstdc++

$(BUILD) $(BUILD)/tests:
	mkdir -p $@

# ---- Set-up ---------------------------------------------------------------

# $(call install_missing,PACKAGES[,ARCH]): apt-get installs those of
# PACKAGES that dpkg lacks (as root, or through sudo), after adding ARCH
# (arm64) as a foreign architecture when it is given.
define install_missing
	@missing=""; for p in $(1); do \
	    dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q '^install ok installed' \
	        || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	    echo "installing Debian packages:$$missing"; \
	    if [ "$$(id -u)" = 0 ]; then sudo=; else sudo=sudo; fi; \
	    $(if $(2),{ dpkg --print-foreign-architectures | grep -qx $(2) || $$sudo dpkg --add-architecture $(2); } &&) \
	    $$sudo apt-get update -qq && \
	    DEBIAN_FRONTEND=noninteractive $$sudo apt-get install -y -qq $$missing; \
	fi
endef

deps:
	$(call install_missing,$(DEB_PACKAGES))

# ---- Run ------------------------------------------------------------------

OUT ?= out
run: deps
	@$(MAKE) --no-print-directory all
	@mkdir -p $(OUT)
	@for m in flat gouraud phong; do \
	    $(BUILD)/illum render spheres-64 --mode $$m --out $(OUT)/board-$$m.exr \
	        --png $(OUT)/board-$$m.png -v || exit 1; \
	done

# ---- Tests ----------------------------------------------------------------

test: deps
	@$(MAKE) --no-print-directory check
	@$(MAKE) --no-print-directory test-asan
	@$(MAKE) --no-print-directory test-tsan
	@$(MAKE) --no-print-directory test-clang
	@$(MAKE) --no-print-directory test-neon
	@$(MAKE) --no-print-directory test-core-aarch64
	@$(MAKE) --no-print-directory test-cortexm
	@$(MAKE) --no-print-directory core-size
	@$(MAKE) --no-print-directory test-helium

# The small build (ILLUM_SMALL) in the full library, its objects ahead of
# libillum.a's: the scalar kernel (one run-time body, light_kernel.h), the
# resolvers and the scalar walk (one pixel at a time, no vectors: shade.c,
# raster_kernel.h), setup (one copy of record and of the cull: setup.c,
# setup_kernel.h). test_light compares the kernel bit for bit with SSE2
# (the same unfused family) and against the reference, test_golden the
# scalar frames with golden.txt — the same bits as the fast build's. Part
# of test-cortexm (the core that ships it).
SMALL_TESTS = $(BUILD)/small/test_light $(BUILD)/small/test_golden $(BUILD)/small/test_raster
SMALL_OBJS  = $(patsubst %,$(BUILD)/small/%.o,light_scalar shade raster setup setup_scalar)
$(SMALL_OBJS): $(BUILD)/small/%.o: src/%.c $(SRC_H)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -DILLUM_SMALL $(SANFLAGS) -c -o $@ $<
$(BUILD)/small/test_%: tests/test_%.c $(SMALL_OBJS) $(TEST_SUPPORT) $(BUILD)/libillum.a
	$(CC) $(CPPFLAGS) $(CFLAGS) $(EXR_CFLAGS) $(SANFLAGS) $(shell pkg-config --cflags cmocka) \
	    -o $@ $< $(TEST_SUPPORT) $(SMALL_OBJS) $(BUILD)/libillum.a \
	    $(shell pkg-config --libs cmocka) $(LIBS) -lstdc++
.PHONY: test-small
test-small: $(SMALL_TESTS)
	@for t in $(SMALL_TESTS); do \
	    nm $$t | grep -q ' lk_run$$' || { echo "$$t: not the ILLUM_SMALL kernel"; exit 1; }; \
	    echo "== $$t (ILLUM_SMALL scalar kernel)"; $$t || exit 1; done

# $(call no_estimates,OBJDUMP,FILE): fails when FILE (an object, archive or
# program) holds an estimate instruction, whose bits the architecture leaves
# to the implementation (SHADING.md §8, Determinism): x86 rcp/rsqrt in
# their SSE, VEX and AVX-512 (14, 28) forms, AArch64 frecpe/frsqrte and
# their Newton steps.
ESTIMATE_INSNS = v?(rcp|rsqrt)(ps|ss|14ps|14ss|14pd|14sd|28ps|28ss)|frecpe|frsqrte|frecps|frsqrts
define no_estimates
	@found=$$($(1) -d --no-show-raw-insn $(2) | grep -E '^\s*[0-9a-f]+:\s+($(ESTIMATE_INSNS))\s'); \
	if [ -n "$$found" ]; then \
	    echo "$(2): estimate instructions (their results differ between CPUs):"; \
	    echo "$$found" | head -20; exit 1; \
	fi; echo "$(2): no estimate instruction"
endef

.PHONY: check-estimates
check-estimates: $(BUILD)/libillum.a
	$(call no_estimates,objdump,$<)

# SDL2 is the program's (illum view): neither library references it.
.PHONY: check-no-sdl
check-no-sdl: $(BUILD)/libillum.a $(TOOLS_LIB)
	@if nm -u $^ | grep -q 'SDL_'; then echo "$^: reference SDL"; exit 1; fi; echo "$^: no SDL"

# Every test binary in BUILD, run in turn; stops at the first failure.
check: $(TESTS) $(BUILD)/illum check-estimates check-no-sdl
	@for t in $(TESTS); do \
	    echo "== $$t"; ILLUM=$(BUILD)/illum $$t || exit 1; \
	done

test-asan:
	@$(MAKE) --no-print-directory BUILD=build/asan SANITIZE=1 OPT=-O1 check

# ThreadSanitizer over the tests that run the workers (TSan and ASan cannot
# share a build): render, determinism (through the CLI), memory, stress
# at small counts, and the streamed writers, in build/tsan. halt_on_error:
# the first race fails.
.PHONY: test-tsan
TSAN_TESTS = test_render test_determinism test_memory test_stress test_stream
test-tsan:
	@$(MAKE) --no-print-directory BUILD=build/tsan OPT=-O1 \
	    SANFLAGS="-fsanitize=thread -fno-omit-frame-pointer" \
	    build/tsan/illum $(TSAN_TESTS:%=build/tsan/tests/%)
	@for t in $(TSAN_TESTS); do \
	    echo "== build/tsan/tests/$$t (TSan)"; \
	    TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" ILLUM=build/tsan/illum \
	    ILLUM_STRESS_TRANSFORMS=40 ILLUM_STRESS_SCALE=0.25 build/tsan/tests/$$t || exit 1; \
	done

# test_faults fails the k-th allocation of a glTF load too: a scene has no
# allocator hooks, so the library's malloc and operator new calls are
# wrapped at link time (the wrappers are in the test).
FAULTS_WRAP = malloc calloc realloc free _Znwm _Znam _ZdlPv _ZdaPv _ZdlPvm _ZdaPvm
$(BUILD)/tests/test_faults: private LIBS += $(FAULTS_WRAP:%=-Wl,--wrap=%)

# test_exr reads the files back with OpenEXR's C++ library too (libopenexr-dev).
$(BUILD)/tests/test_exr: private LIBS += $(shell pkg-config --libs OpenEXR)

# Warnings as errors with clang (gcc's are checked by the plain build), and
# the tests whose results must not depend on the compiler: the golden
# images (the hashes gcc's build wrote) and the kernels against the
# reference.
CLANG_TESTS = test_golden test_light
test-clang:
	@$(MAKE) --no-print-directory BUILD=build/clang CC=clang CXX=clang++ \
	    WARN="$(WARN) -Werror" all $(CLANG_TESTS:%=build/clang/tests/%)
	@for t in $(CLANG_TESTS); do echo "== build/clang/tests/$$t"; \
	    ILLUM_TEST_QUICK=1 build/clang/tests/$$t || exit 1; done

# ---- Install --------------------------------------------------------------

install: all
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/lib/pkgconfig \
	    $(DESTDIR)$(PREFIX)/include/illum
	install -m 755 $(BUILD)/illum $(DESTDIR)$(PREFIX)/bin/illum
	install -m 644 $(BUILD)/libillum.a $(DESTDIR)$(PREFIX)/lib/libillum.a
	install -m 644 include/illum/illum.h $(DESTDIR)$(PREFIX)/include/illum/illum.h
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|$(shell sed -n 's/.*ILLUM_VERSION_STRING "\(.*\)"/\1/p' include/illum/illum.h)|' \
	    src/illum.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/illum.pc

clean:
	rm -rf build out

# ---- Lighting kernel: benchmark and the NEON build (issue 4) --------------

# ns per shaded pixel for every ISA × accuracy class × 1, 3, 8 lights, one
# thread; the table on stdout, the rows in build/bench/kernel.json. Built
# from the light_* objects alone, so it runs while other stages are broken.
KERNEL_C          = src/light.c src/light_dispatch.c src/light_scalar.c src/light_ref.c src/detmath.c \
                    src/names.c
KERNEL_BENCH_OBJS = $(filter $(KERNEL_C:src/%.c=$(BUILD)/%.o) $(BUILD)/light_sse2.o \
                      $(BUILD)/light_avx2.o $(BUILD)/light_avx512.o $(BUILD)/light_neon.o, \
                      $(LIB_OBJS)) $(BUILD)/common.o
$(BUILD)/bench/kernel: bench/kernel.c $(KERNEL_BENCH_OBJS) $(wildcard src/*.h include/illum/*.h)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(SANFLAGS) -o $@ $< $(KERNEL_BENCH_OBJS) -lm

.PHONY: bench-kernel bench-fma test-neon
bench-kernel: $(BUILD)/bench/kernel
	$(BUILD)/bench/kernel --json $(BUILD)/bench/kernel.json --md $(BUILD)/bench/kernel.md

# The cost of an FMA-free kernel body (issue 19): bench/kernel with the AVX2
# and AVX-512 kernels once more, built with -DLIGHT_UNFUSED (vf_fmadd as a
# multiply and an add), run interleaved with the others; a Markdown table
# of the pair ratios at the end.
$(BUILD)/bench/light_%_unfused.o: src/light_%.c $(wildcard src/*.h include/illum/*.h)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(ISAFLAGS) -DLIGHT_UNFUSED -c -o $@ $<
$(BUILD)/bench/light_avx2_unfused.o:   ISAFLAGS = -mavx2 -mfma
$(BUILD)/bench/light_avx512_unfused.o: ISAFLAGS = -mavx512f -mavx2 -mfma
KERNEL_UNFUSED_OBJS = $(BUILD)/bench/light_avx2_unfused.o $(BUILD)/bench/light_avx512_unfused.o
$(BUILD)/bench/kernel-fma: bench/kernel.c $(KERNEL_BENCH_OBJS) $(KERNEL_UNFUSED_OBJS)
	$(CC) $(CPPFLAGS) $(CFLAGS) -DBENCH_UNFUSED -o $@ $< $(KERNEL_BENCH_OBJS) $(KERNEL_UNFUSED_OBJS) -lm
bench-fma: $(BUILD)/bench/kernel-fma
	$(BUILD)/bench/kernel-fma --json $(BUILD)/bench/kernel-fma.json --md $(BUILD)/bench/kernel-fma.md

# ns a vertex of the vertex transform (xform_kernel.h) for every ISA this CPU
# runs, one thread, on the meshes of spheres-256 as a frame transforms them
# (issue 14): the table on stdout, the rows in build/bench/xform.json.
$(BUILD)/bench/xform: bench/xform.c $(BUILD)/libillum.a
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(SANFLAGS) -o $@ $< $(BUILD)/libillum.a $(LIBS) -lstdc++

.PHONY: bench-xform
bench-xform: $(BUILD)/bench/xform
	$(BUILD)/bench/xform --json $(BUILD)/bench/xform.json

# The NEON kernel and test_light cross-built for aarch64 (only the light_*
# sources and common.c) and run under qemu-aarch64; installs the cross
# compiler, qemu-user and arm64 cmocka when missing. On an aarch64 host the
# NEON kernel is part of the library and `make check` tests it natively.
NEON_CC       ?= aarch64-linux-gnu-gcc
NEON_PACKAGES  = gcc-aarch64-linux-gnu qemu-user libcmocka-dev:arm64
NEON_SRC       = $(KERNEL_C) src/light_neon.c src/common.c
test-neon:
ifeq ($(ARCH),aarch64)
	@echo "test-neon: native aarch64, covered by make check"
else
	$(call install_missing,$(NEON_PACKAGES),arm64)
	@mkdir -p $(BUILD)/neon
	$(NEON_CC) -std=c11 $(OPT) -g $(WARN) -D_POSIX_C_SOURCE=200809L $(FPFLAGS) -Iinclude -Isrc \
	    -o $(BUILD)/neon/test_light tests/test_light.c $(NEON_SRC) \
	    -L/usr/lib/aarch64-linux-gnu -lcmocka -lm
	$(call no_estimates,aarch64-linux-gnu-objdump,$(BUILD)/neon/test_light)
	qemu-aarch64 -L /usr/aarch64-linux-gnu $(BUILD)/neon/test_light
endif

# ---- Kernel accuracy table (issue 12) ---------------------------------------
#
#   make accuracy   the README's table of kernel error per ISA × class:
#                   bench/accuracy (tests/test_light.c's inputs, reference and
#                   §8 bounds) natively, plus the NEON row cross-built and run
#                   under qemu-aarch64 (installed when missing, as for
#                   test-neon) → $(BUILD)/accuracy.md and stdout
ACCURACY_MD = $(BUILD)/accuracy.md
$(BUILD)/bench/accuracy: bench/accuracy.c tests/test_light.c $(KERNEL_BENCH_OBJS) \
                         $(wildcard src/*.h include/illum/*.h)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(SANFLAGS) $(shell pkg-config --cflags cmocka) -o $@ $< \
	    $(KERNEL_BENCH_OBJS) $(shell pkg-config --libs cmocka) -lm

.PHONY: accuracy
# A value beyond its bound shows in bold and fails the target, after the
# table is written.
accuracy: $(BUILD)/bench/accuracy
ifneq ($(ARCH),aarch64)
	$(call install_missing,$(NEON_PACKAGES),arm64)
	@mkdir -p $(BUILD)/neon
	$(NEON_CC) -std=c11 $(OPT) -g $(WARN) -D_POSIX_C_SOURCE=200809L $(FPFLAGS) -Iinclude -Isrc \
	    -o $(BUILD)/neon/accuracy bench/accuracy.c $(NEON_SRC) \
	    -L/usr/lib/aarch64-linux-gnu -lcmocka -lm
endif
	@st=0; $(BUILD)/bench/accuracy > $(ACCURACY_MD).tmp || st=$$?; \
	$(if $(filter aarch64,$(ARCH)),,qemu-aarch64 -L /usr/aarch64-linux-gnu $(BUILD)/neon/accuracy \
	    --isa neon --no-header --qemu >> $(ACCURACY_MD).tmp || st=$$?;) \
	mv $(ACCURACY_MD).tmp $(ACCURACY_MD); echo "== $(ACCURACY_MD)"; cat $(ACCURACY_MD); exit $$st

# The image error of each class on the built-in board (spheres-64, 960 × 540,
# float EXR) against the reference path: bench/accuracy_board.py →
# $(BUILD)/accuracy-board.md and stdout.
.PHONY: accuracy-board
accuracy-board: all
	python3 bench/accuracy_board.py --illum $(BUILD)/illum --out $(BUILD)

# ---- Run time against error (issue 6) ---------------------------------------
#
#   make bench-error   spheres-S × modes × precision classes (× ISA for Phong):
#                      ms per frame and image error → build/bench/error.csv,
#                      build/bench/error.png (not part of make test; ~10 min)
#   make check-peer    the Phong image of spheres-64 against the llvmpipe
#                      peer's (glpeer) → build/peer-check/ (JSON, heatmap)
#   make modes-board   the contact sheet of the built-in board → out/modes/

$(BUILD)/exr_read.o: EXTRA_CFLAGS = $(EXR_CFLAGS)

ERROR_PIP           = matplotlib
ERROR_PEER_SRC      ?= ../shared/peers
ERROR_PEER_PACKAGES = g++ make pkg-config libegl-dev libgl-dev libopengl-dev libegl-mesa0 \
                      libgl1-mesa-dri libtinygltf-dev libstb-dev libopenexr-dev
BENCH_ERROR_ARGS    ?=

.PHONY: bench-error check-peer modes-board
bench-error: all
	@python3 -c "import matplotlib" 2>/dev/null || python3 -m pip install -q $(ERROR_PIP)
	python3 bench/error.py --illum $(BUILD)/illum --out $(BUILD)/bench $(BENCH_ERROR_ARGS)

check-peer: all
	@$(MAKE) --no-print-directory deps DEB_PACKAGES="$(ERROR_PEER_PACKAGES)"
	$(MAKE) --no-print-directory -C $(ERROR_PEER_SRC)/gl O=$(abspath $(BUILD)/peer)
	sh bench/check_peer.sh $(BUILD)/illum $(BUILD)/peer/glpeer $(BUILD)/peer-check

modes-board: all
	$(BUILD)/illum modes spheres-64 --out $(OUT)/modes

# ---- Benchmarks -------------------------------------------------------------

.PHONY: bench bench-quick bench-fit bench-peer bench-scaling print-cflags
# The throughput report of BENCH.md: build/bench/throughput.{jsonl,md}.
bench: all
	python3 bench/throughput.py report

bench-quick: all
	python3 bench/throughput.py report --quick

# ms = a · triangles + b · covered pixels + c over the rows of the last
# make bench (FIT_SOURCE=peer: of make bench-peer): build/bench/fit.md.
FIT_SOURCE ?= report
bench-fit:
	python3 bench/throughput.py fit --source $(FIT_SOURCE)

# One thread and two in turn (A B, 3 pairs a row): build/bench/scaling.{jsonl,md}.
bench-scaling: all
	python3 bench/throughput.py scaling

# illum and the llvmpipe peer in turn (A B, 3 pairs a row): build/bench/peer.{jsonl,md}.
PEER_PACKAGES = libegl-dev libgl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri libstb-dev util-linux
bench-peer: all
	@$(MAKE) --no-print-directory deps DEB_PACKAGES="$(PEER_PACKAGES)"
	python3 bench/throughput.py peer

print-cflags:
	@echo "$(CC) $(CFLAGS) $(OPT)"

# The output stage on the board (issue 15 part 4, issue 18 part 2): size and
# time of each EXR compression, of the PNG settings, and the streamed output
# against the frame; Markdown tables on stdout.
.PHONY: bench-output
$(BUILD)/bench/output: bench/output.c $(BUILD)/libillum.a
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(PNG_CFLAGS) -o $@ $< $(BUILD)/libillum.a $(LIBS) -lstdc++
bench-output: $(BUILD)/bench/output
	$(BUILD)/bench/output --out $(BUILD)/bench

# ---- Robustness (issue 7): stress, fuzzing, memcheck ------------------------
#
#   make stress      test_stress with large counts (10,000 random transforms of
#                    a closed mesh, 20 × every other family) plus the
#                    16384 × 16384 frame and the 50-million-triangle mesh, with
#                    peak memory; not part of make test (which runs the same
#                    binary with bounded counts)
#   make fuzz        the libFuzzer targets tests/fuzz/fuzz_{gltf,render}.c
#                    (clang, ASan + UBSan), each FUZZ_TIME seconds with seed
#                    FUZZ_SEED, corpus seeded from scenes/ and the small files
#                    of ../shared/scenes/ext; crashes in build/fuzz/artifacts/
#   make memcheck    one render under valgrind memcheck (errors and definite
#                    or indirect leaks fail)

STRESS_TRANSFORMS ?= 10000
STRESS_SCALE      ?= 20
FUZZ_TIME         ?= 60
FUZZ_SEED         ?= 1
FUZZ_BUILD        ?= build/fuzz
FUZZ_TARGETS       = gltf render
FUZZ_PACKAGES      = clang libclang-rt-14-dev
FUZZ_SEED_FILES    = $(wildcard scenes/*.gltf scenes/*.glb ../shared/scenes/ext/*/*.gltf \
                       ../shared/scenes/ext/*/*.glb)
FUZZ_SAN           = -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer \
                     -fno-sanitize-recover=all

.PHONY: stress fuzz fuzz-build memcheck
stress: $(BUILD)/tests/test_stress
	ILLUM_STRESS_TRANSFORMS=$(STRESS_TRANSFORMS) ILLUM_STRESS_SCALE=$(STRESS_SCALE) \
	    ILLUM_STRESS_BIG=1 $(BUILD)/tests/test_stress

# The regression test includes both targets.
$(BUILD)/tests/test_fuzz_regress: tests/fuzz/fuzz_gltf.c tests/fuzz/fuzz_render.c tests/fuzz/fuzz_check.h

fuzz-build:
	@$(MAKE) --no-print-directory deps DEB_PACKAGES="$(FUZZ_PACKAGES)"
	@$(MAKE) --no-print-directory BUILD=$(FUZZ_BUILD) CC=clang CXX=clang++ SANITIZE=1 \
	    OPT="-O1 -fsanitize=fuzzer-no-link" lib
	@for t in $(FUZZ_TARGETS); do \
	    clang $(CPPFLAGS) -std=c11 -O1 -g $(WARN) -D_POSIX_C_SOURCE=200809L $(FUZZ_SAN) \
	        -c -o $(FUZZ_BUILD)/fuzz_$$t.o tests/fuzz/fuzz_$$t.c || exit 1; \
	    clang++ $(FUZZ_SAN) -o $(FUZZ_BUILD)/fuzz_$$t $(FUZZ_BUILD)/fuzz_$$t.o \
	        $(FUZZ_BUILD)/libillum.a $(LIBS) || exit 1; \
	done

fuzz: fuzz-build
	@mkdir -p $(FUZZ_BUILD)/artifacts
	@for t in $(FUZZ_TARGETS); do \
	    rm -rf $(FUZZ_BUILD)/seeds-$$t; mkdir -p $(FUZZ_BUILD)/seeds-$$t $(FUZZ_BUILD)/corpus-$$t; \
	    for f in tests/fuzz/regress/$$t-*; do [ -f "$$f" ] && cp "$$f" $(FUZZ_BUILD)/seeds-$$t/; done; \
	    if [ $$t = gltf ]; then \
	        for f in $(FUZZ_SEED_FILES); do \
	            [ $$(wc -c < "$$f") -le 65536 ] && cp "$$f" $(FUZZ_BUILD)/seeds-$$t/; \
	        done; \
	        dict=-dict=tests/fuzz/gltf.dict; max=65536; \
	    else dict=; max=4096; fi; \
	    echo "== fuzz_$$t: $(FUZZ_TIME) s, seed $(FUZZ_SEED), $$(ls $(FUZZ_BUILD)/seeds-$$t | wc -l) seeds"; \
	    ILLUM_FTZ=1 $(FUZZ_BUILD)/fuzz_$$t -seed=$(FUZZ_SEED) -max_total_time=$(FUZZ_TIME) \
	        -timeout=30 -rss_limit_mb=6144 -max_len=$$max $$dict -print_final_stats=1 \
	        -artifact_prefix=$(FUZZ_BUILD)/artifacts/$$t- \
	        $(FUZZ_BUILD)/corpus-$$t $(FUZZ_BUILD)/seeds-$$t 2>$(FUZZ_BUILD)/fuzz_$$t.log; \
	    st=$$?; grep -E '^(stat::|#[0-9]+ +DONE)|ERROR|SUMMARY' $(FUZZ_BUILD)/fuzz_$$t.log; \
	    if [ $$st != 0 ]; then tail -40 $(FUZZ_BUILD)/fuzz_$$t.log; exit $$st; fi; \
	done

memcheck: all
	@$(MAKE) --no-print-directory deps DEB_PACKAGES="valgrind"
	@mkdir -p $(BUILD)/memcheck
	valgrind --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect \
	    --show-leak-kinds=definite,indirect $(BUILD)/illum render spheres-12 --size 96x64 \
	    --threads 2 --mode phong --depth --out $(BUILD)/memcheck/spheres.exr \
	    --png $(BUILD)/memcheck/spheres.png
	valgrind --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect \
	    --show-leak-kinds=definite,indirect $(BUILD)/illum render scenes/lights.gltf --size 64x48 \
	    --threads 1 --mode gouraud --out $(BUILD)/memcheck/lights.exr

# ---- Embedded core (issue 8) ------------------------------------------------
#
#   make core               build/core/libillum-core.a (worker threads) and
#                           build/core-nothreads/libillum-core.a (ILLUM_THREADS=0:
#                           the calling thread only, no pthreads), libc + libm
#   make core-check         both, natively: the symbol checks, then test_fb_format,
#                           test_core and the README example linked against the
#                           core alone
#   make test-core-aarch64  the same for aarch64 (the core with the NEON kernel,
#                           cross-built with gcc-aarch64-linux-gnu), run under
#                           qemu-aarch64; after core-check. Part of make test
#   make core-size          text + data of libillum-core.a at -Os, x86-64 and aarch64;
#                           the x86-64 scalar-only and the Cortex-M4F cores as
#                           tests/cortexm/size.c links them, by object and
#                           function; fails when the Cortex-M4F's is over 40 KiB
#
# Variants are built by a recursive make of core-lib with CORE_BUILD (folder),
# CORE_CC / CORE_TOOLS (compiler, binutils prefix), CORE_THREADS, CORE_OPT and
# CORE_SMALL (1: -DILLUM_SMALL, the small build of issue 16 — one run-time
# variant of each kernel body instead of its specialisations, the same bits).

# The core is the renderer, src/*.c (the CLI is in src/cli/, its tools in
# src/tools/), less the file formats: whoever adds a module that needs a
# library beyond libc and libm (OpenEXR, libpng, tinygltf, the C++ runtime)
# adds it here; the symbol check below fails the build when one slips in.
#   exr.c exr_read.c (OpenEXR), png.c (libpng), scene_gltf*.c (the glTF
#   writer writes files; scene_gltf.cpp is C++ and never in the wildcard)
CORE_FORMATS = src/exr.c src/exr_read.c src/png.c $(wildcard src/scene_gltf*.c)

CORE_CC      ?= $(CC)
CORE_TOOLS   ?=
# (gcc-ar for LTO objects, whose symbols plain ar's index leaves out)
CORE_AR      ?= $(CORE_TOOLS)ar
CORE_BUILD   ?= build/core
CORE_THREADS ?= 1
CORE_FEATURES ?=
CORE_OPT     ?= -O2
CORE_ARCH    := $(shell $(CORE_CC) -dumpmachine 2>/dev/null | cut -d- -f1)
ifeq ($(CORE_ARCH),aarch64)
CORE_C = $(filter-out $(CORE_FORMATS) $(SSE2_C) $(AVX2_C) $(AVX512_C) $(MVE_C), \
                      $(wildcard src/*.c))
else ifneq ($(filter arm,$(CORE_ARCH))$(CORE_SCALAR),)
# The scalar kernel alone (issue 16): a Cortex-M (arm-none-eabi), or
# CORE_SCALAR=1 on x86-64 (the scalar-only figure of core-size).
CORE_C = $(filter-out $(CORE_FORMATS) $(NEON_C) $(SSE2_C) $(AVX2_C) $(AVX512_C) \
                      $(if $(CORE_MVE),,$(MVE_C)), $(wildcard src/*.c))
CORE_KERNELS = -DLIGHT_NO_SSE2 -DLIGHT_NO_AVX2 -DLIGHT_NO_AVX512
else
# x86-64: the scalar kernel and the AVX2 one (light_dispatch.c builds
# without the others), within the size budget of issue 8.
CORE_C = $(filter-out $(CORE_FORMATS) $(NEON_C) $(SSE2_C) $(AVX512_C) $(MVE_C), \
                      $(wildcard src/*.c))
CORE_KERNELS = -DLIGHT_NO_SSE2 -DLIGHT_NO_AVX512
endif
CORE_OBJS    = $(CORE_C:src/%.c=$(CORE_BUILD)/%.o)
CORE_LIB     = $(CORE_BUILD)/libillum-core.a
CORE_CFLAGS  = -std=c11 $(CORE_OPT) -g $(WARN) -D_POSIX_C_SOURCE=200809L $(FPFLAGS) \
               -DILLUM_THREADS=$(CORE_THREADS) $(CORE_KERNELS) $(if $(CORE_SMALL),-DILLUM_SMALL) \
               $(CORE_FEATURES)
# pthreads for the threaded variant only (glibc ≥ 2.34 has them in libc,
# older ones need the flag).
CORE_LIBS    = -lm $(if $(filter 0,$(CORE_THREADS)),,-lpthread)
CORE_TESTS   = $(CORE_BUILD)/tests/test_fb_format $(CORE_BUILD)/tests/test_core \
               $(CORE_BUILD)/tests/test_golden $(CORE_BUILD)/tests/test_xform $(CORE_BUILD)/tests/test_setup
# Run a core binary: directly, or under qemu-user for a cross build.
CORE_RUN     ?=

$(SSE2_C:src/%.c=$(CORE_BUILD)/%.o):   CORE_ISAFLAGS = -msse2
$(AVX2_C:src/%.c=$(CORE_BUILD)/%.o):   CORE_ISAFLAGS = -mavx2 -mfma
$(AVX512_C:src/%.c=$(CORE_BUILD)/%.o): CORE_ISAFLAGS = -mavx512f -mavx2 -mfma
$(CORE_BUILD)/shade_avx2.o $(CORE_BUILD)/shade_avx512.o: src/shade.c

# A variant's folder rebuilds when its compiler or flags change (CORE_OPT,
# CORE_FEATURES, ...): the objects depend on a file that holds them.
.PHONY: FORCE
FORCE:
$(CORE_BUILD)/flags: FORCE
	@mkdir -p $(@D)
	@echo '$(CORE_CC) $(CORE_CFLAGS)' | cmp -s - $@ || echo '$(CORE_CC) $(CORE_CFLAGS)' > $@

$(CORE_BUILD)/%.o: src/%.c $(wildcard src/*.h include/illum/*.h) $(CORE_BUILD)/flags
	@mkdir -p $(@D)
	$(CORE_CC) $(CPPFLAGS) $(CORE_CFLAGS) $(CORE_ISAFLAGS) -c -o $@ $<

$(CORE_LIB): $(CORE_OBJS)
	@rm -f $@
	$(CORE_AR) rcs $@ $^

# What the archive may reference: no OpenEXR, libpng, tinygltf or C++
# symbol (nm), no pthread_* without threads, and every object links into a
# program with libc and libm alone (--whole-archive: unused objects too).
core-lib: $(CORE_LIB)
	@bad=$$($(CORE_TOOLS)nm -u $(CORE_LIB) | awk 'NF { print $$NF }' | sort -u | \
	    grep -E '^(exr_|png_|SDL_|_Z|__cxa_|__gxx_|_Unwind_|tinygltf)$(if $(filter 0,$(CORE_THREADS)),|^pthread_)'); \
	if [ -n "$$bad" ]; then echo "$(CORE_LIB) references what the core must not:" $$bad; exit 1; fi
	@printf 'int main(void) { return 0; }\n' > $(CORE_BUILD)/linkcheck.c
	$(CORE_CC) -o $(CORE_BUILD)/linkcheck $(CORE_BUILD)/linkcheck.c \
	    -Wl,--whole-archive $(CORE_LIB) -Wl,--no-whole-archive $(CORE_LIBS)
	@echo "$(CORE_LIB): $(words $(CORE_OBJS)) objects, libc + libm$(if $(filter 0,$(CORE_THREADS)),, + pthreads) only"

# The core's tests and the README example, linked against the core alone.
CORE_CMOCKA ?= $(shell pkg-config --libs cmocka)
$(CORE_BUILD)/tests/%: tests/%.c $(CORE_LIB)
	@mkdir -p $(@D)
	$(CORE_CC) $(CPPFLAGS) $(CORE_CFLAGS) -DILLUM_TEST_CORE -o $@ $< $(CORE_LIB) $(CORE_CMOCKA) $(CORE_LIBS)

# The example of "Embedding illum": the ```c block that holds embed.c, and the
# output printed under it (the block after it), so the text is what runs.
CORE_README ?= README.md
CORE_README_AWK = /^```/ { if (!inb) { inb = 1; lang = substr($$0, 4); buf = ""; next } \
                    inb = 0; if (lang == "c" && buf ~ /embed\.c/) { code = buf; got = 1 } \
                    else if (got == 1) { out = buf; got = 2 } next } \
                  inb { buf = buf $$0 "\n" } \
                  END { printf "%s", want == "code" ? code : out }
$(CORE_BUILD)/embed: $(CORE_README) $(CORE_LIB)
	@mkdir -p $(@D)
	awk -v want=code '$(CORE_README_AWK)' $(CORE_README) > $@.c
	awk -v want=out '$(CORE_README_AWK)' $(CORE_README) > $@.expected
	@test -s $@.c && test -s $@.expected || { echo "no embed.c example in $(CORE_README)"; exit 1; }
	$(CORE_CC) -std=c11 -Wall -Wextra -Wpedantic -Werror -Iinclude -o $@ $@.c $(CORE_LIB) $(CORE_LIBS)

core-run: core-lib $(CORE_TESTS) $(CORE_BUILD)/embed
	@for t in $(CORE_TESTS); do echo "== $(CORE_RUN) $$t"; $(CORE_RUN) $$t || exit 1; done
	@echo "== $(CORE_RUN) $(CORE_BUILD)/embed"
	@$(CORE_RUN) $(CORE_BUILD)/embed > $(CORE_BUILD)/embed.out && \
	    diff -u $(CORE_BUILD)/embed.expected $(CORE_BUILD)/embed.out && cat $(CORE_BUILD)/embed.out

.PHONY: core core-lib core-run core-check test-core-aarch64 core-size core-deps
# CORE_BUILD (default build/core) and CORE_BUILD-nothreads.
core:
	@$(MAKE) --no-print-directory core-lib CORE_BUILD=$(CORE_BUILD)
	@$(MAKE) --no-print-directory core-lib CORE_BUILD=$(CORE_BUILD)-nothreads CORE_THREADS=0

core-check:
	@$(MAKE) --no-print-directory core-run CORE_BUILD=$(CORE_BUILD)
	@$(MAKE) --no-print-directory core-run CORE_BUILD=$(CORE_BUILD)-nothreads CORE_THREADS=0

# The cross compiler, qemu-user and arm64 cmocka (as test-neon installs them).
core-deps:
ifneq ($(ARCH),aarch64)
	$(call install_missing,$(NEON_PACKAGES),arm64)
endif

CORE_QEMU = qemu-aarch64 -L /usr/aarch64-linux-gnu
CORE_AARCH64 = CORE_CC=$(NEON_CC) CORE_TOOLS=aarch64-linux-gnu- \
               CORE_CMOCKA="-L/usr/lib/aarch64-linux-gnu -lcmocka" CORE_RUN="$(CORE_QEMU)"
# Without threads: built, checked and run. With threads: built and checked,
# and run only where qemu-user runs a second thread — this workplace's
# qemu-aarch64 7.2 hangs in a bare pthread_create + join, so a probe decides.
test-core-aarch64: core-check core-deps
ifeq ($(ARCH),aarch64)
	@echo "test-core-aarch64: native aarch64, covered by core-check"
else
	@$(MAKE) --no-print-directory core-run CORE_BUILD=build/core-aarch64-nothreads \
	    CORE_THREADS=0 $(CORE_AARCH64)
	@$(MAKE) --no-print-directory core-lib CORE_BUILD=build/core-aarch64 $(CORE_AARCH64)
	@printf '#include <pthread.h>\nstatic void *f(void *a) { return a; }\nint main(void) { pthread_t t; return pthread_create(&t, 0, f, 0) || pthread_join(t, 0); }\n' \
	    > build/core-aarch64/threadprobe.c
	@$(NEON_CC) -o build/core-aarch64/threadprobe build/core-aarch64/threadprobe.c -lpthread
	@if timeout 20 $(CORE_QEMU) build/core-aarch64/threadprobe; then \
	    $(MAKE) --no-print-directory core-run CORE_BUILD=build/core-aarch64 $(CORE_AARCH64); \
	else \
	    echo "test-core-aarch64: qemu-aarch64 cannot run a second thread here (pthread_create"; \
	    echo "  hangs); the threaded aarch64 core is built and symbol-checked, its tests ran"; \
	    echo "  in the ILLUM_THREADS=0 build above"; \
	fi
endif

# Code size at -Os: text + data of the archive (size -t; .rodata counts as
# text). x86-64's archive holds every kernel light_dispatch.c links — scalar,
# SSE2, AVX2 and AVX-512 — so the report gives the archive, each kernel, and
# the archive less SSE2 and AVX-512: scalar + the best SIMD kernel, the
# configuration of the 150 KiB target (the dispatch has no switch to leave
# the other two out yet). aarch64 ships scalar + NEON only.
CORE_SIZE_MAX    = 153600
CORE_SIZE_X86_CC = $(if $(filter x86_64,$(ARCH)),$(CC),x86_64-linux-gnu-gcc)
CORE_SIZE_X86_TOOLS = $(if $(filter x86_64,$(ARCH)),,x86_64-linux-gnu-)
CORE_SIZE_ARM_CC = $(if $(filter aarch64,$(ARCH)),$(CC),$(NEON_CC))
CORE_SIZE_ARM_TOOLS = $(if $(filter aarch64,$(ARCH)),,aarch64-linux-gnu-)
core-size: core-deps
	@$(MAKE) --no-print-directory core-size-one CORE_NAME=x86-64 CORE_BUILD=build/core-size-x86_64 \
	    CORE_OPT=-Os CORE_CC=$(CORE_SIZE_X86_CC) CORE_TOOLS=$(CORE_SIZE_X86_TOOLS)
	@$(MAKE) --no-print-directory core-size-one CORE_NAME=aarch64 CORE_BUILD=build/core-size-aarch64 \
	    CORE_OPT=-Os CORE_CC=$(CORE_SIZE_ARM_CC) CORE_TOOLS=$(CORE_SIZE_ARM_TOOLS)
	@$(MAKE) --no-print-directory core-size-linked CORE_NAME="x86-64, scalar kernel only" \
	    CORE_BUILD=build/core-size-x86_64-scalar$(if $(CM_SMALL),-small) CORE_OPT=-Os \
	    CORE_SCALAR=1 CORE_SMALL=$(CM_SMALL) CORE_FEATURES="$(CM_FEATURES)" CORE_THREADS=0 \
	    CORE_TOOLS=$(CORE_SIZE_X86_TOOLS) \
	    CORE_CC="$(CORE_SIZE_X86_CC) -ffunction-sections -fdata-sections" CORE_SIZE_LIMIT=0
	@$(MAKE) --no-print-directory core-size-cortexm

.PHONY: core-size-one
core-size-one: $(CORE_LIB)
	@$(CORE_TOOLS)size -t $(CORE_LIB) | awk -v name="$(CORE_NAME)" -v max=$(CORE_SIZE_MAX) ' \
	    function kib(b) { return sprintf("%.1f KiB", b / 1024) } \
	    NR == 1 { next } \
	    $$NF == "(TOTALS)" { t = $$1; d = $$2; next } \
	    { n = $$1 + $$2; if ($$6 ~ /^light_(scalar|sse2|avx2|avx512|neon)\.o$$/) k[$$6] = n; \
	      else rest += n; if ($$6 ~ /^light_(sse2|avx512)\.o$$/) extra += n } \
	    END { printf "libillum-core.a, %s, -Os: text %d + data %d = %d bytes (%s)\n", \
	              name, t, d, t + d, kib(t + d); \
	          printf "  pipeline, formats and dispatch %s;", kib(rest); \
	          for (o in k) printf " %s %s;", o, kib(k[o]); printf "\n"; \
	          s = t + d - extra; \
	          printf "  scalar + best SIMD kernel: %s, target %s: %s\n", kib(s), kib(max), \
	              s <= max ? "met" : "NOT met"; \
	          if (extra) printf "  (the archive as built, with SSE2 and AVX-512 too: %s, %s)\n", \
	              kib(t + d), t + d <= max ? "within the target" : "over the target" }'

# ---- Bare-metal Cortex-M (issue 16) -----------------------------------------
#
#   make test-cortexm       the core cross-built for a Cortex-M4F (gcc-arm-none-eabi,
#                           newlib; ILLUM_THREADS=0, the scalar kernel alone,
#                           CORE_SMALL=1, CM_FEATURES; -Os, LTO) and
#                           linked with tests/cortexm/ (vector table, FPU enable,
#                           linker script, semihosting) into
#                           $(CM_BUILD)/illum-cortexm.elf, run under qemu-system-arm
#                           -M mps2-an386; the same program built natively against the
#                           scalar-only host core, run with and without the subnormal
#                           flush; fails unless all three print the same hash lines
#                           (SHADING.md §8). Part of make test; installs its packages.
#   make core-size-cortexm  text + data of that core (Thumb-2) as tests/cortexm/size.c
#                           links it with -flto, and by object without; fails over
#                           the 40 KiB of issue 16 (part of make core-size, which
#                           is part of make test)
CM_PACKAGES = gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
CM_BUILD   ?= build/cortexm
CM_MFLAGS   = -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
# cglm (scene.c) is header-only: its folder is linked into CM_INC, so that
# the cross compiler does not see the host's /usr/include. newlib declares
# clock_gettime and CLOCK_MONOTONIC only under the two feature macros (and
# has no clock_gettime: tests/cortexm/startup.c supplies it).
CM_INC      = $(CM_BUILD)/include
CM_CC       = arm-none-eabi-gcc $(CM_MFLAGS) -ffunction-sections -fdata-sections \
              -D_POSIX_TIMERS -D_POSIX_MONOTONIC_CLOCK -I$(CM_INC)
# CM_SMALL (default 1; empty: the specialised kernel variants) is the
# CORE_SMALL of the Cortex-M core, and of the x86-64 scalar one of core-size.
CM_SMALL   ?= 1
# CM_FEATURES: what the Cortex-M core leaves out (include/illum/illum.h,
# "Build options"; main.c checks that asking for it is ILLUM_UNSUPPORTED),
# and NDEBUG, a release build's (no assertions).
CM_FEATURES ?= -DILLUM_NO_TEXTURES -DILLUM_NO_REFERENCE -DILLUM_NO_MESSAGES -DNDEBUG
# The core as an embedded program builds it: -Os, link-time optimisation.
# Fat objects (-ffat-lto-objects: the IR and the code), so that the archive
# links with -flto (test-cortexm, core-size's figure) and without it
# (core-size's by-object table).
CM_LTO      = -flto=auto -ffat-lto-objects
CM_OPT     ?= -Os
CM_CORE     = CORE_CC="$(CM_CC) $(CM_LTO)" CORE_AR=arm-none-eabi-gcc-ar CORE_OPT="$(CM_OPT)" \
              CORE_TOOLS=arm-none-eabi- CORE_THREADS=0 CORE_SMALL=$(CM_SMALL) \
              CORE_FEATURES="$(CM_FEATURES)"
CM_PROG     = tests/cortexm/main.c
CM_QEMU     = qemu-system-arm -M mps2-an386 -cpu cortex-m4 -nographic -monitor none \
              -serial none -semihosting -kernel
CM_TIMEOUT ?= 120

.PHONY: test-cortexm cortexm-deps core-size-cortexm
cortexm-deps:
	$(call install_missing,$(CM_PACKAGES))

$(CM_INC)/cglm:
	@mkdir -p $(@D)
	ln -sfn $(shell pkg-config --variable=includedir cglm)/cglm $@

# The same program on the host, against the scalar-only host core (the
# specialised variants): its hash lines with and without the subnormal flush.
.PHONY: cortexm-host
cortexm-host:
	@$(MAKE) --no-print-directory CORE_BUILD=$(CM_BUILD)/host-core CORE_THREADS=0 CORE_SCALAR=1 \
	    $(CM_BUILD)/host-core/libillum-core.a
	$(CC) -std=c11 -O2 -g $(WARN) -Werror -D_POSIX_C_SOURCE=200809L $(FPFLAGS) -Iinclude -Isrc \
	    -o $(CM_BUILD)/illum-cortexm-host $(CM_PROG) $(CM_BUILD)/host-core/libillum-core.a -lm
	cd $(CM_BUILD) && ./illum-cortexm-host > host.out && ILLUM_FTZ=0 ./illum-cortexm-host > host-noftz.out
	@cd $(CM_BUILD) && for f in host host-noftz; do grep -v '^#' $$f.out > $$f.hashes; done

# $(call cm_run,QEMU,DIR,CPU): runs DIR/illum-cortexm.elf under QEMU (in DIR,
# where semihosting writes the framebuffers) and fails unless it prints
# cortexm-host's hash lines and framebuffers; the PNGs of its framebuffers.
define cm_run
	@echo "== $(1) $(2)/illum-cortexm.elf"
	@t0=$$(date +%s%N); st=0; cd $(2) && \
	    timeout $(CM_TIMEOUT) $(1) illum-cortexm.elf > cortexm.out || st=$$?; \
	    cat cortexm.out; echo "(qemu: $$(( ($$(date +%s%N) - t0) / 1000000 )) ms, status $$st)"; \
	    exit $$st
	@cd $(2) && grep -v '^#' cortexm.out > cortexm.hashes && grep -qx done cortexm.hashes && \
	    diff -u $(CURDIR)/$(CM_BUILD)/host.hashes cortexm.hashes && \
	    diff -u $(CURDIR)/$(CM_BUILD)/host-noftz.hashes cortexm.hashes && \
	    echo "$(2): $$(grep -c rgba32f cortexm.hashes) frames, the same bits on the $(3) and the host"
	@cd $(2) && for f in cortexm-*.rgb565; do \
	    cmp $$f $(CURDIR)/$(CM_BUILD)/host-$${f#cortexm-} && \
	    python3 $(CURDIR)/tests/cortexm/rgb565_png.py $$f 320 240 $${f%.rgb565}.png || exit 1; \
	done; echo "PNG of the framebuffers:" $(2)/cortexm-*.png
endef

# The Cortex-M core's undefined symbols: none of the formats', C++'s or pthreads'.
define cm_symbols
	@bad=$$(arm-none-eabi-nm -u $(1) | awk 'NF { print $$NF }' | \
	    sort -u | grep -E '^(exr_|png_|SDL_|_Z|__cxa_|__gxx_|_Unwind_|tinygltf|pthread_)'); \
	if [ -n "$$bad" ]; then echo "$(1) references what it must not:" $$bad; exit 1; fi
endef

test-cortexm: cortexm-deps $(CM_INC)/cglm test-small cortexm-host
	@$(MAKE) --no-print-directory $(CM_CORE) CORE_BUILD=$(CM_BUILD)/core \
	    $(CM_BUILD)/core/libillum-core.a
	$(call cm_symbols,$(CM_BUILD)/core/libillum-core.a)
	$(CM_CC) $(CM_LTO) -std=c11 -Os -g $(WARN) -Werror $(FPFLAGS) \
	    $(CM_FEATURES) -Iinclude -Isrc --specs=rdimon.specs \
	    -Ltests/cortexm -T tests/cortexm/link.ld -Wl,--gc-sections -o $(CM_BUILD)/illum-cortexm.elf \
	    $(CM_PROG) tests/cortexm/startup.c $(CM_BUILD)/core/libillum-core.a -lm
	$(call cm_run,$(CM_QEMU),$(CM_BUILD),Cortex-M4F)

# ---- Helium on a Cortex-M55 (issue 16, part 5) ------------------------------
#
#   make test-helium   the core for a Cortex-M55 (-mcpu=cortex-m55: MVE with
#                      floating point, a double-precision FPU; ILLUM_THREADS=0)
#                      with the Helium kernel (light_mve.c) beside the scalar
#                      one, run under qemu-system-arm -M mps3-an547
#                      (tests/cortexm/link-an547.ld): main.c's frames with the
#                      MVE kernel must be the host's scalar ones, bit for bit;
#                      then tests/cortexm/count.c under -icount shift=0 checks
#                      the two kernels lane for lane and prints instructions per
#                      lit point of each. Part of make test.
M55_BUILD  = $(CM_BUILD)/m55
M55_CC     = arm-none-eabi-gcc -mcpu=cortex-m55 -mthumb -mfloat-abi=hard -ffunction-sections \
             -fdata-sections -D_POSIX_TIMERS -D_POSIX_MONOTONIC_CLOCK -I$(CM_INC)
M55_LINK   = -std=c11 -O2 -g $(WARN) -Werror $(FPFLAGS) -Iinclude -Isrc --specs=rdimon.specs \
             -Ltests/cortexm -T tests/cortexm/link-an547.ld -Wl,--gc-sections
M55_QEMU   = qemu-system-arm -M mps3-an547 -nographic -monitor none -serial none -semihosting
.PHONY: test-helium
test-helium: cortexm-deps $(CM_INC)/cglm cortexm-host
	@$(MAKE) --no-print-directory CORE_CC="$(M55_CC)" CORE_TOOLS=arm-none-eabi- CORE_THREADS=0 \
	    CORE_MVE=1 CORE_BUILD=$(M55_BUILD)/core $(M55_BUILD)/core/libillum-core.a
	$(call cm_symbols,$(M55_BUILD)/core/libillum-core.a)
	$(M55_CC) $(M55_LINK) -DCORTEXM_ISA=ILLUM_ISA_MVE -o $(M55_BUILD)/illum-cortexm.elf \
	    $(CM_PROG) tests/cortexm/startup.c $(M55_BUILD)/core/libillum-core.a -lm
	$(M55_CC) $(M55_LINK) -o $(M55_BUILD)/count.elf tests/cortexm/count.c tests/cortexm/startup.c \
	    $(M55_BUILD)/core/libillum-core.a -lm
	$(call cm_run,$(M55_QEMU) -kernel,$(M55_BUILD),Cortex-M55 (MVE kernel))
	@grep -q '^# board-phong-half: kernel mve/' $(M55_BUILD)/cortexm.out || \
	    { echo "test-helium: the frames did not run the MVE kernel"; exit 1; }
	@echo "== $(M55_QEMU) -icount shift=0 -kernel $(M55_BUILD)/count.elf"
	@cd $(M55_BUILD) && timeout $(CM_TIMEOUT) $(M55_QEMU) -icount shift=0 -kernel count.elf > count.out; \
	    st=$$?; cat count.out; [ $$st = 0 ] && grep -qx done count.out

# The archive by object (size's output), largest first; then what
# tests/cortexm/size.c — a scene built in C, one frame, RGB565 out — links
# of it at -Os with --gc-sections (the linker map, tests/cortexm/map_size.py):
# the figure an embedded program pays for the pipeline, the kernel and the
# RGB565 output, which fails the target when over CORE_SIZE_LIMIT (0: none).
# With CORE_SIZE_LTO (CORE_CC makes fat LTO objects), by object from a plain
# link and the figure from the whole program linked with -flto, as an
# embedded program is built: the LTO partitions, which hold the core and
# size.c's main (CORE_SIZE_PLATFORM, the start-up code, is compiled without).
CM_SIZE_MAX = 40960
CORE_SIZE_LIMIT ?= $(CM_SIZE_MAX)
CORE_SIZE_LDFLAGS ?=
CORE_SIZE_PLATFORM ?=
CORE_SIZE_OBJS = $(CORE_BUILD)/size.o $(if $(CORE_SIZE_PLATFORM),$(CORE_BUILD)/size-platform.o)
CORE_SIZE_AWK = function kib(b) { return sprintf("%.1f KiB", b / 1024) } \
    NR == 1 { next } \
    $$NF == "(TOTALS)" { t = $$1 + $$2; next } \
    { n[$$6] = $$1 + $$2 } \
    END { printf "libillum-core.a, %s, -Os: text + data = %d bytes (%s); by object:", \
              name, t, kib(t); k = 0; \
          for (o in n) order[++k] = o; \
          for (i = 1; i <= k; i++) for (j = i + 1; j <= k; j++) \
              if (n[order[j]] > n[order[i]]) { x = order[i]; order[i] = order[j]; order[j] = x } \
          for (i = 1; i <= k; i++) printf "%s %s %s", i % 4 == 1 ? "\n   " : "", order[i], kib(n[order[i]]); \
          printf "\n" }

.PHONY: core-size-linked
core-size-linked: $(CORE_LIB)
	@$(CORE_TOOLS)size -t $(CORE_LIB) | awk -v name="$(CORE_NAME)" '$(CORE_SIZE_AWK)'
	@$(CORE_CC) -std=c11 -Os $(WARN) -Werror $(FPFLAGS) -Iinclude -c -o $(CORE_BUILD)/size.o \
	    tests/cortexm/size.c
	$(if $(CORE_SIZE_PLATFORM),@$(CORE_CC) -fno-lto -std=c11 -Os $(WARN) -Werror \
	    -c -o $(CORE_BUILD)/size-platform.o $(CORE_SIZE_PLATFORM))
	@$(CORE_CC) -fno-lto -Os $(CORE_SIZE_LDFLAGS) -Wl,--gc-sections -Wl,-Map=$(CORE_BUILD)/size.map \
	    -o $(CORE_BUILD)/size $(CORE_SIZE_OBJS) $(CORE_LIB) -lm
	@if [ -n "$(CORE_SIZE_LTO)" ]; then $(CORE_CC) -Os $(FPFLAGS) $(CORE_SIZE_LDFLAGS) \
	    -Wl,--gc-sections -Wl,-Map=$(CORE_BUILD)/size-lto.map -o $(CORE_BUILD)/size-lto \
	    $(CORE_SIZE_OBJS) $(CORE_LIB) -lm; fi
	@python3 tests/cortexm/map_size.py $(CORE_BUILD)/size.map libillum-core.a $(CORE_SIZE_LIMIT) \
	    $(if $(CORE_SIZE_LTO),$(CORE_BUILD)/size-lto.map)

# The Cortex-M4F core (Thumb-2) as test-cortexm builds and runs it: the same
# folder, -Os, LTO, CM_SMALL and CM_FEATURES.
core-size-cortexm: cortexm-deps $(CM_INC)/cglm
	@$(MAKE) --no-print-directory core-size-linked $(CM_CORE) CORE_SIZE_LTO=1 \
	    CORE_NAME="Cortex-M4F (Thumb-2, scalar kernel$(if $(CM_SMALL),, specialised))" \
	    CORE_BUILD=$(CM_BUILD)/core$(if $(CM_SMALL),,-specialised) \
	    CORE_SIZE_PLATFORM=tests/cortexm/startup.c \
	    CORE_SIZE_LDFLAGS="--specs=rdimon.specs -Ltests/cortexm -T tests/cortexm/link.ld"
