# RACS top-level driver. CMake builds the C and C++ (build/, and build-asan/ for
# the sanitizer run); firmware/Makefile builds the AVR image; pytest tests the
# Python package. Every entry point first runs scripts/deps.sh, which installs
# whatever is missing (once) and returns at once otherwise.
#
#   make            build everything (library, host, firmware, Python package)
#   make test       build and run every test suite
#   make demo       run the main job on the simulated rig
#   make bench      run every benchmark (QUICK=1: the short version)
#   make lab        run the Python lab scripts (thesis figures) into lab-out/
#   make bench-NAME run one benchmark
#   make install PREFIX=/opt/racs
#   make python-dist   the Python sdist and manylinux wheel into dist/
#   make fuzz       libFuzzer targets (fuzz/), FUZZ_SECONDS each (default 10)
#   make soak       every fuzz target >= 60 s, then the long fault-injection runs
#   make firmware | flash PORT=/dev/ttyUSB0 | fuse PORT=usb PROGRAMMER=usbasp | clean

PREFIX     ?= /usr/local
BUILD      ?= build
ASAN_BUILD ?= build-asan
VENV       ?= .venv
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_ARGS ?=
PYTEST_ARGS ?= -q
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 10
SMOKE_SECONDS ?= 3
SMOKE_RUNS ?= 10000
SOAK_SECONDS ?= 60
export QUICK

PY := $(VENV)/bin/python
DEPS_STAMP := $(BUILD)/.deps-ok

all: build firmware python

deps:
	@scripts/deps.sh

$(BUILD)/build.ninja:
	@scripts/deps.sh
	cmake -S . -B $(BUILD) -G Ninja $(CMAKE_ARGS)

build: deps $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

firmware: deps
	$(MAKE) -C firmware BUILD=$(abspath $(BUILD))/firmware

# PORT, PROGRAMMER, BAUD, BOOTLOADER reach firmware/Makefile from the command line.
flash: firmware
	$(MAKE) -C firmware BUILD=$(abspath $(BUILD))/firmware flash

fuse:
	$(MAKE) -C firmware fuse

# The Python package runs from the checkout against build/lib; this checks it imports.
python: build
	@RACS_LIBRARY=$(abspath $(BUILD))/lib/libracs.so.0 PYTHONPATH=bindings/python \
	  $(PY) -c "import racs; print('python package racs', racs.__version__, 'OK against libracs', racs.library_version())"

# The sdist and the py3-none-manylinux wheel (docs/python.md) into dist/.
python-dist: deps
	scripts/python_dist.sh dist

$(ASAN_BUILD)/build.ninja:
	cmake -S . -B $(ASAN_BUILD) -G Ninja -DRACS_SANITIZE=ON -DRACS_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=Debug $(CMAKE_ARGS)

test: build firmware $(ASAN_BUILD)/build.ninja
	@echo "== C suites (CTest: Check, firmware, portability, install)"
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)
	@$(MAKE) -s -j $(JOBS) -O test-python test-fuzz asan-build
	@echo "== C suites again under AddressSanitizer + UndefinedBehaviorSanitizer"
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j $(JOBS)

# make test runs these three side by side, between the two CTest runs: pytest
# (one process; its tests have no timed waits), the clang build of fuzz/ and
# its smoke, and the sanitizer build, none of which measures time, so together
# they keep both cores busy where one alone leaves gaps (the build's serial
# header and link steps, pytest's single process). Every timed host and system
# test runs in one of the CTest runs, with nothing else of make test beside it.
asan-build: $(ASAN_BUILD)/build.ninja
	@echo "== Build under AddressSanitizer + UndefinedBehaviorSanitizer ($(ASAN_BUILD))"
	@cmake --build $(ASAN_BUILD) -j $(JOBS)

test-python: build
	@echo "== Python package (pytest)"
	@RACS_LIBRARY=$(abspath $(BUILD))/lib/libracs.so.0 $(PY) -m pytest $(PYTEST_ARGS) tests/python; \
	  rc=$$?; if [ $$rc -eq 5 ]; then echo "pytest collected no tests: tests/python must not be empty" >&2; exit 1; fi; exit $$rc

test-fuzz: deps
	@$(MAKE) -s -C fuzz all OUT=$(abspath $(FUZZ_BUILD))
	@echo "== Fuzz smoke (clang libFuzzer + ASan/UBSan: committed seeds, then $(SMOKE_RUNS) inputs per target from seed 1)"
	@$(MAKE) -s -C fuzz smoke SMOKE_RUNS=$(SMOKE_RUNS) OUT=$(abspath $(FUZZ_BUILD))

# Fuzzing (docs/reliability.md): clang builds of the parsers and detectors in
# $(FUZZ_BUILD), separate from the GCC build.
fuzz: deps
	@$(MAKE) -s -C fuzz fuzz FUZZ_SECONDS=$(FUZZ_SECONDS) OUT=$(abspath $(FUZZ_BUILD))

soak: build deps
	@$(MAKE) -s -C fuzz soak SOAK_SECONDS=$(SOAK_SECONDS) OUT=$(abspath $(FUZZ_BUILD))
	@if [ -x tests/soak.sh ]; then tests/soak.sh $(BUILD); fi

demo: build firmware
	@scripts/demo.sh $(BUILD)

# The Python lab scripts (bindings/python/examples): figures and tables into lab-out/.
lab: build
	@for s in bindings/python/examples/[a-z]*.py; do echo "== $$s"; \
	  RACS_LIBRARY=$(abspath $(BUILD))/lib/libracs.so.0 $(PY) $$s --out lab-out $(if $(QUICK),--quick,) || exit 1; done

bench: build
	@found=0; for b in $(BUILD)/bench/bench-*; do [ -x "$$b" ] || continue; found=1; \
	  echo "== $$(basename $$b)"; "$$b" || exit 1; done; \
	  [ $$found = 1 ] || echo "no benchmarks are built yet (bench/NAME/ folders become bench-NAME)"

bench-%: build
	@test -x $(BUILD)/bench/bench-$* || { echo "no benchmark '$*': bench/$*/ does not exist" >&2; exit 1; }
	$(BUILD)/bench/bench-$*

install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD) bench/results
	$(MAKE) -C firmware clean

.PHONY: all deps build firmware flash fuse python python-dist test test-python test-fuzz asan-build demo lab bench install clean fuzz soak
