"""Exceptions that carry libsubgoal's status codes and messages, and the CLI's usage errors."""

from __future__ import annotations


class SubgoalError(Exception):
    """A libsubgoal call failed: `code` is the sg_status value, `name` its symbol."""

    def __init__(self, code: int, name: str, message: str, context: str = "") -> None:
        self.code = code
        self.name = name
        self.message = message
        self.context = context
        text = f"{name}: {message}"
        super().__init__(f"{context}: {text}" if context else text)


class UsageError(ValueError):
    """A value a user gave on the command line is wrong; the message names the option, the
    value and what is allowed (subgoal.cli prints it as one line)."""


def require_at_least(minimum: int, **options: int | None) -> None:
    """Each given option (name with _ for -) is at least `minimum` (None: not given)."""
    for name, value in options.items():
        if value is not None and value < minimum:
            raise UsageError(f"--{name.replace('_', '-')} {value}: must be >= {minimum}")
