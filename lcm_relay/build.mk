# sg_lcm_relay: the seeded LCM fault-injection relay between udpm networks (lcm_relay/README.md,
# tests/python/test_lcm_relay.py). Only liblcm and libc/libm, never libsubgoal: it builds and runs
# whatever state the library is in. Its files (relay.h lists them) are compiled one by one: each
# object gets its own dependency file.
RELAY_BIN := $(BUILD)/bin/sg_lcm_relay
RELAY_CFLAGS := $(WARN) $(OPT)
RELAY_OBJ := $(patsubst %.c,$(BUILD)/obj/%.o,$(sort $(wildcard lcm_relay/*.c)))
BUILD_TARGETS += $(RELAY_BIN)

$(BUILD)/obj/lcm_relay/%.o: lcm_relay/%.c lcm_relay/build.mk
	@mkdir -p $(@D)
	$(CC) $(RELAY_CFLAGS) $$(pkg-config --cflags lcm) $(DEPFLAGS) -c $< -o $@

$(RELAY_BIN): $(RELAY_OBJ)
	@mkdir -p $(@D)
	$(CC) $(RELAY_OBJ) $$(pkg-config --libs lcm) -lm -o $@

# make bench: the LCM loop through the relay with loss, duplication, delay and reordering
# (tests/bench/bench_lcm_faults.py; lcm_chain_success_loss10/_dup30, lcm_wrong_answers).
BENCH_STEPS += bench-lcm-faults
.PHONY: bench-lcm-faults
bench-lcm-faults: $(RELAY_BIN) $(BUILD)/bin/sg_controller $(BUILD)/bin/sim_ode $(SG_SO) $(BUILD)/lib/libsim_ode.so
	@mkdir -p $(BUILD)/bench
	$(PY) tests/bench/bench_lcm_faults.py $(BUILD)/bench/lcm_faults.json
