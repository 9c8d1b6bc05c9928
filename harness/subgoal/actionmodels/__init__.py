"""Learned action models: babbling in rounds until the held-out error stabilises, fitting an M5'
model tree (subgoal.learn), writing models/<world>-<action>.sgmt with a JSON sidecar, and the
paper's Table I (docs/models.md)."""

from subgoal.actionmodels.specs import MODEL_SPECS, PAPER_TABLE1, ModelSpec, spec_for

__all__ = ["MODEL_SPECS", "PAPER_TABLE1", "ModelSpec", "spec_for"]
