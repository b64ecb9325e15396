"""The kinds of value a setting can take: what a scenario key accepts, and the one-line reason when not.

``read(value, context)`` returns the value converted (tuples, floats, paths) or raises
:class:`Invalid` with the reason in the file's own units ("expected 3 numbers in [0.025, 0.1] m,
got [0.5, 0.05]", "did you mean 'cylinder'?"); ``allowed()`` is the key table's "allowed" text.
``context`` holds what a kind needs to know from elsewhere in the file (``folder``: the scenario's
folder; ``bins``: the bin names).

Why kinds of our own rather than a schema library (jsonschema, pydantic): the messages.  Each
problem is one line naming the key path, the value (shortened) and the reason, and every problem of
a file is reported at once, which those libraries' messages do not give without as much code again.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

from cell.errors import shown


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()


# -- kinds of value -----------------------------------------------------------------------------------------------
class Kind:
    """What a key's value must be.  ``read`` returns the converted value, or raises :class:`Invalid`
    with the reason; ``allowed`` is the key table's "allowed" text."""

    def read(self, value: Any, context: Mapping[str, Any]) -> Any:
        raise NotImplementedError

    def allowed(self) -> str:
        return ""


class Invalid(Exception):
    """A value the kind refuses; the message is the reason (it quotes the value through ``shown``)."""


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def suggest(word: Any, options: Iterable[str]) -> str:
    """" (did you mean 'x'?)" for the option closest to ``word``, else the list of options."""
    options = list(options)
    close = difflib.get_close_matches(word, options, n=1, cutoff=0.6) if isinstance(word, str) and len(
        word) <= 100 else []
    return f" (did you mean {close[0]!r}?)" if close else f" (expected one of: {', '.join(options)})"


@dataclass(frozen=True)
class Text(Kind):
    """Text (non-blank unless ``allow_empty``); ``what`` is the key table's "allowed" text."""

    allow_empty: bool = False
    what: str = "text"

    def read(self, value: Any, context: Mapping[str, Any]) -> str:
        if not isinstance(value, str) or not (value.strip() or self.allow_empty):
            raise Invalid(f"expected text, got {shown(value)}")
        return value

    def allowed(self) -> str:
        return self.what


@dataclass(frozen=True)
class Whole(Kind):
    lo: int
    hi: int

    def read(self, value: Any, context: Mapping[str, Any]) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or not self.lo <= value <= self.hi:
            raise Invalid(f"expected a whole number in [{self.lo}, {self.hi}], got {shown(value)}")
        return value

    def allowed(self) -> str:
        return f"{self.lo} … {self.hi}"


@dataclass(frozen=True)
class Number(Kind):
    lo: float
    hi: float
    unit: str = ""
    lo_open: bool = False
    hi_open: bool = False

    def interval(self) -> str:
        return f"{'(' if self.lo_open else '['}{self.lo:g}, {self.hi:g}{')' if self.hi_open else ']'}"

    def read(self, value: Any, context: Mapping[str, Any]) -> float:
        inside = _is_number(value) and (self.lo < value if self.lo_open else self.lo <= value) and (
            value < self.hi if self.hi_open else value <= self.hi)
        if not inside:
            raise Invalid(f"expected a number in {self.interval()}{self.unit}, got {shown(value)}")
        return float(value)

    def allowed(self) -> str:
        return f"{self.interval()}{self.unit}"


@dataclass(frozen=True)
class Numbers(Kind):
    """A list of ``counts`` (one of) numbers, each in [lo, hi] (None: any finite number)."""

    counts: tuple[int, ...]
    lo: float | None = None
    hi: float | None = None
    unit: str = " m"

    def read(self, value: Any, context: Mapping[str, Any]) -> tuple[float, ...]:
        bounded = self.lo is not None and self.hi is not None
        if not (isinstance(value, list) and len(value) in self.counts and all(
                _is_number(v) and (not bounded or self.lo <= v <= self.hi) for v in value)):
            count = " or ".join(str(n) for n in self.counts)
            where = f" in [{self.lo:g}, {self.hi:g}]{self.unit}" if bounded else f" ({self.unit.strip()})"
            raise Invalid(f"expected {count} numbers{where}, got {shown(value)}")
        return tuple(float(v) for v in value)

    def allowed(self) -> str:
        count = " or ".join(str(n) for n in self.counts)
        bounded = f", each {self.lo:g} … {self.hi:g}" if self.lo is not None and self.hi is not None else ""
        return f"{count} numbers{bounded}"


