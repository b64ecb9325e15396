"""The scenario format as one table: every key, its type, range, default and meaning.

:data:`SCHEMA` is the single description of a scenario file.  Validation runs from it (:class:`Node`
reads a mapping of the file against the table: unknown keys, missing required keys, each value's type
and range, defaults) and the key table of ``scenarios/README.md`` is generated from it::

    python -m cell.schema --markdown        # print the table
    python -m cell.schema --write-readme    # replace the table in scenarios/README.md

(a test checks that the README's table is the generated one).  Checks that relate several keys (the
workspace within the arm's reach, objects inside each other, a sort rule naming a bin that exists)
live in ``cell.scenario``, which reads each section through this table.

Why a table here rather than a schema library (jsonschema, pydantic): the messages.  Each problem is
one line naming the key path, the value (shortened) and the reason in the file's own units ("expected
3 numbers in [0.025, 0.1] m, got [0.5, 0.05]", "did you mean 'cylinder'?"), and every problem of a file
is reported at once, which those libraries' messages do not give without as much code again.

Paths in the table: ``a.b`` is key ``b`` of mapping ``a``; ``a[].b`` is key ``b`` of every mapping in
the list ``a``.  Units: lengths m, angles deg, masses kg, times s.
"""

from __future__ import annotations

import difflib
import math
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

from cell import registry
from cell.errors import shown
from cell.generated import replace_section
from robots.layout import Bin, CameraMount, CellLayout
from robots.objects import CLASS_COLOURS, MAX_SIZE, MIN_SIZE, SHAPES, ObjectSpec

CLASSES = tuple(CLASS_COLOURS)
ARM_REACH = 0.85  # m from the base axis: the UR5's reach
CAMERA_PIXELS = (64, 1920)
RANDOM_AREA_MARGIN = 0.075  # m between the default random-drop area and the workspace edges


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()
_ABSENT = object()


# -- kinds of value -----------------------------------------------------------------------------------------------
class Kind:
    """What a key's value must be.  ``read`` returns the converted value, or raises :class:`Invalid`
    with the reason; ``allowed`` is the README's "allowed" text."""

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
    """Text (non-blank unless ``allow_empty``); ``what`` is the README's "allowed" text."""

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
    """One of ``options``, or of ``context[options_from]`` (names known only while reading, e.g. bins)."""

    what: str
    options: tuple[str, ...] = ()
    options_from: str = ""

    def read(self, value: Any, context: Mapping[str, Any]) -> str:
        options = tuple(context.get(self.options_from, ())) if self.options_from else self.options
        if not isinstance(value, str) or value not in options:
            raise Invalid(f"unknown {self.what} {shown(value)}{suggest(value, options)}")
        return value

    def allowed(self) -> str:
        return ", ".join(f"`{o}`" for o in self.options) if self.options else f"a {self.what}'s name"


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


# -- the table ----------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Key:
    """One key of the format.

    Attributes:
        path: where it is (``cell.camera.width``, ``objects[].name``).
        kind: what its value must be.
        doc: what it means (the README's "meaning"); with ``used_by``, who reads it.
        default: its value when absent; :data:`REQUIRED` when it must be given; None when absence
            means "none" or is worked out from other keys (``default_doc`` says how).
        default_doc, allowed_doc: the README's "default" and "allowed" text when the value alone
            does not say it (cross-key rules, derived defaults).
    """

    path: str
    kind: Kind
    doc: str
    default: Any = None
    default_doc: str = ""
    allowed_doc: str = ""
    used_by: str = ""

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


_CAMERA, _BIN, _OBJECT = CameraMount(), Bin("", (0.0, 0.0)), ObjectSpec("", "box", (0.05,) * 3, "red", (0, 0, None))
_SIDE = (MIN_SIZE, MAX_SIZE)
_REACH_DOC = f"within {ARM_REACH} m (the UR5's reach) of the base"

