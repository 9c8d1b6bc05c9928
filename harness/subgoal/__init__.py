"""subgoal: the host-side harness of the subgoal system (bindings, learning, planning, experiments).

The onboard library is C (libsubgoal); this package reaches it through cffi (subgoal.core._native).
"""



def __getattr__(name: str) -> str:
    """`subgoal.__version__`: the installed package's version; harness/pyproject.toml is its one
    place (read from the package metadata on first use, not at every import)."""
    if name == "__version__":
        from importlib.metadata import version

        return version("subgoal")
    raise AttributeError(f"module 'subgoal' has no attribute {name!r}")
