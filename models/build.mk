# Learned action models (issue 5). `make models` relearns every table in models/ from fresh
# babbling data with the fixed seeds and pinned learner settings of subgoal/learn/specs.py,
# byte for byte (docs/models.md, "Rebuilding the committed models"; about 7.5 min with
# MODEL_WORKERS=2); the worker count does not change the results (each episode depends only
# on its seed and index). Data: build/models-data/.
MODEL_KEYS := soccer-goto_pose soccer-dribble_ball kitchen-goto_pose_arm kitchen-grip \
              kitchen-put arm2-reach
MODEL_WORKERS ?= 2

.PHONY: models $(addprefix model-,$(MODEL_KEYS)) bench-models

models: build
	@$(MAKE) --no-print-directory $(addprefix model-,$(MODEL_KEYS))
	@ls -l $(addprefix models/,$(addsuffix .sgmt,$(MODEL_KEYS)))

# model-<world>-<action>: split the key at its first dash
$(addprefix model-,$(MODEL_KEYS)): model-%: build
	$(PY) -m subgoal.cli learn --world $(word 1,$(subst -, ,$*)) \
	    --action $(patsubst $(word 1,$(subst -, ,$*))-%,%,$*) --workers $(MODEL_WORKERS) --fresh

# MAE of every model on its Table I test set next to the paper's; babbling throughput; the
# rebuild of the cheapest model (tests/bench/bench_models.py OUT --all: all six); leaf jumps
BENCH_STEPS += bench-models
bench-models: build
	@mkdir -p $(BUILD)/bench
	$(PY) tests/bench/bench_models.py $(BUILD)/bench/models.json
