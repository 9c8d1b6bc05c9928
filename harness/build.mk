# Harness parts with make rules of their own.

# Planning: time of plan_chain per scenario (pyperplan process vs our links + instantiation).
.PHONY: bench-planning
BENCH_STEPS += bench-planning
bench-planning: build
	@mkdir -p $(BUILD)/bench
	@$(PY) -m subgoal.planning.bench $(BUILD)/bench/planning.json
