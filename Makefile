# The two commands of issue 2:
#   make demo   .venv/ with the package built and installed, then the feasible paper mission
#               and the paper's reproduction (figures, report.html)
#   make test   same set-up, then the C tests (double, float and ASan/UBSan builds) and the Python tests
#               (sweeps at 1/10 of their size, tests/python/sizes.py), the independent parts in
#               parallel (JOBS of them; pytest on JOBS workers)
#   make test-long  the same with the full sweeps (OSAMPC_TEST_SCALE=1); CI runs it
# Both are incremental: the package is rebuilt and reinstalled only when a source changed
# (CMake keeps its build tree in build-py/), and the C builds reuse build/ and build-float/.

PYTHON ?= python3.11
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.osampc-installed
JOBS   ?= $(shell nproc 2>/dev/null || echo 4)

# Everything that goes into the installed package.
PACKAGE_SOURCES := pyproject.toml CMakeLists.txt \
	$(shell find src core sim baselines binding -type f \( -name '*.py' -o -name '*.c' -o -name '*.h' \
	        -o -name 'CMakeLists.txt' -o -name '*.j2' \) 2>/dev/null)

# Flags of the embeddable float build (issue 2): C99, strict, no silent promotion to double.
FLOAT_CFLAGS := -std=c99 -Wall -Wextra -Werror -Wdouble-promotion
# Float build: the core and its tests only (the simulator is double by design).
FLOAT_TARGETS := osampc_core osampc_baselines $(basename $(notdir $(wildcard tests/c/test_core_*.c)))

DEMO_SCENARIO := scenarios/paper-mission-feasible.toml
DEMO_OUT      := results/paper-mission-feasible
REPRO_OUT     := results/reproduce

.PHONY: demo test test-c test-c-float test-c-sanitize test-embedded test-python bench-table venv clean \
	fuzz fuzz-build test-long test-parts build-c build-c-float

demo: $(STAMP)
	$(VENV)/bin/osampc run $(DEMO_SCENARIO) --out $(DEMO_OUT)
	@echo "Results are in $(DEMO_OUT)/ (timeseries.csv, summary.json)"
	$(VENV)/bin/osampc reproduce --out $(REPRO_OUT)

# The parts of make test, independent of each other, run JOBS at a time (-O: each part's output
# in one piece). pytest comes first: it is the longest.
TEST_PARTS := test-python test-c test-c-float test-c-sanitize test-install test-qemu \
	test-crazyflie test-embedded format-check
test: $(STAMP)
	@$(MAKE) --no-print-directory -j $(JOBS) -O test-parts

test-parts: $(TEST_PARTS)

# Every sweep at its full size (tests/python/sizes.py).
test-long: $(STAMP)
	@$(MAKE) --no-print-directory test OSAMPC_TEST_SCALE=1

venv: $(STAMP)

$(PY):
	$(PYTHON) -m venv $(VENV)

# --no-build-isolation: the build backend is installed once in .venv, so a rebuild needs
# no network and reuses build-py/ (incremental CMake).
$(STAMP): $(PACKAGE_SOURCES) | $(PY)
	$(PY) -m pip install --quiet --disable-pip-version-check "scikit-build-core==1.1.2" \
	      "cffi==2.1.1" "pycparser==3.12"
	$(PY) -m pip install --quiet --disable-pip-version-check --no-build-isolation ".[test]"
	@touch $@

# One target per build tree, so that parallel parts never configure or build the same tree.
build-c:
	cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
	cmake --build build -j $(JOBS)

test-c: build-c
	ctest --test-dir build --output-on-failure -j $(JOBS)

FLOAT_CONFIGURE := -DCMAKE_BUILD_TYPE=Release -DOSA_SINGLE=ON -DCMAKE_C_FLAGS="$(FLOAT_CFLAGS)"

build-c-float:
	cmake -S . -B build-float $(FLOAT_CONFIGURE)
	cmake --build build-float -j $(JOBS) --target $(FLOAT_TARGETS)

test-c-float: build-c-float
	ctest --test-dir build-float --output-on-failure -j $(JOBS)

# Every C test under AddressSanitizer and UndefinedBehaviorSanitizer (docs/fuzzing.md).
test-c-sanitize:
	cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DOSA_SANITIZE=ON
	cmake --build build-asan -j $(JOBS)
	ctest --test-dir build-asan --output-on-failure -j $(JOBS)

# libFuzzer harnesses of fuzz/, FUZZ_SECONDS each (docs/fuzzing.md). Needs clang (Debian: clang llvm).
FUZZ_SECONDS ?= 60
FUZZ_HARNESSES := $(basename $(notdir $(wildcard fuzz/fuzz_*.c)))
fuzz-build:
	cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=RelWithDebInfo -DOSA_FUZZ=ON \
	      -DOSA_BUILD_TESTS=OFF
	cmake --build build-fuzz -j $(JOBS) --target $(FUZZ_HARNESSES)