SCHEMA: tuple[Key, ...] = (
    Key("name", Text(), "the scenario's name (reports)", REQUIRED),
    Key("description", Text(allow_empty=True), "one line for people", ""),
    Key("seed", Whole(0, 2**32 - 1), "seeds the random drop and the run; `--seed` overrides it", 0),
    Key("tree", Text(what=f"{', '.join(f'`{t}`' for t in registry.BUILTIN_TREES)}, a name an installed package "
                          "declares (entry point group `pickcell.trees`), or `module:function`, imported only with "
                          "`--allow-import`"),
        "the behaviour tree: a built-in or installed tree's name, or `module:function` returning one", REQUIRED),
    Key("cell", Section(), "the cell: workspace, camera, bins"),
    Key("cell.workspace", Section(), "the rectangle the camera watches and objects start in",
        allowed_doc=f"its far corner {_REACH_DOC}"),
    Key("cell.workspace.center", Numbers((2,)), "its centre (x, y)", (0.5, 0.0)),
    Key("cell.workspace.size", Numbers((2,), 0.05, 1.2), "its sides (x, y)", (0.45, 0.45)),
    Key("cell.camera", Section(), "the RGB-D camera looking down at the workspace",
        allowed_doc="the image must cover the whole workspace"),
    Key("cell.camera.width", Whole(*CAMERA_PIXELS), "image width, px", _CAMERA.width),
    Key("cell.camera.height", Whole(*CAMERA_PIXELS), "image height, px", _CAMERA.height_px),
    Key("cell.camera.fov_y_deg", Number(10, 120, " deg"), "vertical field of view", _CAMERA.fov_y),
    Key("cell.camera.mount_height", Number(0.2, 2.0, " m"), "height above the table", _CAMERA.height),
    Key("cell.camera.depth_noise", Number(0.0, 0.05, " m"), "std. dev. of depth noise", _CAMERA.depth_noise),
    Key("cell.camera.missing_depth", Number(0.0, 1.0, hi_open=True), "fraction of pixels without depth",
        _CAMERA.missing_depth),
    Key("cell.camera.target", Numbers((2,)), "where the optical axis meets the table (x, y)",
        default_doc="the workspace centre"),
    Key("cell.camera.sensor", OneOf("camera sensor", registry.CAMERA_SENSORS),
        "the depth camera's noise model: an ideal pinhole or a named sensor's", "ideal",
        used_by="the camera models"),
    Key("cell.camera.sensor_overrides", FreeMapping(Number(-1e6, 1e6), "parameter names to numbers"),
        "parameters of the sensor model to change, by name", MappingProxyType({}), default_doc="none",
        used_by="the camera models"),
    Key("cell.camera.pose_error", Section(), "error of the camera's calibrated pose (its real pose is off by this)",
        used_by="the camera models"),
    Key("cell.camera.pose_error.mm", Number(0.0, 100.0, " mm"), "position error", 0.0,
        used_by="the camera models"),
    Key("cell.camera.pose_error.deg", Number(0.0, 45.0, " deg"), "orientation error", 0.0,
        used_by="the camera models"),
    Key("cell.bins", Items(), "the sort bins", default_doc=" and ".join(
        f"`{b.name}` ({b.center[0]:g}, {b.center[1]:g})" for b in CellLayout().bins),
        allowed_doc="at least one; unique names; reachable; overlapping neither the workspace nor each other"),
    Key("cell.bins[].name", Text(), "the bin's name (sort rules name it)", REQUIRED),
    Key("cell.bins[].center", Numbers((2,)), "its centre (x, y)", REQUIRED, allowed_doc=_REACH_DOC),
    Key("cell.bins[].size", Numbers((2,), 0.05, 0.5), "inside (x, y)", _BIN.size),
    Key("cell.bins[].wall_height", Number(0.01, 0.3, " m"), "height of its walls", _BIN.wall_height),
    Key("objects", Items(), "explicit objects (this and/or `random_objects`)", default_doc="none"),
    Key("objects[].name", Text(), "unique name (messages name the object by it)", REQUIRED),
    Key("objects[].shape", OneOf("shape", SHAPES), "`box`, `cylinder` (size = diameter, diameter, height), `prism` "
        "(a triangular prism on a rectangular face: base width, length, apex height)", REQUIRED),
    Key("objects[].class", OneOf("class", CLASSES), "sort class, shown as its colour", REQUIRED),
    Key("objects[].size", Numbers((3,), *_SIDE), "(x, y, z) extents", REQUIRED),
    Key("objects[].position", Numbers((2, 3)), "`[x, y]` rests the object on the table; `[x, y, z]` puts its centre "
        "at z (on another object, tilted)", REQUIRED,
        allowed_doc=f"the outline inside the workspace; {_REACH_DOC}; 0 ≤ z ≤ {ARM_REACH}"),
    Key("objects[].yaw_deg", Number(-360, 360, " deg"), "turn about z (not with `rpy_deg`)", 0.0),
    Key("objects[].rpy_deg", Numbers((3,), -360, 360, " deg"), "roll, pitch, yaw (not with `yaw_deg`)",
        default_doc="[0, 0, yaw_deg]"),
    Key("objects[].mass", Number(0.0, 5.0, " kg", lo_open=True), "mass", _OBJECT.mass),
    Key("objects[].friction", Number(0.0, 2.0), "lateral friction coefficient (Bullet multiplies the two bodies' "
        "coefficients; the table's is 0.5)", _OBJECT.friction),
    Key("random_objects", Section(), "objects dropped at random from the seed, after the explicit ones",
        default_doc="none"),
    Key("random_objects.count", Whole(1, 50), "how many", REQUIRED),
    Key("random_objects.shapes", ListOf("shape", SHAPES), "the shapes they are drawn from", SHAPES),
    Key("random_objects.classes", ListOf("class", CLASSES), "the classes they are drawn from", CLASSES),
    Key("random_objects.size", Span(*_SIDE), "range of each side", (0.03, 0.07)),
    Key("random_objects.area", Section(), "the rectangle they are dropped over", allowed_doc="inside the workspace"),
    Key("random_objects.area.center", Numbers((2,)), "its centre", default_doc="the workspace centre"),
    Key("random_objects.area.size", Numbers((2,), 0.0, 1.2), "its sides",
        default_doc=f"the workspace's less {2 * RANDOM_AREA_MARGIN * 100:g} cm"),
    Key("random_objects.drop_height", Span(0.0, 0.3), "range of the bottom's height above the table", (0.02, 0.12)),
    Key("random_objects.prefix", Text(), "their names are prefix0, prefix1, …", "rand",
        allowed_doc="must not clash with explicit names"),
    Key("sort", Section(), "class → bin; `default` takes every class not listed", REQUIRED,
        allowed_doc="every class the scene can hold needs a bin"),
    *(Key(f"sort.{cls}", OneOf("bin", options_from="bins"), f"the bin of the {cls} objects",
          default_doc="`sort.default`") for cls in CLASSES),
    Key("sort.default", OneOf("bin", options_from="bins"), "the bin of every class not listed", default_doc="none"),
    Key("perception", Section(), "the affordance model and the metric Φ that judges its map"),
    Key("perception.affordance", OneOf("affordance model", registry.AFFORDANCES), "the affordance model",
        "analytic"),
    Key("perception.weights", Section(), "weight files to use instead of the committed ones"),
    Key("perception.weights.affordance", FilePath(), "the affordance ConvNet's weights (`convnet`)",
        default_doc="the committed ones", used_by="the model loaders"),
    Key("perception.weights.policy", FilePath(), "the push DQN's weights (`dqn`)",
        default_doc="the committed ones", used_by="the model loaders"),
    Key("perception.phi", Section(), "Φ = λ_f·Φ_f + λ_d·Φ_d + λ_v·v_M (`skills/perception/phi.py`)"),
    Key("perception.phi.weights", Numbers((3,), 0.0, 1.0, ""), "(λ_f, λ_d, λ_v)", (0.75, 0.15, 0.10),
        allowed_doc="non-negative, summing to 1"),
    Key("perception.phi.threshold", Number(0.0, 1.0, lo_open=True), "Φ above which the hand lifts instead of "
        "pushing", 0.85),
    Key("perception.phi.sigma", OneOf("sigma mode", registry.SIGMA_MODES), "how σ aggregates the Gaussian-fit "
        "residual", "rms"),
    Key("perception.phi.gaussian", OneOf("Gaussian shape", registry.GAUSSIANS), "the fitted Gaussian's shape: "
        "round, or any covariance", "isotropic"),
    Key("perception.phi.region_level", Number(0.0, 1.0, lo_open=True, hi_open=True), "binarisation level "
        "(fraction of v_M) of the region around p_M", 0.35),
    Key("perception.phi.peak_tie", Number(0.0, 1.0, hi_open=True), "peaks within this fraction of v_M tie for "
        "p_M, and the highest of them, then the one nearest the middle of the view, is lifted (0: the paper's "
        "argmax)", 0.0),
    Key("perception.phi.variant", OneOf("Φ variant", registry.PHI_VARIANTS), "`boundary`: Φ in the region's own "
        "axes, cut where the frame shows a colour or depth edge inside it; `paper`: the paper's axis-aligned Φ "
        "(`sigma` and `gaussian` apply to it)", "boundary"),
    Key("policy", OneOf("policy", registry.POLICIES), "the push policy (`none`: lift from the static map, never "
        "push)", "dqn"),
    Key("protocol", OneOf("protocol", registry.PROTOCOLS), "how a run is judged: `pick-and-sort`; `paper-sim` "
        "(remove the object when Φ reaches the threshold; success = 5 removed within 30 operations); `paper-real` "
        "(lift; failure = 3 failed lifts in a row on one object, success = all 10 lifted)", "pick-and-sort"),
    Key("goal", Section(), "what done means, when it is not \"every object in its bin\"", default_doc="none",
        allowed_doc="`objects` and/or `classes`", used_by="the run's success rule"),
    Key("goal.objects", Whole(1, 1000), "done when this many objects (of `goal.classes`, if given) are sorted",
        default_doc="all of them", allowed_doc="at most the scene's objects", used_by="the run's success rule"),
    Key("goal.classes", ListOf("class", CLASSES), "only objects of these classes are to be sorted",
        default_doc="every class", allowed_doc="classes the scene holds", used_by="the run's success rule"),
    Key("limits", Section(), "when a run gives up"),
    Key("limits.max_operations", Whole(1, 10_000), "pushes + lifts before a run gives up", 60),
    Key("limits.max_failed_lifts_same_object", Whole(1, 100), "failed lifts in a row on one object before it "
        "gives up", 3),
    Key("limits.max_sim_seconds", Number(0.0, 86_400.0, " s", lo_open=True), "simulated time before it gives up",
        900.0),
    Key("limits.max_pushes_before_lift", Whole(0, 10_000), "pushes in a row after which the hand lifts whatever "
        "Φ says (0: no limit)", 5),
    Key("supply", Section(), "continuous work (`pickcell serve`): totes that refill the workspace, bins that fill "
        "up", default_doc="none", used_by="the line, cell/line"),
    Key("supply.set", OneOf("object set", registry.SUPPLY_SETS), "the named set a tote's objects are drawn from",
        "toy_blocks", used_by="the line, cell/line"),
    Key("supply.tote", Whole(1, 30), "objects per tote", 8, used_by="the line, cell/line"),
    Key("supply.classes", ListOf("class", CLASSES), "the classes drawn", CLASSES, used_by="the line, cell/line"),
    Key("supply.when", OneOf("arrival", ("starved", "low", "period")), "`starved`: a tote arrives `supply.delay` "
        "after the cell found nothing the order needs; `low`: also, at once, whenever fewer than `supply.low` objects "
        "(with `draw: orders`, or none of a class the orders need) are left in the workspace after a placement (the "
        "arm is over a bin; the old tote leaves first if there is no room); `period`: every `supply.period`",
        "starved", used_by="the line, cell/line"),
    Key("supply.low", Whole(0, 50), "with `when: low`, the workspace's objects below which a tote is tipped in", 4,
        used_by="the line, cell/line"),
    Key("supply.draw", OneOf("draw", ("random", "orders")), "`random`: each object's class from `supply.classes`; "
        "`orders`: in proportion to what the stored orders still need (a warehouse sending the right totes)",
        "random", used_by="the line, cell/line"),
    Key("supply.period", Number(1.0, 86_400.0, " s"), "time between totes (with `when: period`)", 60.0,
        used_by="the line, cell/line"),
    Key("supply.delay", Number(0.0, 600.0, " s"), "from the cell asking for a tote to its objects on the table",
        4.0, used_by="the line, cell/line"),
    Key("supply.max_on_table", Whole(1, 50), "no tote is added to this many objects in the workspace: when the cell "
        "is starved the old tote leaves with them first", 16, used_by="the line, cell/line"),
    Key("supply.bin_capacity", Whole(1, 1000), "objects a bin holds; full, it blocks the cell until emptied",
        default_doc="no limit", used_by="the line, cell/line"),
    Key("backend", Section(), "where the cell runs", used_by="the backends"),
    Key("backend.kind", OneOf("backend", registry.BACKENDS), "`sim` (PyBullet), `ur` (a real UR arm), "
        "`ur-emulated` (URSim)", "sim", used_by="the backends"),
    Key("backend.settings", FreeMapping(what="setting names to values"), "the backend's own settings (host, ports...)",
        MappingProxyType({}),
        default_doc="none", used_by="the backends"),
)

