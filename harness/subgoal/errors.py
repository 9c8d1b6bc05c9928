"""Exceptions that carry libsubgoal's status codes and messages."""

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
