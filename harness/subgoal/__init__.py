"""subgoal: the host-side harness of the subgoal system (bindings, learning, planning, experiments).

The onboard library is C (libsubgoal); this package reaches it through cffi (subgoal.core._native).
"""

__version__ = "0.1.0"
