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