fuzz: fuzz-build
	fuzz/run.sh $(FUZZ_SECONDS) build-fuzz $(FUZZ_HARNESSES)

# The core as firmware: Cortex-M4F float build, no globals, float libm only (core/embedded_check.sh).
# Needs arm-none-eabi-gcc (Debian: gcc-arm-none-eabi); .ci/run installs it.
test-embedded:
	@if command -v arm-none-eabi-gcc >/dev/null; then core/embedded_check.sh; \
	else echo "NOT RUN: embedded check needs arm-none-eabi-gcc (apt-get install gcc-arm-none-eabi)"; fi

# The core on an emulated Cortex-M4F (QEMU netduinoplus2, an STM32F405 like the Crazyflie's):
# replays closed-loop ticks recorded from the host float build, prints the ulp agreement and the
# instructions per osa_update (tests/embedded/qemu_test.sh). Needs qemu-system-arm too.
.PHONY: test-qemu
test-qemu:
	@if command -v qemu-system-arm >/dev/null && command -v arm-none-eabi-gcc >/dev/null; then \
	  tests/embedded/qemu_test.sh build/qemu; \
	else echo "NOT RUN: the QEMU test needs qemu-system-arm and arm-none-eabi-gcc" \
	  "(apt-get install qemu-system-arm gcc-arm-none-eabi libnewlib-arm-none-eabi)"; fi

# The installed C library (cmake --install of the double and the float build into prefixes
# under build/install-test), used by tests/consumer through find_package and pkg-config.
.PHONY: test-install
test-install: build-c build-c-float
	tests/consumer/run.sh build/install-test

# The Crazyflie out-of-tree controller (firmware/crazyflie/check.sh): its sources cross-compiled for
# the STM32F405 with the firmware's flags, and flown in the simulator on the host, against the
# firmware's interface headers at CRAZYFLIE_BASE (default: the vendored copy beside the repository).
CRAZYFLIE_BASE ?= $(or $(shell git rev-parse --show-toplevel 2>/dev/null),$(CURDIR))/../shared/vendor/crazyflie-firmware
.PHONY: test-crazyflie
test-crazyflie:
	firmware/crazyflie/check.sh "$(CRAZYFLIE_BASE)" build/crazyflie

# pytest-xdist, one test file per worker at a time (a file's module fixtures are built once);
# OSAMPC_TEST_SCALE (tests/python/sizes.py) sizes the sweeps: unset 1/10, test-long 1.
test-python: $(STAMP)
	$(if $(OSAMPC_TEST_SCALE),OSAMPC_TEST_SCALE=$(OSAMPC_TEST_SCALE) )$(PY) -m pytest -q \
	  -n $(JOBS) --dist loadfile tests/python

# bench/bench_sim.py with RotorPy's BatchedMultirotor beside our simulator (issue 10), in a venv
# of its own with the bench-rotorpy extra (torch: some GB), so that make test and CI need no
# torch. RP_VENV=DIR uses (and installs the package into) another venv; BENCH_ARGS are passed on
# (e.g. BENCH_ARGS="--json results/bench-sim.json").
RP_VENV ?= .venv-rotorpy
.PHONY: bench-rotorpy
bench-rotorpy:
	test -x $(RP_VENV)/bin/python || $(PYTHON) -m venv $(RP_VENV)
	$(RP_VENV)/bin/python -m pip install --quiet --disable-pip-version-check "scikit-build-core==1.1.2" \
	      "cffi==2.1.1" "pycparser==3.12"
	$(RP_VENV)/bin/python -m pip install --quiet --disable-pip-version-check --no-build-isolation \
	      --config-settings=build-dir=build-py-rotorpy/{wheel_tag} ".[bench-rotorpy]"
	$(RP_VENV)/bin/python bench/bench_sim.py $(BENCH_ARGS)

# docs/benchmarks.md: every controller on every scenario of scenarios/bench/ (about 2.5 min).
bench-table: $(STAMP)
	$(VENV)/bin/osampc compare --scenarios scenarios/bench/*.toml --controllers all --out results/bench
	$(PY) -m osampc.compare --write-doc --results results/bench

clean:
	rm -rf build build-float build-asan build-fuzz build-py results

# C formatting (.clang-format; clang-format pinned in the test extra). format-check is
# part of make test; `make format` rewrites the sources.
C_SOURCES = $(shell git ls-files '*.c' '*.h' 2>/dev/null)
.PHONY: format format-check
format: $(STAMP)
	$(VENV)/bin/clang-format -i $(C_SOURCES)
format-check: $(STAMP)
	$(VENV)/bin/clang-format --dry-run --Werror $(C_SOURCES)
	@echo "format-check: $(words $(C_SOURCES)) C files as .clang-format has them"
