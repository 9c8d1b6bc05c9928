# Subgoal refinement (issue 3): make bench writes build/bench/refine.json (100 random 10-D
# problems; libsubgoal's modes side by side with scipy DE and pycma CMA-ES on the same cost
# function) and build/bench/refine_success.png.
BENCH_STEPS += bench-refine
.PHONY: bench-refine
bench-refine: $(SG_SO)
	@mkdir -p $(BUILD)/bench
	$(PY) tests/bench/bench_refine.py $(BUILD)/bench/refine.json
