"""Declaring settings: a section of a file is a frozen dataclass whose fields say what each key is.

Each field is declared once, with what the key accepts (a :mod:`~cell.settings.kinds` kind), what
it means, and its default; from these declarations come the reader (:class:`cell.settings.reader.Node`),
the validation, the defaults and the key table (:mod:`cell.settings.table`)::

    @dataclass(frozen=True)
    class Limits:
        max_operations: int = setting(Whole(1, 10_000), "pushes + lifts before a run gives up", 60)

    @dataclass(frozen=True)
    class Top:
        limits: Limits = section(Limits, "when a run gives up")

- :func:`setting`: one key with a value (``key=`` when the file's key is not a Python name, e.g.
  ``class``);
- :func:`section`: a mapping of keys, another declared dataclass (``optional=True``: None when
  absent; otherwise an absent section reads as its defaults);
- :func:`items`: a list of mappings, each a declared dataclass;
- :func:`variant`: a mapping whose declaration depends on another key of the same section (the
  backend's settings depend on ``backend.kind``): ``choose(value_of_that_key)`` gives the dataclass,
  ``choices()`` every one, for the key table.

Paths in the table: ``a.b`` is key ``b`` of mapping ``a``; ``a[].b`` is key ``b`` of every mapping in
the list ``a``.  Units: lengths m, angles deg, masses kg, times s.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from cell.settings.kinds import REQUIRED, Items, Kind, Section

_META = "pickcell.setting"


@dataclass(frozen=True)
class Declared:
    """How one field of a section is declared (the dataclass field's metadata).

    Attributes:
        kind: what its value must be (:class:`~cell.settings.kinds.Section` / ``Items`` for the
            nested ones).
        doc: what it means (the key table's "meaning"); ``used_by``: who reads it.
        default: its value when absent; ``REQUIRED`` when it must be given; None when absence means
            "none" or is worked out from other keys (``default_doc`` says how).
        key: the key in the file, when not the field's name.
        default_doc, allowed_doc: the table's "default" and "allowed" text when the value alone does
            not say it (cross-key rules, derived defaults).
        section: the declared dataclass of a nested mapping, or of each item of a list.
        optional: a section that is None when absent.
        choose, choices: a variant section's dataclass for the value of key ``by`` of the same
            section, and every one (name -> dataclass).
        by: the key whose value chooses a variant section.
    """

    kind: Kind
    doc: str
    default: Any = None
    key: str | None = None
    default_doc: str = ""
    allowed_doc: str = ""
    used_by: str = ""
    section: type | None = None
    optional: bool = False
    choose: Callable[[Any], type | None] | None = None
    choices: Callable[[], Mapping[str, type]] | None = None
    by: str = ""

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


def setting(kind: Kind, doc: str, default: Any = None, *, key: str | None = None, default_doc: str = "",
            allowed_doc: str = "", used_by: str = "") -> Any:
    """A field holding one key's value (see the module docstring)."""
    meta = Declared(kind, doc, default, key, default_doc, allowed_doc, used_by)
    value = None if default is REQUIRED else default
    try:
        hash(value)
    except TypeError:  # a read-only mapping: dataclasses want a factory for what is not hashable
        return dataclasses.field(default_factory=lambda: value, metadata={_META: meta})
    return dataclasses.field(default=value, metadata={_META: meta})


def section(cls: type, doc: str, *, key: str | None = None, optional: bool = False, default_doc: str = "",
            allowed_doc: str = "", used_by: str = "", required: bool = False) -> Any:
    """A field holding a nested mapping declared by dataclass ``cls``."""
    meta = Declared(Section(), doc, REQUIRED if required else None, key, default_doc, allowed_doc, used_by,
                    section=cls, optional=optional)
    if optional or required:
        return dataclasses.field(default=None, metadata={_META: meta})
    return dataclasses.field(default_factory=cls, metadata={_META: meta})


def items(cls: type, doc: str, *, key: str | None = None, default_doc: str = "", allowed_doc: str = "",
          used_by: str = "") -> Any:
    """A field holding a list of mappings, each declared by dataclass ``cls`` (a tuple; None when absent)."""
    meta = Declared(Items(), doc, None, key, default_doc, allowed_doc, used_by, section=cls)
    return dataclasses.field(default=None, metadata={_META: meta})


def variant(by: str, choose: Callable[[Any], type | None], choices: Callable[[], Mapping[str, type]], doc: str, *,
            key: str | None = None, default_doc: str = "", used_by: str = "") -> Any:
    """A field holding a mapping declared by ``choose(value of key by)`` (None: that value is unknown)."""
    meta = Declared(Section(), doc, None, key, default_doc, "", used_by, choose=choose, choices=choices, by=by)
    return dataclasses.field(default=None, metadata={_META: meta})


def declared(cls: type) -> dict[str, tuple[str, Declared]]:
    """The declared fields of section ``cls`` by their key in the file: key -> (field name, declaration)."""
    found = {}
    for f in dataclasses.fields(cls):
        meta = f.metadata.get(_META)
        if meta is not None:
            found[meta.key or f.name] = (f.name, meta)
    return found


@dataclass(frozen=True)
class Key:
    """One key of a file format, as the key table lists it: its ``path``, its declaration and, for
    the keys of a variant section, which choice declares it (``only_with``, e.g. "kind: ur")."""

    path: str
    declared: Declared
    only_with: str = ""

    @property
    def kind(self) -> Kind:
        return self.declared.kind

    @property
    def required(self) -> bool:
        return self.declared.required


def keys(cls: type, prefix: str = "", only_with: str = "") -> Iterator[Key]:
    """Every key of section ``cls`` and the sections below it, in declaration order (a variant's
    keys once per choice, each with the choice that declares it)."""
    for key, (_, meta) in declared(cls).items():
        path = f"{prefix}{key}"
        yield Key(path, meta, only_with)
        if meta.section is not None:
            yield from keys(meta.section, f"{path}[]." if isinstance(meta.kind, Items) else f"{path}.", only_with)
        elif meta.choices is not None:
            for name, choice in meta.choices().items():
                yield from keys(choice, f"{path}.", f"{meta.by}: {name}")