KEYS: Mapping[str, Key] = MappingProxyType({key.path: key for key in SCHEMA})


def default(path: str) -> Any:
    """The default of the key at ``path`` (the one place defaults are written)."""
    return KEYS[path].default


def children(path: str) -> tuple[str, ...]:
    """The names of the keys directly below ``path`` ("" for the top level, ``objects[]`` for list items)."""
    prefix = f"{path}." if path else ""
    return tuple(key.path[len(prefix):] for key in SCHEMA
                 if key.path.startswith(prefix) and "." not in key.path[len(prefix):]
                 and "[]" not in key.path[len(prefix):])


# -- reading ------------------------------------------------------------------------------------------------------
class Node:
    """One mapping of the file, read against the table at ``schema_path``.

    Every problem goes to ``problems`` as ``key.path: reason`` (``label`` is the path shown, which
    names a list item by its ``name`` where it has a usable one); a read that fails (or finds a
    required key missing) returns None.  ``context`` holds what kinds need to know from elsewhere
    (``folder``: the scenario's folder; ``bins``: the bin names).
    """

    def __init__(self, problems: list[str], value: Any, schema_path: str, label: str | None = None,
                 context: Mapping[str, Any] | None = None) -> None:
        self.problems = problems
        self.schema_path = schema_path
        self.label = schema_path if label is None else label
        self.context: dict[str, Any] = dict(context or {})
        self.ok = isinstance(value, dict)
        self.node: dict[Any, Any] = value if self.ok else {}
        if not self.ok:
            what = "the file must be a mapping (name: ..., tree: ...)" if not schema_path else "expected a mapping"
            self.problem(None, f"{what}, got {shown(value)}")
            return
        allowed = children(schema_path)
        for key in self.node:
            if key not in allowed:
                self.problem(key, "unknown key" + suggest(key, allowed))
        for key in allowed:
            if KEYS[self._path(key)].required and key not in self.node:
                self.problem(key, "missing (required)")

    def _path(self, key: str) -> str:
        return f"{self.schema_path}.{key}" if self.schema_path else key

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

    def get(self, key: str, default: Any = _ABSENT) -> Any:
        """The value at ``key`` checked against the table (converted: tuples, floats, paths), the
        table's default (or ``default``) when absent, None when it is invalid."""
        entry = KEYS[self._path(key)]
        value = self.node.get(key, _ABSENT)
        if value is _ABSENT:
            fallback = entry.default if default is _ABSENT else default
            return None if fallback is REQUIRED else fallback
        try:
            return entry.kind.read(value, self.context)
        except Invalid as error:
            return self.fail(key, str(error))

    def values(self, *keys: str) -> dict[str, Any]:
        """:meth:`get` of each of ``keys`` (default: every key of the table here that is a value, not a
        section), by key."""
        keys = keys or tuple(k for k in children(self.schema_path)
                             if not isinstance(KEYS[self._path(k)].kind, Section | Items))
        return {key: self.get(key) for key in keys}

    def section(self, key: str) -> Node:
        """The mapping at ``key``; an absent one reads as empty (every key at its default)."""
        value = self.node.get(key, {})
        return Node(self.problems, value, self._path(key), self.key_path(key), self.context)

    def items(self, key: str) -> list[Node] | None:
        """The list of mappings at ``key`` (None if absent).  Each is labelled ``key['name']`` when it
        has a name given once in the list, else ``key[index]``."""
        value = self.node.get(key, _ABSENT)
        if value is _ABSENT:
            return None
        if not isinstance(value, list):
            self.problem(key, f"expected a list, got {shown(value)}")
            return []
        names = [item.get("name") if isinstance(item, dict) else None for item in value]
        usable = [isinstance(n, str) and n.strip() and len(n) <= 40 and names.count(n) == 1 for n in names]
        return [Node(self.problems, item, f"{self._path(key)}[]",
                     f"{self.key_path(key)}[{name!r}]" if ok else f"{self.key_path(key)}[{i}]", self.context)
                for i, (item, name, ok) in enumerate(zip(value, names, usable, strict=True))]


