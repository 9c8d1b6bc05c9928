# sg_controller: the onboard loop as a reference firmware program (libsubgoal/controller/,
# included from libsubgoal/build.mk). Links libsubgoal.a and liblcm (pkg-config lcm). Its files
# (controller.h lists them) are compiled one by one: each object gets its own dependency file.
SGC_BIN := $(BUILD)/bin/sg_controller
SGC_CFLAGS := $(WARN) $(OPT) -I$(SG_INC)
SGC_OBJ := $(patsubst %.c,$(BUILD)/obj/%.o,$(sort $(wildcard libsubgoal/controller/*.c)))
BUILD_TARGETS += $(SGC_BIN)

$(BUILD)/obj/libsubgoal/controller/%.o: libsubgoal/controller/%.c libsubgoal/controller/build.mk
	@mkdir -p $(@D)
	$(CC) $(SGC_CFLAGS) $$(pkg-config --cflags lcm) $(DEPFLAGS) -c $< -o $@

$(SGC_BIN): $(SGC_OBJ) $(SG_LIB)
	@mkdir -p $(@D)
	$(CC) $(SGC_OBJ) $(SG_LIB) $$(pkg-config --libs lcm) -lm -o $@

# The controller's own code never calls the allocator (liblcm and libc do, for their buffers and
# at startup): part of `make check-heap`.
.PHONY: check-heap-controller
check-heap: check-heap-controller
check-heap-controller: $(SGC_BIN)
	@bad=$$(nm -u $(SGC_BIN) | grep -wE 'malloc|calloc|realloc|free|aligned_alloc|posix_memalign|strdup' | sort -u); \
	if [ -n "$$bad" ]; then echo "check-heap: sg_controller references the heap: $$bad"; exit 1; fi; \
	echo "check-heap: sg_controller references no heap functions (liblcm's own aside)"

# make bench: lcm_loop_overhead_us over the full loop on udpm:// loopback in a private network
# namespace (tests/bench/bench_lcm_loop.py; needs root for unshare -n).
BENCH_STEPS += bench-lcm-loop
.PHONY: bench-lcm-loop
bench-lcm-loop: $(SGC_BIN) $(BUILD)/bin/sim_ode $(SG_SO) $(BUILD)/lib/libsim_ode.so
	@mkdir -p $(BUILD)/bench
	$(PY) tests/bench/bench_lcm_loop.py $(BUILD)/bench/lcm_loop.json

# The loop, fault and sim node tests again with sg_controller, the sim_ode node and the fault
# relay built with ASan + UBSan over all their sources (fault injection must not touch memory it
# should not); part of test-sanitizers.
LOOP_SAN := $(BUILD)/loop-san
LOOP_SAN_FLAGS := $(SAN_FLAGS) -g -O1 -Ilibsubgoal/src $$(pkg-config --cflags lcm)
.PHONY: test-loop-sanitizers
test-sanitizers: test-loop-sanitizers
test-loop-sanitizers: $(SG_SO) $(BUILD)/lib/libsim_ode.so
	@mkdir -p $(LOOP_SAN)/bin && ln -sfn $(abspath $(BUILD)/lib) $(LOOP_SAN)/lib
	@$(CC) $(WARN) $(LOOP_SAN_FLAGS) -I$(SG_INC) libsubgoal/controller/*.c $(SG_SRC) \
	  $$(pkg-config --libs lcm) -lm -o $(LOOP_SAN)/bin/sg_controller
	@$(CC) $(WARN) $(LOOP_SAN_FLAGS) -Isim_ode/include -I$(SG_INC) -Isim_ode/src sim_ode/node/*.c \
	  sim_ode/src/*.c $(SG_SRC) $$(pkg-config --libs lcm) $(SIM_ODE_LIBS) -o $(LOOP_SAN)/bin/sim_ode
	@$(CC) $(WARN) $(LOOP_SAN_FLAGS) lcm_relay/*.c $$(pkg-config --libs lcm) -lm \
	  -o $(LOOP_SAN)/bin/sg_lcm_relay
	@echo "== LCM loop, fault and sim node tests with ASan+UBSan builds of sg_controller, sim_ode and the relay"
	@ASAN_OPTIONS=detect_leaks=0 SUBGOAL_BUILD=$(abspath $(LOOP_SAN)) \
	  bash mk/run-pytest.sh $(PY) -k "test_lcm_loop or test_lcm_faults or test_sim_node"
