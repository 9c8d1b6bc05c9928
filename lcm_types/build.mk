# lcm_types: the LCM message definitions and their generated code (checked in).
#   make lcm-gen       regenerate libsubgoal/src/lcm/*.c, libsubgoal/include/subgoal/lcm/*.h and
#                      harness/subgoal/core/lcm_msgs/*.py from lcm_types/*.lcm (lcm_types/generate.py)
#   make lcm-gen-check fail if the checked-in code is stale (also a pytest test)
# The generated C is compiled into libsubgoal through libsubgoal/src/lcm_types.c (one translation
# unit that relaxes two warnings for generated code only), so libsubgoal/build.mk needs no change.
LCM_DEFS := $(sort $(wildcard lcm_types/*.lcm))

.PHONY: lcm-gen lcm-gen-check install-lcm-headers
lcm-gen:
	$(PY) lcm_types/generate.py

lcm-gen-check:
	$(PY) lcm_types/generate.py --check

# The public message header includes the generated headers, so they are installed with it.
install: install-lcm-headers
install-lcm-headers:
	install -d $(DESTDIR)$(PREFIX)/include/subgoal/lcm
	install -m 644 $(SG_INC)/subgoal/lcm/*.h $(DESTDIR)$(PREFIX)/include/subgoal/lcm/

# libFuzzer on the decode + check + build path of chain_request_t, seeded with valid requests
# encoded by the Python side (tests/fuzz/make_chain_request_seeds.py).
.PHONY: fuzz-chain-request
FUZZ_STEPS += fuzz-chain-request
fuzz-chain-request:
	@mkdir -p $(BUILD)/fuzz $(BUILD)/fuzz/corpus-chain-request
	clang -std=c99 -g -O1 $(FUZZ_SAN) -I$(SG_INC) -Ilibsubgoal/src tests/fuzz/fuzz_chain_request.c \
	  $(SG_SRC) -lm -o $(BUILD)/fuzz/fuzz_chain_request
	$(PY) tests/fuzz/make_chain_request_seeds.py $(BUILD)/fuzz/corpus-chain-request
	$(BUILD)/fuzz/fuzz_chain_request -max_total_time=$(FUZZ_SECONDS) -timeout=10 -max_len=16384 \
	  -artifact_prefix=$(BUILD)/fuzz/ $(BUILD)/fuzz/corpus-chain-request

# make bench: the message layer's share of the loop overhead (tests/bench/bench_messages.c).
.PHONY: bench-messages
BENCH_STEPS += bench-messages
bench-messages: $(SG_LIB)
	@mkdir -p $(BUILD)/bench-bin $(BUILD)/bench
	$(CC) -std=c99 -Wall -Wextra -Wpedantic -Werror -O2 -I$(SG_INC) tests/bench/bench_messages.c \
	  $(SG_LIB) -lm -o $(BUILD)/bench-bin/bench_messages
	$(BUILD)/bench-bin/bench_messages $(BUILD)/bench/messages.json
