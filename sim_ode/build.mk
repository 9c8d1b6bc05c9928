# sim_ode: the ODE simulator (C API in sim_ode/include/sim_ode/sim.h, docs/sim.md).
#   build/lib/libsim_ode.so  for the harness (cffi); self-contained: includes the libsubgoal objects
#                            it needs (catalogue geometry), links ODE via pkg-config
#   build/lib/libsim_ode.a   for the LCM node and C programs (link with libsubgoal.a, ODE, libm)
SIM_INC     := sim_ode/include
SIM_SRC     := $(sort $(wildcard sim_ode/src/*.c))
SIM_ODE_CF  := $(shell pkg-config --cflags ode 2>/dev/null)
SIM_ODE_LIBS:= $(shell pkg-config --libs ode 2>/dev/null || echo -lode) -lccd -lm
SIM_CFLAGS  := $(WARN) $(OPT) -I$(SIM_INC) -I$(SG_INC) -Isim_ode/src $(SIM_ODE_CF)
SIM_OBJ     := $(patsubst %.c,$(BUILD)/obj/%.o,$(SIM_SRC))
SIM_PIC_OBJ := $(patsubst %.c,$(BUILD)/obj-pic/%.o,$(SIM_SRC))
SIM_LIB     := $(BUILD)/lib/libsim_ode.a
SIM_SO      := $(BUILD)/lib/libsim_ode.so

BUILD_TARGETS += $(SIM_LIB) $(SIM_SO)

$(BUILD)/obj/sim_ode/%.o: sim_ode/%.c
	@mkdir -p $(@D)
	$(CC) $(SIM_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(BUILD)/obj-pic/sim_ode/%.o: sim_ode/%.c
	@mkdir -p $(@D)
	$(CC) $(SIM_CFLAGS) -fPIC $(DEPFLAGS) -c $< -o $@

$(SIM_LIB): $(SIM_OBJ)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(SIM_SO): $(SIM_PIC_OBJ) $(SG_PIC_OBJ)
	@mkdir -p $(@D)
	$(CC) -shared -o $@ $^ $(SIM_ODE_LIBS) -Wl,--no-undefined

# C tests of the simulator (they need ODE, so they live here, not in tests/c).
SIM_TEST_SRC := $(sort $(wildcard sim_ode/tests/test_*.c))
SIM_TEST_BINS := $(patsubst sim_ode/tests/%.c,$(BUILD)/tests/sim/%,$(SIM_TEST_SRC))
C_TEST_BINS += $(SIM_TEST_BINS)

$(BUILD)/tests/sim/%: sim_ode/tests/%.c $(SIM_LIB) $(SG_LIB)
	@mkdir -p $(@D)
	$(CC) $(SIM_CFLAGS) -Itests/c $(DEPFLAGS) $< $(SIM_LIB) $(SG_LIB) $(SIM_ODE_LIBS) -o $@

# The same tests built with ASan + UBSan over the simulator's and libsubgoal's sources.
SIM_SAN_BINS := $(patsubst sim_ode/tests/%.c,$(BUILD)/tests/sim-san/%,$(SIM_TEST_SRC))
C_TEST_BINS += $(SIM_SAN_BINS)

$(BUILD)/tests/sim-san/%: sim_ode/tests/%.c $(SIM_SRC) $(SG_SRC)
	@mkdir -p $(@D)
	$(CC) $(SIM_CFLAGS) -O1 -Itests/c -Ilibsubgoal/src $(SAN_FLAGS) $< $(SIM_SRC) $(SG_SRC) \
	  $(SIM_ODE_LIBS) -o $@

# Bench: real-time factors during typical actions (one core) and babbling throughput (2 cores).
BENCH_STEPS += bench-sim
.PHONY: bench-sim
bench-sim: $(SIM_SO)
	@mkdir -p $(BUILD)/bench
	$(PY) tests/bench/bench_sim.py $(BUILD)/bench/sim.json

# The LCM node (sim_ode/node/): executes subgoal action requests; links liblcm (pkg-config lcm).
# Its files are compiled one by one (each object gets its own dependency file).
SIM_NODE_BIN := $(BUILD)/bin/sim_ode
SIM_NODE_OBJ := $(patsubst %.c,$(BUILD)/obj/%.o,$(sort $(wildcard sim_ode/node/*.c)))
BUILD_TARGETS += $(SIM_NODE_BIN)

$(BUILD)/obj/sim_ode/node/%.o: sim_ode/node/%.c
	@mkdir -p $(@D)
	$(CC) $(SIM_CFLAGS) $$(pkg-config --cflags lcm) $(DEPFLAGS) -c $< -o $@

$(SIM_NODE_BIN): $(SIM_NODE_OBJ) $(SIM_LIB) $(SG_LIB)
	@mkdir -p $(@D)
	$(CC) $(SIM_NODE_OBJ) $(SIM_LIB) $(SG_LIB) $$(pkg-config --libs lcm) $(SIM_ODE_LIBS) -o $@
