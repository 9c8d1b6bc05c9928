# subgoal: the one entry point. `make demo` and `make test` set everything up on a fresh Debian 12
# machine (mk/setup.sh), then build and run. Each part adds its own rules in <part>/build.mk and
# appends to the lists below, so parts can grow without editing this file.
SHELL := /bin/bash
.DEFAULT_GOAL := build

BUILD   ?= build
PREFIX  ?= /usr/local
VENV    := .venv
PY      := $(abspath $(VENV))/bin/python
CC      ?= gcc
ifeq ($(origin CC),default)
CC := gcc
endif
CXX     ?= g++
OPT     ?= -O2 -g
# The library's warning contract (issue 2): C99, pedantic, warnings are errors.
WARN    := -std=c99 -Wall -Wextra -Wpedantic -Werror
DEPFLAGS = -MMD -MP

# Lists that the parts' build.mk files append to.
BUILD_TARGETS :=   # everything `make build` makes
C_TEST_BINS   :=   # C test programs run by `make test-c` (each exits non-zero on failure)
BENCH_STEPS   :=   # phony targets that write build/bench/<part>.json
FUZZ_STEPS    :=   # phony targets run by `make fuzz`

include libsubgoal/build.mk
include $(filter-out libsubgoal/build.mk,$(sort $(wildcard */build.mk)))

.PHONY: setup build test test-all test-c test-py demo bench fuzz install clean

setup:
	@bash mk/setup.sh

build: $(BUILD_TARGETS)

test: setup
	@$(MAKE) --no-print-directory test-all

# The order matters: cheap, precise C checks first, then the Python suite.
test-all: build check-heap test-c test-sanitizers test-clang test-install test-py

test-c: $(C_TEST_BINS)
	@set -e; for t in $(C_TEST_BINS); do echo "== $$t"; $$t; done

test-py: build
	@bash mk/run-pytest.sh $(PY) $(PYTEST_ARGS)

demo: setup
	@$(MAKE) --no-print-directory build
	@ls models/soccer-goto_pose.sgmt models/soccer-dribble_ball.sgmt >/dev/null 2>&1 || \
		$(MAKE) --no-print-directory models
	@$(PY) -m subgoal.cli demo

bench: setup
	@$(MAKE) --no-print-directory build
	@rm -rf $(BUILD)/bench && mkdir -p $(BUILD)/bench
	@$(MAKE) --no-print-directory $(BENCH_STEPS)
	@$(PY) tests/bench/bench_report.py $(BUILD)/bench $(BUILD)/bench.json

# The seed corpora are written by the harness, which needs the built library.
fuzz: setup
	@$(MAKE) --no-print-directory build
	@$(MAKE) --no-print-directory $(FUZZ_STEPS)

clean:
	rm -rf $(BUILD)

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
