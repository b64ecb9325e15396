"""Reading a file against its declared sections: one :class:`Node` per mapping of the file.

A node checks its mapping's keys against the section's declaration (:mod:`cell.settings.declare`):
unknown keys (with "did you mean"), missing required keys; :meth:`Node.get` reads one value with its
kind (converted, the declared default when absent, None when invalid), :meth:`Node.read` the whole
section into its dataclass, nested sections and lists included.  Every problem goes to the shared
``problems`` list as ``key.path: reason`` (``label`` is the path shown, which names a list item by its
``name`` where it has a usable one), so every problem of a file is reported at once.  The checks
that relate several keys live with the format that needs them (``cell.scenario``) and report through
the same nodes (:meth:`Node.problem`).
"""

from __future__ import annotations

from typing import Any

from cell.errors import shown
from cell.settings.declare import Declared, declared
from cell.settings.kinds import REQUIRED, FreeMapping, Invalid, Items, suggest

_ABSENT = object()


class Node:
    """One mapping of the file, read against section ``cls`` (a declared dataclass).

    Args:
        problems: where every problem found is appended.
        value: the mapping as parsed (anything else is a problem).
        cls: its declaration; None for a mapping whose declaration is unknown (a variant whose
            choosing key is invalid): its keys are then not checked.
        label: the path shown in messages ("" at the top).
        context: what kinds need to know from elsewhere (``folder``, ``bins``); children share it.
        partial: only some keys are given, to change a section already read (``Scenario.with_overrides``):
            missing required keys are not problems.
    """

    def __init__(self, problems: list[str], value: Any, cls: type | None, label: str = "",
                 context: dict[str, Any] | None = None, partial: bool = False) -> None:
        self.problems = problems
        self.cls = cls
        self.label = label
        self.context: dict[str, Any] = context if context is not None else {}
        self.ok = isinstance(value, dict)
        self.node: dict[Any, Any] = value if self.ok else {}
        self.children: dict[str, Node | list[Node] | None] = {}
        self._read: dict[str, Any] = {}  # values read so far (each key's problem is recorded once)
        self._declared = declared(cls) if cls is not None else {}
        if not self.ok:
            what = "the file must be a mapping (name: ..., tree: ...)" if not label else "expected a mapping"
            self.problem(None, f"{what}, got {shown(value)}")
            return
        if cls is None:
            return
        accepted = cls.also_accepts() if hasattr(cls, "also_accepts") else set()  # keys another format reads
        for key in self.node:
            if key not in self._declared and key not in accepted:
                self.problem(key, "unknown key" + suggest(key, self._declared))
        for key, (_, meta) in self._declared.items():
            if meta.required and key not in self.node and not partial:
                self.problem(key, "missing (required)")

    def key_path(self, key: Any) -> str:
        """The path shown for ``key`` of this mapping."""
        key = key if isinstance(key, str) and len(key) <= 60 else shown(key, 60)
        return f"{self.label}.{key}" if self.label else str(key)

    def problem(self, key: Any, reason: str) -> None:
        """Record ``reason`` against ``key`` (None: this mapping itself)."""
        path = self.label if key is None else self.key_path(key)
        self.problems.append(f"{path}: {reason}" if path else reason)

    def fail(self, key: Any, reason: str) -> None:
        """Record ``reason`` against ``key``; returns None, the value of a failed read."""
        self.problem(key, reason)
        return None

    def has(self, key: str) -> bool:
        return key in self.node

    def meta(self, key: str) -> Declared:
        return self._declared[key][1]

    def get(self, key: str, default: Any = _ABSENT) -> Any:
        """The value at ``key`` checked by its kind (converted: tuples, floats, paths), the declared
        default (or ``default``) when absent, None when it is invalid."""
        meta = self.meta(key)
        value = self.node.get(key, _ABSENT)
        if value is _ABSENT:
            fallback = meta.default if default is _ABSENT else default
            return None if fallback is REQUIRED else fallback
        if key not in self._read:
            try:
                self._read[key] = meta.kind.read(value, self.context)
            except Invalid as error:
                self._read[key] = self.fail(key, str(error))
        return self._read[key]

    def section(self, key: str) -> Node:
        """The mapping at ``key`` (an absent one reads as empty: every key at its default), as a
        node of its declared section (a variant's by the value of its choosing key)."""
        meta = self.meta(key)
        cls = meta.section
        if meta.choose is not None:
            cls = meta.choose(self.get(meta.by))
        node = Node(self.problems, self.node.get(key, {}), cls, self.key_path(key), self.context)
        self.children[key] = node
        return node

    def items(self, key: str) -> list[Node] | None:
        """The list of mappings at ``key`` (None if absent), a node each, labelled ``key['name']``
        when it has a name given once in the list, else ``key[index]``."""
        meta = self.meta(key)
        value = self.node.get(key, _ABSENT)
        if value is _ABSENT:
            return None
        if not isinstance(value, list):
            self.problem(key, f"expected a list, got {shown(value)}")
            return []
        names = [item.get("name") if isinstance(item, dict) else None for item in value]
        usable = [isinstance(n, str) and n.strip() and len(n) <= 40 and names.count(n) == 1 for n in names]
        nodes = [Node(self.problems, item, meta.section,
                      f"{self.key_path(key)}[{name!r}]" if ok else f"{self.key_path(key)}[{i}]", self.context)
                 for i, (item, name, ok) in enumerate(zip(value, names, usable, strict=True))]
        self.children[key] = nodes
        return nodes

    def read(self) -> Any:
        """This mapping as an instance of its section: every declared field read (a value by its
        kind, a section recursively, a list item by item); an absent optional section is None, an
        unknown variant a read-only mapping as given.  Fields that are invalid are None (their
        problems are recorded).  A section with a ``validate(node)`` method checks its own
        cross-key rules then, reporting through this node."""
        if self.cls is None:
            return FreeMapping().read(self.node, self.context) if self.ok else None
        values = {}
        for key, (name, meta) in self._declared.items():
            if meta.section is not None and isinstance(meta.kind, Items):
                nodes = self.items(key)
                values[name] = None if nodes is None else tuple(node.read() for node in nodes)
            elif meta.section is not None or meta.choose is not None:
                if (meta.optional or meta.required) and not self.has(key):
                    values[name] = None
                else:
                    values[name] = self.section(key).read()
            else:
                values[name] = self.get(key)
        instance = self.cls(**values)
        if hasattr(instance, "validate"):  # the section's own cross-key rules, reported here
            instance.validate(self)
        return instance
