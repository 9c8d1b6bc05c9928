"""Option choices and defaults that live in modules too heavy to import for `subgoal --help`
(the cffi library, numpy, the learner): they are read the first time argparse checks a value or
formats the command's own help, so only the command that is run pays for its imports."""

from __future__ import annotations

import importlib
from typing import Any, Callable, Iterator, Sequence


def _attribute(path: str) -> Any:
    module, _, name = path.rpartition(".")
    return getattr(importlib.import_module(module), name)


class LazyChoices(Sequence[str]):
    """The names of `module.attribute`: a sequence, the keys of a mapping, or what a function of
    no arguments returns. Give the option a `metavar`: without one argparse lists the choices
    when the parser is built. str() joins them, for %(choices)s in help texts (or %(name)s
    after setting `action.name = LazyChoices(...)`: argparse offers an action's attributes)."""

    def __init__(self, path: str) -> None:
        self._path = path
        self._values: tuple[str, ...] | None = None

    def _get(self) -> tuple[str, ...]:
        if self._values is None:
            found = _attribute(self._path)
            self._values = tuple(str(v) for v in (found() if callable(found) else found))
        return self._values

    def __getitem__(self, index):  # type: ignore[no-untyped-def, override]
        return self._get()[index]

    def __len__(self) -> int:
        return len(self._get())

    def __iter__(self) -> Iterator[str]:
        return iter(self._get())

    def __contains__(self, value: object) -> bool:
        return value in self._get()

    def __str__(self) -> str:  # for %(name)s in help texts
        return ", ".join(self._get())


class LazyDefault:
    """A default computed on first use; str() for %(default)s in help, `resolve` in run code."""

    def __init__(self, compute: Callable[[], Any]) -> None:
        self._compute = compute
        self._value: Any = None
        self._done = False

    def value(self) -> Any:
        if not self._done:
            self._value, self._done = self._compute(), True
        return self._value

    def __str__(self) -> str:
        return f"{self.value():g}" if isinstance(self.value(), float) else str(self.value())


def resolve(value: Any) -> Any:
    """An option's value: a LazyDefault's computed value, anything else unchanged."""
    return value.value() if isinstance(value, LazyDefault) else value


def attribute_default(path: str) -> LazyDefault:
    return LazyDefault(lambda: _attribute(path))

