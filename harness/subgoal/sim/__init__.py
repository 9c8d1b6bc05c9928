"""The ODE simulator (libsim_ode) from Python: `World`, episode generators and plots.

See docs/sim.md for the worlds' dimensions, limits, noise and failure reasons."""

from subgoal.sim.world import WORLDS, Cup, Result, SimError, SimParamError, State, Table, World

__all__ = ["WORLDS", "Cup", "Result", "SimError", "SimParamError", "State", "Table", "World"]
