# C tests, sanitizer and clang builds, the install test and the fuzz targets.
# Every tests/c/test_*.c is a program linked against libsubgoal.a (and more, see TEST_LIBS_<name>).
C_TEST_SRC := $(sort $(wildcard tests/c/test_*.c))
C_TEST_BINS += $(patsubst tests/c/%.c,$(BUILD)/tests/%,$(C_TEST_SRC))
TEST_CFLAGS := -std=c99 -Wall -Wextra -Wpedantic -Werror -g -O1 -I$(SG_INC) -Itests/c

$(BUILD)/tests/%: tests/c/%.c $(SG_LIB)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $(DEPFLAGS) $< $(SG_LIB) -lm -o $@

# test_model_file tests the file helper, so it links its archive too.
$(BUILD)/tests/test_model_file: tests/c/test_model_file.c $(SG_FILE_LIB) $(SG_LIB)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $(DEPFLAGS) $< $(SG_FILE_LIB) $(SG_LIB) -lm -o $@

# The same tests built with AddressSanitizer and UndefinedBehaviorSanitizer over the library's
# own sources (not the optimised archive), so the library code itself is instrumented.
SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
.PHONY: test-sanitizers
test-sanitizers:
	@mkdir -p $(BUILD)/san
	@set -e; for t in $(C_TEST_SRC); do \
	  n=$$(basename $$t .c); \
	  $(CC) $(TEST_CFLAGS) -Ilibsubgoal/src $(SAN_FLAGS) $$t $(SG_SRC) $(SG_FILE_SRC) -lm \
	    -o $(BUILD)/san/$$n; \
	  echo "== $(BUILD)/san/$$n (ASan+UBSan)"; ASAN_OPTIONS=detect_leaks=1 $(BUILD)/san/$$n; done

# The library must build warning-free with clang too.
.PHONY: test-clang
test-clang:
	@mkdir -p $(BUILD)/clang
	@set -e; for s in $(SG_SRC) $(SG_FILE_SRC); do clang $(WARN) -O2 -I$(SG_INC) -Ilibsubgoal/src -c $$s \
	  -o $(BUILD)/clang/$$(basename $$s .c).o; done; echo "test-clang: libsubgoal builds with clang"

# Install into a scratch prefix, then build the firmware example (examples/firmware/) as a
# firmware project would: its own Makefile, pkg-config, the installed headers and archives. Run
# it on the committed soccer tables, and once with the two tables swapped, which must fail with
# SG_E_MODEL_TYPE (each table is checked against the action type it is attached to).
TI := $(abspath $(BUILD)/install-test)
.PHONY: test-install
test-install:
	@rm -rf $(TI) && mkdir -p $(TI)
	@$(MAKE) --no-print-directory -s install PREFIX=$(TI)/prefix >/dev/null
	@PKG_CONFIG_PATH=$(TI)/prefix/lib/pkgconfig $(MAKE) --no-print-directory -s -C examples/firmware \
	  CC="$(CC)" OUT=$(TI)/firmware
	@$(TI)/firmware models/soccer-goto_pose.sgmt models/soccer-dribble_ball.sgmt
	@if $(TI)/firmware models/soccer-dribble_ball.sgmt models/soccer-goto_pose.sgmt \
	    >/dev/null 2>$(TI)/swapped.err; then \
	  echo "test-install: the swapped tables were accepted"; exit 1; fi; \
	grep -q SG_E_MODEL_TYPE $(TI)/swapped.err || { cat $(TI)/swapped.err; exit 1; }; \
	echo "test-install: swapped tables refused: $$(cat $(TI)/swapped.err)"

# libFuzzer on sg_model_view + predict, seeded with valid tables written by the Python exporter.
FUZZ_SECONDS ?= 20
FUZZ_SAN := -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
.PHONY: fuzz-model
FUZZ_STEPS += fuzz-model
fuzz-model:
	@mkdir -p $(BUILD)/fuzz $(BUILD)/fuzz/corpus-model
	clang -std=c99 -g -O1 $(FUZZ_SAN) -I$(SG_INC) -Ilibsubgoal/src tests/fuzz/fuzz_model.c $(SG_SRC) \
	  -lm -o $(BUILD)/fuzz/fuzz_model
	$(PY) tests/fuzz/make_seeds.py $(BUILD)/fuzz/corpus-model
	$(BUILD)/fuzz/fuzz_model -max_total_time=$(FUZZ_SECONDS) -timeout=10 -max_len=8192 \
	  -artifact_prefix=$(BUILD)/fuzz/ $(BUILD)/fuzz/corpus-model

