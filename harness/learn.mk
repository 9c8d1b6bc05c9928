# The learner's bench step (included from libsubgoal/shim/build.mk): fit time and test MAE of
# the M5' learner next to WEKA M5P's on the fixtures of tests/fixtures/weka and on data
# babbled in the simulator at bench time (all six actions of the experiments).
.PHONY: bench-learn
BENCH_STEPS += bench-learn
bench-learn: $(SHIM_SO) $(SG_SO)
	@mkdir -p $(BUILD)/bench
	$(PY) tests/bench/bench_learn.py $(BUILD)/bench/learn.json
