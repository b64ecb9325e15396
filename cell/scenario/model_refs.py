"""The kinds of value that name object models in a scenario file: one model, or a set to draw from."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from cell.errors import shown
from cell.settings import Invalid, Kind, suggest


@dataclass(frozen=True)
class ModelReference(Kind):
    """A model: an identity of the object library, or a URDF / OBJ / STL path relative to the scenario
    file (``context['folder']``) or inside the installed pybullet_data; read as its model reference
    (``robots.objects.models.resolve_model``).  Whether the file is a usable solid is judged when
    the object is read (``cell.scenario``)."""

    def read(self, value: Any, context: Mapping[str, Any]) -> str:
        from robots.objects.models import resolve_model

        if not isinstance(value, str) or not value.strip():
            raise Invalid(f"expected a model file or an identity name, got {shown(value)}")
        try:
            return resolve_model(value, context.get("folder", "."))
        except ValueError as error:
            raise Invalid(str(error)) from None

    def allowed(self) -> str:
        return ("an identity (`everyday:mugs:3`, `random_urdfs:123`), or a URDF, OBJ or STL file relative to the "
                "scenario file or inside pybullet_data (`duck_vhacd.urdf`)")


@dataclass(frozen=True)
class ModelSet(Kind):
    """Models to draw from: a split name (``everyday:test``), or a list of split names, identities and
    model files (each as :class:`ModelReference` reads it); read as a tuple of model references."""

    def read(self, value: Any, context: Mapping[str, Any]) -> tuple[str, ...]:
        from robots.objects.library import is_identity_name, split_members, split_names
        from robots.objects.models import PYBULLET_DATA

        entries = [value] if isinstance(value, str) else value
        if not isinstance(entries, list) or not entries:
            raise Invalid(f"expected a split name or a list of models, got {shown(value)}")
        refs: list[str] = []
        for i, entry in enumerate(entries):
            where = f"[{i}] " if isinstance(value, list) else ""
            if isinstance(entry, str) and ":" in entry and not is_identity_name(entry) and not entry.startswith(
                    PYBULLET_DATA):  # a split name (a file name with a colon: give it as ./name)
                try:
                    refs.extend(split_members(entry))
                except ValueError:
                    raise Invalid(f"{where}unknown split {shown(entry)}{suggest(entry, split_names())}") from None
                continue
            try:
                refs.append(ModelReference().read(entry, context))
            except Invalid as error:
                raise Invalid(f"{where}{error}") from None
        return tuple(refs)

    def allowed(self) -> str:
        return ("a split name (`everyday:test`, `everyday:mugs:validation`, `random_urdfs:train`) or a list of split "
                "names, identities and model files")
