# Mutation testing of the C code (issue 18; tests/mutation/README.md), included from tests/build.mk:
# the rule lives next to its mutant set and runner, and tests/ is the part that owns the tests.
#   make mutate-c   the pinned mutants of tests/mutation/c_mutants.json, one at a time, each built
#                   and tested in a copy of the repository (build/mutate/c/), never in the working
#                   tree; reports build/reports/mutation.{md,json}. About 45 min on 2 cores, so not
#                   part of `make test`. MUTATE_C_ARGS passes options (--part P, --only ID..., --jobs N).
#   make mutate     every mutation run of the project: mutate-c, then mutate-py (MUTATE_PY_ARGS)
# The kill-test targets below are what the runner calls inside its copies (C tests of one part,
# built with the warning contract, without rebuilding the other part's tests).
MUTATE_LIB_BINS := $(patsubst tests/c/%.c,$(BUILD)/tests/%,$(C_TEST_SRC))
# The simulator's tests also under ASan + UBSan, as test-c builds them, but from one object per
# source (compiled with the same flags), so that a mutant recompiles one file, not all of them.
MUTATE_SAN_DIR := $(BUILD)/mutate-san
MUTATE_SAN_OBJ := $(patsubst %.c,$(MUTATE_SAN_DIR)/%.o,$(SIM_SRC) $(SG_SRC))
MUTATE_SAN_CFLAGS = $(SIM_CFLAGS) -O1 -Itests/c -Ilibsubgoal/src $(SAN_FLAGS)
MUTATE_SIM_BINS := $(SIM_TEST_BINS) $(patsubst sim_ode/tests/%.c,$(MUTATE_SAN_DIR)/%,$(SIM_TEST_SRC))

$(MUTATE_SAN_DIR)/%.o: %.c
	@mkdir -p $(@D)
	$(CC) $(MUTATE_SAN_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(MUTATE_SAN_DIR)/%: $(MUTATE_SAN_DIR)/sim_ode/tests/%.o $(MUTATE_SAN_OBJ)
	$(CC) $(MUTATE_SAN_CFLAGS) $< $(MUTATE_SAN_OBJ) $(SIM_ODE_LIBS) -o $@

.PHONY: mutate mutate-c mutate-py mutate-build-lib mutate-run-lib mutate-build-sim mutate-run-sim bench-mutation
mutate: mutate-c mutate-py

# The Python half: the harness's statistics, planning and learner (tests/mutation/python_mutants.json),
# against pytest in copies of the harness (build/mutate/py/); reports build/reports/mutation_python.*
mutate-py: setup build
	@$(PY) tests/mutation/run_python_mutants.py $(MUTATE_PY_ARGS)

mutate-c: setup
	@$(PY) tests/mutation/run_c_mutants.py $(MUTATE_C_ARGS)

mutate-build-lib: $(MUTATE_LIB_BINS)
mutate-run-lib: mutate-build-lib
	@set -e; for t in $(MUTATE_LIB_BINS); do echo "== $$t"; $$t; done

mutate-build-sim: $(MUTATE_SIM_BINS)
mutate-run-sim: mutate-build-sim
	@set -e; for t in $(MUTATE_SIM_BINS); do echo "== $$t"; $$t; done

# make bench: the last full `make mutate-c` run's kill rate and mutant count (never runs them).
BENCH_STEPS += bench-mutation
bench-mutation:
	@mkdir -p $(BUILD)/bench
	@$(PY) tests/mutation/bench_mutation.py $(BUILD)/reports $(BUILD)/bench/mutation.json
