# Harness parts with make rules of their own.

# Planning: time of plan_chain per scenario (pyperplan process vs our links + instantiation).
.PHONY: bench-planning
BENCH_STEPS += bench-planning
bench-planning: build
	@mkdir -p $(BUILD)/bench
	@$(PY) tests/bench/bench_planning.py $(BUILD)/bench/planning.json

# Execution: wall time of an episode (plan + refine at every action + simulate) and sg_refine per
# action in the receding-horizon loop, greedy and refined side by side.
.PHONY: bench-execute
BENCH_STEPS += bench-execute
bench-execute: build
	@mkdir -p $(BUILD)/bench
	@$(PY) tests/bench/bench_execute.py $(BUILD)/bench/execute.json

# The cffi declarations of libsubgoal, libsim_ode and the shim, generated from their public headers
# (harness/subgoal/core/_native/generate.py; a test fails when cdef.py is stale).
.PHONY: cdef-gen cdef-check
cdef-gen:
	$(PY) harness/subgoal/core/_native/generate.py

cdef-check:
	$(PY) harness/subgoal/core/_native/generate.py --check

# The CLI as a whole process: `subgoal --help` (start-up) and `subgoal fit-tree` on a fixed
# 3000 x 5 CSV, with WEKA M5P's command line beside it when java and WEKA are there.
.PHONY: bench-cli
BENCH_STEPS += bench-cli
bench-cli: build
	@mkdir -p $(BUILD)/bench
	@$(PY) tests/bench/bench_cli.py $(BUILD)/bench/cli.json
