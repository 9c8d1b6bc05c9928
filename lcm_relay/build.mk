# sg_lcm_relay: the seeded LCM fault-injection relay between udpm networks (lcm_relay/README.md,
# tests/python/test_lcm_relay.py). Only liblcm and libc/libm, never libsubgoal: it builds and runs
# whatever state the library is in.
RELAY_BIN := $(BUILD)/bin/sg_lcm_relay
BUILD_TARGETS += $(RELAY_BIN)

$(RELAY_BIN): lcm_relay/relay.c lcm_relay/build.mk
	@mkdir -p $(@D)
	$(CC) $(WARN) $(OPT) $$(pkg-config --cflags lcm) $(DEPFLAGS) $(filter %.c,$^) \
	  $$(pkg-config --libs lcm) -lm -o $@