# The same target with -DFUZZ_FIX_CRC: it writes the right CRC into every input first, so the
# fuzzer gets past the checksum into the structural validation (issue 11). Its own corpus.
.PHONY: fuzz-model-crc
FUZZ_STEPS += fuzz-model-crc
fuzz-model-crc:
	@mkdir -p $(BUILD)/fuzz $(BUILD)/fuzz/corpus-model-crc
	clang -std=c99 -g -O1 $(FUZZ_SAN) -DFUZZ_FIX_CRC -I$(SG_INC) -Ilibsubgoal/src \
	  tests/fuzz/fuzz_model.c $(SG_SRC) -lm -o $(BUILD)/fuzz/fuzz_model_crc
	$(PY) tests/fuzz/make_seeds.py $(BUILD)/fuzz/corpus-model-crc
	$(BUILD)/fuzz/fuzz_model_crc -max_total_time=$(FUZZ_SECONDS) -timeout=10 -max_len=8192 \
	  -artifact_prefix=$(BUILD)/fuzz/model-crc- $(BUILD)/fuzz/corpus-model-crc

# libFuzzer on the executive's step function: fixed small chains of built-in types fed random
# reports (steps, outcomes, durations, states) from the input; invariants in the target.
.PHONY: fuzz-executive
FUZZ_STEPS += fuzz-executive
fuzz-executive:
	@mkdir -p $(BUILD)/fuzz $(BUILD)/fuzz/corpus-executive
	clang -std=c99 -g -O1 $(FUZZ_SAN) -I$(SG_INC) -Ilibsubgoal/src tests/fuzz/fuzz_executive.c \
	  $(SG_SRC) -lm -o $(BUILD)/fuzz/fuzz_executive
	$(PY) tests/fuzz/make_executive_seeds.py $(BUILD)/fuzz/corpus-executive
	$(BUILD)/fuzz/fuzz_executive -max_total_time=$(FUZZ_SECONDS) -timeout=10 -max_len=2048 \
	  -artifact_prefix=$(BUILD)/fuzz/executive- $(BUILD)/fuzz/corpus-executive

# make bench: core timings (build/bench/core.json), built optimised.
BENCH_STEPS += bench-core
.PHONY: bench-core
bench-core: $(SG_SRC)
	@mkdir -p $(BUILD)/bench-bin
	$(CC) -std=c99 -O2 -I$(SG_INC) -Ilibsubgoal/src tests/bench/bench_core.c $(SG_SRC) -lm -o $(BUILD)/bench-bin/bench_core
	$(PY) tests/bench/make_core_tables.py $(BUILD)/bench-bin/t6.sgmt $(BUILD)/bench-bin/t5.sgmt
	$(BUILD)/bench-bin/bench_core $(BUILD)/bench-bin/t6.sgmt $(BUILD)/bench-bin/t5.sgmt $(BUILD)/bench/core.json
include tests/refine.mk

# make bench: one executive step (bind the measured state + re-refine the rest) on the soccer
# and kitchen chains with the committed models (build/bench/executive.json), built optimised.
BENCH_STEPS += bench-executive
.PHONY: bench-executive
bench-executive: $(SG_SRC)
	@mkdir -p $(BUILD)/bench-bin $(BUILD)/bench
	$(CC) -std=c99 -Wall -Wextra -Wpedantic -Werror -O2 -I$(SG_INC) -Ilibsubgoal/src \
	  tests/bench/bench_executive.c $(SG_SRC) -lm -o $(BUILD)/bench-bin/bench_executive
	$(BUILD)/bench-bin/bench_executive models $(BUILD)/bench/executive.json

# Mutation testing of the C code (issue 18): make mutate-c (tests/mutation/README.md).
include tests/mutation/c.mk
