# libFuzzer targets, built with clang (the main build uses GCC) under ASan +
# UBSan, separate from CMake so the two toolchains never mix. From the top:
#   make fuzz FUZZ_SECONDS=N   each target: replay its corpus, then fuzz N s
#   make soak                  each target fuzzes SOAK_SECONDS (default 60) s
#   make smoke                 what `make test` runs: corpus replay + SMOKE_RUNS inputs
# Targets: targets/fuzz_NAME.c(pp) -> $(OUT)/fuzz_NAME; seeds in corpus/NAME/.
# New inputs found while fuzzing go to $(OUT)/corpus/NAME/ (not committed);
# a crash leaves $(OUT)/crash-* and stops with a non-zero status.

ROOT     := $(abspath ..)
OUT      ?= $(ROOT)/build-fuzz
CC       := clang-14
CXX      := clang++-14
FUZZ_SECONDS ?= 10
SMOKE_SECONDS ?= 3
SMOKE_RUNS ?= 10000
SOAK_SECONDS ?= 60

SAN      := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
CFLAGS   := -std=c99 -O1 -g $(SAN) -fsanitize=fuzzer-no-link -Wall -Wextra -Werror \
            -I$(ROOT)/lib/libracs/include -I$(ROOT)/lib/libracs/src -Itargets \
            $(shell pkg-config --cflags libpng jansson)
CXXFLAGS := -std=c++17 -O1 -g $(SAN) -fsanitize=fuzzer-no-link -Wall -Wextra -Werror \
            -I$(ROOT)/lib/libracs/include -I$(ROOT)/host -I/usr/include/opencv4 -Itargets \
            $(shell pkg-config --cflags eigen3)
LDFLAGS  := $(SAN) -fsanitize=fuzzer

LIB_SRC  := $(wildcard $(ROOT)/lib/libracs/src/*.c $(ROOT)/lib/libracs/src/os/*.c)
LIB_OBJ  := $(patsubst $(ROOT)/lib/libracs/src/%.c,$(OUT)/obj/racs/%.o,$(LIB_SRC))

C_TARGETS   := $(patsubst targets/%.c,%,$(wildcard targets/fuzz_*.c))
CXX_TARGETS := $(if $(wildcard $(ROOT)/host/cell/protocol.cpp),fuzz_protocol) \
               $(if $(wildcard $(ROOT)/host/cell/config.cpp),fuzz_config)
TARGETS     := $(C_TARGETS) $(CXX_TARGETS)
BINS        := $(addprefix $(OUT)/,$(TARGETS))

all: $(BINS)

$(OUT)/obj/racs/%.o: $(ROOT)/lib/libracs/src/%.c
	@mkdir -p $(dir $@)
	@echo "  CC  $(notdir $@)"; $(CC) $(CFLAGS) -DRACS_BUILDING_LIBRARY -c $< -o $@

$(OUT)/libracs_fuzz.a: $(LIB_OBJ)
	@rm -f $@ && ar rcs $@ $^

$(OUT)/fuzz_%: targets/fuzz_%.c targets/fuzz_input.h $(OUT)/libracs_fuzz.a
	@echo "  CC  $(notdir $@)"; $(CC) $(CFLAGS) $< $(OUT)/libracs_fuzz.a $(LDFLAGS) -lpng -lz -ljansson -lm -o $@

$(OUT)/obj/host/%.o: $(ROOT)/host/%.cpp
	@mkdir -p $(dir $@)
	@echo "  CXX $(notdir $@)"; $(CXX) $(CXXFLAGS) -c $< -o $@

$(OUT)/fuzz_protocol: targets/fuzz_protocol.cpp $(OUT)/obj/host/cell/protocol.o
	@echo "  CXX $(notdir $@)"; $(CXX) $(CXXFLAGS) $^ $(LDFLAGS) -o $@

$(OUT)/fuzz_config: targets/fuzz_config.cpp $(OUT)/obj/host/cell/config.o $(OUT)/obj/host/base/rigid.o
	@echo "  CXX $(notdir $@)"; $(CXX) $(CXXFLAGS) $^ $(LDFLAGS) -lopencv_core -lyaml-cpp -o $@

NAMES := $(patsubst fuzz_%,%,$(TARGETS))

fuzz: $(BINS)
	@./run.sh $(OUT) $(FUZZ_SECONDS) $(NAMES)

# One rule per target, so that `make -j2 -O smoke` (make test) replays and
# fuzzes two targets at a time on two cores, each with its output kept together;
# every target still runs its own SMOKE_RUNS inputs from seed 1.
smoke: $(addprefix smoke-,$(NAMES))

smoke-%: $(OUT)/fuzz_%
	@FUZZ_RUNS=$(SMOKE_RUNS) ./run.sh $(OUT) $(SMOKE_SECONDS) $*

soak: $(BINS)
	@./run.sh $(OUT) $(SOAK_SECONDS) $(NAMES)

clean:
	rm -rf $(OUT)

.PHONY: all fuzz smoke soak clean