# -- the README table ---------------------------------------------------------------------------------------------
README = Path(__file__).resolve().parents[1] / "scenarios" / "README.md"
TABLE_START = "<!-- key table: generated from cell/schema.py by `python -m cell.schema --write-readme` -->"
TABLE_END = "<!-- end of the key table -->"


def _render_default(key: Key) -> str:
    if key.default_doc:
        return key.default_doc
    value = key.default
    if value is REQUIRED:
        return "required"
    if value is None:
        return ""
    if isinstance(value, str):
        return f"`{value}`" if value else '`""`'
    if isinstance(value, tuple) and all(isinstance(v, str) for v in value):
        return "all"
    if isinstance(value, tuple):
        return "[" + ", ".join(f"{v:g}" for v in value) + "]"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def markdown_table() -> str:
    """The README's key table: one row per key of :data:`SCHEMA`."""
    rows = ["| key | meaning | default | allowed |", "|---|---|---|---|"]
    for key in SCHEMA:
        meaning = key.doc + (f" (used by {key.used_by})" if key.used_by else "")
        allowed = "; ".join(part for part in (key.kind.allowed(), key.allowed_doc) if part)
        rows.append(f"| `{key.path}` | {meaning} | {_render_default(key)} | {allowed} |")
    return "\n".join(rows)


def readme_with_table(text: str) -> str:
    """``text`` (the README) with the part between the table markers replaced by :func:`markdown_table`."""
    return replace_section(text, TABLE_START, TABLE_END, f"\n{markdown_table()}\n")


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m cell.schema --markdown | --write-readme``."""
    args = list(sys.argv[1:] if argv is None else argv)
    if args == ["--markdown"]:
        print(markdown_table())
        return 0
    if args == ["--write-readme"]:
        README.write_text(readme_with_table(README.read_text(encoding="utf-8")), encoding="utf-8")
        print(f"wrote the key table of {README}")
        return 0
    print("usage: python -m cell.schema --markdown | --write-readme", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
