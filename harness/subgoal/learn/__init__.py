"""Learning action models: an M5' model-tree learner (least squares in the Eigen shim), export
to .sgmt tables, CSV data tools and import of WEKA M5P models."""

from subgoal.learn._grow import TreeNode
from subgoal.learn.m5 import (ModelTreeRegressor, estimated_error, fit_from_arrays,
                              learning_curve, mae)

__all__ = ["ModelTreeRegressor", "TreeNode", "estimated_error", "fit_from_arrays",
           "learning_curve", "mae"]