@dataclass(frozen=True)
class Span(Kind):
    """A [low, high] range inside [lo, hi]."""

    lo: float
    hi: float
    unit: str = " m"

    def read(self, value: Any, context: Mapping[str, Any]) -> tuple[float, float]:
        low, high = Numbers((2,), self.lo, self.hi, self.unit).read(value, context)
        if low > high:
            raise Invalid(f"the low end {low:g} is above the high end {high:g}")
        return low, high

    def allowed(self) -> str:
        return f"[low, high] within {self.lo:g} … {self.hi:g}"


@dataclass(frozen=True)
class OneOf(Kind):
    """One of ``options``, of ``context[options_from]`` (names known only while reading, e.g. bins),
    or of ``options_of()`` (names a registry knows when the value is read, e.g. the backends)."""

    what: str
    options: tuple[str, ...] = ()
    options_from: str = ""
    options_of: Callable[[], Iterable[str]] | None = None

    def choices(self, context: Mapping[str, Any]) -> tuple[str, ...]:
        if self.options_of is not None:
            return tuple(self.options_of())
        return tuple(context.get(self.options_from, ())) if self.options_from else self.options

    def read(self, value: Any, context: Mapping[str, Any]) -> str:
        options = self.choices(context)
        if not isinstance(value, str) or value not in options:
            raise Invalid(f"unknown {self.what} {shown(value)}{suggest(value, options)}")
        return value

    def allowed(self) -> str:
        options = tuple(self.options_of()) if self.options_of is not None else self.options
        return ", ".join(f"`{o}`" for o in options) if options else f"a {self.what}'s name"


@dataclass(frozen=True)
class ListOf(Kind):
    """A non-empty list of ``options``."""

    what: str
    options: tuple[str, ...]

    def read(self, value: Any, context: Mapping[str, Any]) -> tuple[str, ...]:
        if not isinstance(value, list) or not value:
            raise Invalid(f"expected a list of {self.what}s ({', '.join(self.options)}), got {shown(value)}")
        unknown = [v for v in value if not isinstance(v, str) or v not in self.options]
        if unknown:
            raise Invalid(f"unknown {self.what} {shown(unknown[0])}{suggest(unknown[0], self.options)}")
        return tuple(value)

    def allowed(self) -> str:
        return "a list of " + ", ".join(f"`{o}`" for o in self.options)


@dataclass(frozen=True)
class FreeMapping(Kind):
    """A mapping of text keys to values of ``values`` (None: any YAML value), returned read-only."""

    values: Kind | None = None
    what: str = "settings"

    def read(self, value: Any, context: Mapping[str, Any]) -> Mapping[str, Any]:
        if not isinstance(value, dict):
            raise Invalid(f"expected a mapping of {self.what}, got {shown(value)}")
        out = {}
        for key, item in value.items():
            if not isinstance(key, str):
                raise Invalid(f"expected text keys, got {shown(key)}")
            if self.values is not None:
                try:
                    item = self.values.read(item, context)
                except Invalid as error:
                    raise Invalid(f"{shown(key)}: {error}") from None
            out[key] = item
        return MappingProxyType(out)

    def allowed(self) -> str:
        return f"a mapping of {self.what}"


@dataclass(frozen=True)
class FilePath(Kind):
    """A path to an existing file; relative paths are relative to ``context['folder']`` (the scenario's)."""

    def read(self, value: Any, context: Mapping[str, Any]) -> Path:
        if not isinstance(value, str) or not value.strip():
            raise Invalid(f"expected a file path, got {shown(value)}")
        path = Path(value).expanduser()
        if not path.is_absolute():
            path = Path(context.get("folder", ".")) / path
        if not path.is_file():
            raise Invalid(f"no file {shown(value)} (looked for {shown(str(path), 160)}; paths are relative to the "
                          "scenario file)")
        return path

    def allowed(self) -> str:
        return "a file path, relative to the scenario file; the file must exist"


@dataclass(frozen=True)
class Section(Kind):
    """A mapping whose keys are the table's keys below this one."""

    def allowed(self) -> str:
        return "a mapping"


@dataclass(frozen=True)
class Items(Kind):
    """A list of mappings whose keys are the table's ``path[].key`` entries."""

    def allowed(self) -> str:
        return "a list of mappings"


@dataclass(frozen=True)
class Flag(Kind):
    """True or false."""

    def read(self, value: Any, context: Mapping[str, Any]) -> bool:
        if not isinstance(value, bool):
            raise Invalid(f"give true or false, got {shown(value)}")
        return value

    def allowed(self) -> str:
        return "true, false"
