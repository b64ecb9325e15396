"""The scenario file's sections, each key declared once (``cell.settings``): what it accepts, what it
means, its default.  The reader, the validation, the defaults and the key table all come from here;
the checks that relate several keys are :mod:`cell.scenario.checks`.

Defaults that a runtime configuration also has (the camera mount, the bins, Φ's parameters, an
object's mass) are read from that configuration's class, not written again.  Lengths are in metres,
angles in degrees, masses in kilograms, times in seconds.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, make_dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

from behaviours.goal import Goal
from cell import registry
from cell.backends import backend_names, registered, settings_class, settings_classes
from cell.scenario.model_refs import ModelReference, ModelSet
from cell.settings import (
    REQUIRED,
    FilePath,
    FreeMapping,
    ListOf,
    Number,
    Numbers,
    OneOf,
    Span,
    Text,
    Whole,
    items,
    section,
    setting,
    variant,
)
from robots.layout import Bin, CameraMount, CellLayout
from robots.objects import CLASS_COLOURS, MAX_SIZE, MIN_SIZE, MODEL, SHAPES, ObjectSpec
from skills.perception.phi import PhiConfig

#: The sort classes (an object's colour says its class).
CLASSES = tuple(CLASS_COLOURS)
#: The UR5's reach from the base axis, m.
ARM_REACH = 0.85
#: Image sizes a camera may have, px.
CAMERA_PIXELS = (64, 1920)
#: Room between the default random-drop area and the workspace edges, m.
RANDOM_AREA_MARGIN = 0.075

_SIDE = (MIN_SIZE, MAX_SIZE)
_REACH_DOC = f"within {ARM_REACH} m (the UR5's reach) of the base"
_CAMERA, _LAYOUT, _PHI = CameraMount(), CellLayout(), PhiConfig()


# -- the cell --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class WorkspaceSection:
    """The rectangle the camera watches and objects start in."""

    center: tuple[float, float] = setting(Numbers((2,)), "its centre (x, y)", _LAYOUT.workspace_center)
    size: tuple[float, float] = setting(Numbers((2,), 0.05, 1.2), "its sides (x, y)", _LAYOUT.workspace_size)


@dataclass(frozen=True)
class PoseErrorSection:
    """The error of the camera's calibrated pose (its real pose is off by this)."""

    mm: float = setting(Number(0.0, 100.0, " mm"), "position error", _CAMERA.pose_error_mm,
                        used_by="the camera models")
    deg: float = setting(Number(0.0, 45.0, " deg"), "orientation error", _CAMERA.pose_error_deg,
                         used_by="the camera models")


@dataclass(frozen=True)
class CameraSection:
    """The RGB-D camera looking down at the workspace."""

    width: int = setting(Whole(*CAMERA_PIXELS), "image width, px", _CAMERA.width)
    height: int = setting(Whole(*CAMERA_PIXELS), "image height, px", _CAMERA.height_px)
    fov_y_deg: float = setting(Number(10, 120, " deg"), "vertical field of view", _CAMERA.fov_y)
    mount_height: float = setting(Number(0.2, 2.0, " m"), "height above the table", _CAMERA.height)
    depth_noise: float = setting(Number(0.0, 0.05, " m"), "std. dev. of depth noise", _CAMERA.depth_noise)
    missing_depth: float = setting(Number(0.0, 1.0, hi_open=True), "fraction of pixels without depth",
                                   _CAMERA.missing_depth)
    target: tuple[float, float] | None = setting(Numbers((2,)), "where the optical axis meets the table (x, y)",
                                                 default_doc="the workspace centre")
    sensor: str = setting(OneOf("camera sensor", registry.CAMERA_SENSORS), "the depth camera's noise model: an "
                          "ideal pinhole or a named sensor's", _CAMERA.sensor, used_by="the camera models")
    sensor_overrides: Mapping[str, float] = setting(FreeMapping(Number(-1e6, 1e6), "parameter names to numbers"),
                                                    "parameters of the sensor model to change, by name",
                                                    MappingProxyType({}), default_doc="none",
                                                    used_by="the camera models")
    pose_error: PoseErrorSection = section(PoseErrorSection, "error of the camera's calibrated pose (its real pose "
                                           "is off by this)", used_by="the camera models")


@dataclass(frozen=True)
class BinSection:
    """One sort bin."""

    name: str = setting(Text(), "the bin's name (sort rules name it)", REQUIRED)
    center: tuple[float, float] = setting(Numbers((2,)), "its centre (x, y)", REQUIRED, allowed_doc=_REACH_DOC)
    size: tuple[float, float] = setting(Numbers((2,), 0.05, 0.5), "inside (x, y)", Bin.size)
    wall_height: float = setting(Number(0.01, 0.3, " m"), "height of its walls", Bin.wall_height)

    def bin(self) -> Bin:
        return Bin(self.name, self.center, self.size, self.wall_height)


@dataclass(frozen=True)
class CellSection:
    """The cell: workspace, camera, bins."""

    workspace: WorkspaceSection = section(WorkspaceSection, "the rectangle the camera watches and objects start in",
                                          allowed_doc=f"its far corner {_REACH_DOC}")
    camera: CameraSection = section(CameraSection, "the RGB-D camera looking down at the workspace",
                                    allowed_doc="the image must cover the whole workspace")
    bins: tuple[BinSection, ...] | None = items(
        BinSection, "the sort bins", default_doc=" and ".join(f"`{b.name}` ({b.center[0]:g}, {b.center[1]:g})"
                                                            for b in _LAYOUT.bins),
        allowed_doc="at least one; unique names; reachable; overlapping neither the workspace nor each other")


# -- the objects ------------------------------------------------------------------------------------------------
_OBJECT = ObjectSpec("", "box", (0.05,) * 3, "red", (0, 0, None))


@dataclass(frozen=True)
class ObjectSection:
    """One explicit object."""

    name: str = setting(Text(), "unique name (messages name the object by it)", REQUIRED)
    shape: str = setting(OneOf("shape", (*SHAPES, MODEL)), "`box`, `cylinder` (size = diameter, diameter, height), "
                         "`prism` (a triangular prism on a rectangular face: base width, length, apex height), "
                         "`model` (a mesh: `model`, `scale`)", REQUIRED)
    cls: str = setting(OneOf("class", CLASSES), "sort class, shown as its colour (a model's too)", REQUIRED,
                       key="class")
    size: tuple[float, float, float] | None = setting(Numbers((3,), *_SIDE), "(x, y, z) extents",
                                                      default_doc="required (not for a model)")
    model: str | None = setting(ModelReference(), "the model of a `shape: model` object (collision shapes: its "
                                "convex decomposition, cached)", default_doc="required for a model",
                                allowed_doc="a solid mesh that fits the workspace")
    scale: float = setting(Number(0.0, 100.0, lo_open=True), "a model's scale (times its file's own)", 1.0)
    position: tuple[float, ...] = setting(Numbers((2, 3)), "`[x, y]` rests the object on the table; `[x, y, z]` "
                                          "puts its centre at z (on another object, tilted); a model: its centre of "
                                          "mass at (x, y), its lowest point on the table, or dropped from z",
                                          REQUIRED, allowed_doc=f"the outline inside the workspace; {_REACH_DOC}; "
                                                                f"0 ≤ z ≤ {ARM_REACH}")
    yaw_deg: float = setting(Number(-360, 360, " deg"), "turn about z (not with `rpy_deg`)", 0.0)
    rpy_deg: tuple[float, float, float] | None = setting(Numbers((3,), -360, 360, " deg"), "roll, pitch, yaw (not "
                                                         "with `yaw_deg`)", default_doc="[0, 0, yaw_deg]")
    mass: float = setting(Number(0.0, 5.0, " kg", lo_open=True), "mass", _OBJECT.mass,
                          default_doc=f"{_OBJECT.mass:g}; a model: its file's, or its volume × its family's density")
    friction: float = setting(Number(0.0, 2.0), "lateral friction coefficient (Bullet multiplies the two bodies' "
                              "coefficients; the table's is 0.5)", _OBJECT.friction)


@dataclass(frozen=True)
class AreaSection:
    """The rectangle random objects are dropped over."""

    center: tuple[float, float] | None = setting(Numbers((2,)), "its centre", default_doc="the workspace centre")
    size: tuple[float, float] | None = setting(Numbers((2,), 0.0, 1.2), "its sides",
                                               default_doc=f"the workspace's less {2 * RANDOM_AREA_MARGIN * 100:g} cm")


@dataclass(frozen=True)
class RandomObjectsSection:
    """Objects dropped at random (``robots.objects.random_objects``): ``count`` of them, each with a
    shape from ``shapes``, a class from ``classes``, sides in ``size`` (m), over ``area``, the bottom
    ``drop_height`` (m) above the table; with ``models``, models drawn from them instead
    (``robots.objects.random_models``)."""

    count: int = setting(Whole(1, 50), "how many", REQUIRED)
    shapes: tuple[str, ...] = setting(ListOf("shape", SHAPES), "the shapes they are drawn from", SHAPES)
    models: tuple[str, ...] | None = setting(ModelSet(), "draw models instead of shapes, each as likely",
                                             default_doc="none (shapes)", allowed_doc="not with `shapes` or `size`")
    classes: tuple[str, ...] = setting(ListOf("class", CLASSES), "the classes they are drawn from", CLASSES)
    size: tuple[float, float] = setting(Span(*_SIDE), "range of each side", (0.03, 0.07))
    area: AreaSection = section(AreaSection, "the rectangle they are dropped over", allowed_doc="inside the workspace")
    drop_height: tuple[float, float] = setting(Span(0.0, 0.3), "range of the bottom's height above the table",
                                               (0.02, 0.12))
    prefix: str = setting(Text(), "their names are prefix0, prefix1, …", "rand",
                          allowed_doc="must not clash with explicit names")

    def names(self) -> list[str]:
        """The names the dropped objects get."""
        return [f"{self.prefix}{i}" for i in range(self.count)]

    def validate(self, node: Any) -> None:
        for key in ("shapes", "size"):
            if node.has("models") and node.has(key):
                node.problem(key, f"give models or {key}, not both ({key} is for shapes)")


# -- sorting, perception, the run ---------------------------------------------------------------------------------
def _sort_section() -> type:
    """class -> bin, one key per class, and ``default``."""
    fields = [(cls, str | None, setting(OneOf("bin", options_from="bins"), f"the bin of the {cls} objects",
                                        default_doc="`sort.default`")) for cls in CLASSES]
    fields.append(("default", str | None, setting(OneOf("bin", options_from="bins"), "the bin of every class not "
                                                  "listed", default_doc="none")))
    return make_dataclass("SortSection", fields, frozen=True)


SortSection = _sort_section()


@dataclass(frozen=True)
class WeightFiles:
    """Weight files instead of the committed ones (absolute paths; None: the committed)."""

    affordance: Path | None = setting(FilePath(), "the affordance ConvNet's weights (`convnet`)",
                                      default_doc="the committed ones", used_by="the model loaders")
    policy: Path | None = setting(FilePath(), "the push DQN's weights (`dqn`)", default_doc="the committed ones",
                                  used_by="the model loaders")


@dataclass(frozen=True)
class PhiSection:
    """Φ = λ_f·Φ_f + λ_d·Φ_d + λ_v·v_M (``skills/perception/phi.py``)."""

    weights: tuple[float, float, float] = setting(Numbers((3,), 0.0, 1.0, ""), "(λ_f, λ_d, λ_v)",
                                                  (_PHI.lambda_f, _PHI.lambda_d, _PHI.lambda_v),
                                                  allowed_doc="non-negative, summing to 1")
    threshold: float = setting(Number(0.0, 1.0, lo_open=True), "Φ above which the hand lifts instead of pushing",
                               _PHI.threshold)
    sigma: str = setting(OneOf("sigma mode", registry.SIGMA_MODES), "how σ aggregates the Gaussian-fit residual",
                         _PHI.sigma_mode)
    gaussian: str = setting(OneOf("Gaussian shape", registry.GAUSSIANS), "the fitted Gaussian's shape: round, or any "
                            "covariance", _PHI.gaussian)
    region_level: float = setting(Number(0.0, 1.0, lo_open=True, hi_open=True), "binarisation level (fraction of "
                                  "v_M) of the region around p_M", _PHI.region_level)
    peak_tie: float = setting(Number(0.0, 1.0, hi_open=True), "peaks within this fraction of v_M tie for p_M, and "
                              "the highest of them, then the one nearest the middle of the view, is lifted (0: the "
                              "paper's argmax)", _PHI.peak_tie)
    variant: str = setting(OneOf("Φ variant", registry.PHI_VARIANTS), "`boundary`: Φ in the region's own axes, cut "
                           "where the frame shows a colour or depth edge inside it; `paper`: the paper's axis-aligned "
                           "Φ (`sigma` and `gaussian` apply to it)", _PHI.variant)

    def validate(self, node: Any) -> None:
        if self.weights is not None and abs(sum(self.weights) - 1.0) > 1e-6:
            node.problem("weights", f"(λ_f, λ_d, λ_v) must sum to 1, got {' + '.join(f'{w:g}' for w in self.weights)}"
                                    f" = {sum(self.weights):g}")

    def config(self) -> PhiConfig:
        """These settings as the ``skills.perception.phi.PhiConfig`` of ``evaluate_phi``."""
        lambda_f, lambda_d, lambda_v = self.weights
        return PhiConfig(lambda_f=lambda_f, lambda_d=lambda_d, lambda_v=lambda_v, threshold=self.threshold,
                         sigma_mode=self.sigma, gaussian=self.gaussian,  # type: ignore[arg-type]
                         region_level=self.region_level, peak_tie=self.peak_tie,
                         variant=self.variant)  # type: ignore[arg-type]


@dataclass(frozen=True)
class PerceptionSection:
    """The affordance model and the metric Φ that judges its map."""

    affordance: str = setting(OneOf("affordance model", registry.AFFORDANCES), "the affordance model", "analytic")
    weights: WeightFiles = section(WeightFiles, "weight files to use instead of the committed ones")
    phi: PhiSection = section(PhiSection, "Φ = λ_f·Φ_f + λ_d·Φ_d + λ_v·v_M (`skills/perception/phi.py`)")


@dataclass(frozen=True)
class GoalSection:
    """What done means when it is not "every object in its bin"."""

    objects: int | None = setting(Whole(1, 1000), "done when this many objects (of `goal.classes`, if given) are "
                                  "sorted", default_doc="all of them", allowed_doc="at most the scene's objects",
                                  used_by="the run's success rule")
    classes: tuple[str, ...] | None = setting(ListOf("class", CLASSES), "only objects of these classes are to be "
                                              "sorted", default_doc="every class", allowed_doc="classes the scene "
                                              "holds", used_by="the run's success rule")

    def validate(self, node: Any) -> None:
        if node.ok and not node.node:
            node.problem(None, "give objects and/or classes (or leave goal out: every object sorted)")

    def goal(self) -> Goal:
        return Goal(objects=self.objects, classes=self.classes)


@dataclass(frozen=True)
class LimitsSection:
    """When a run gives up: after ``max_operations`` pushes + lifts, ``max_failed_lifts_same_object``
    failed lifts in a row on one object, or ``max_sim_seconds`` of simulated time (s).
    ``max_pushes_before_lift``: pushes in a row after which the cell lifts whatever Φ says (0: no
    limit; the paper-sim protocol never lifts and ignores it)."""

    max_operations: int = setting(Whole(1, 10_000), "pushes + lifts before a run gives up", 60)
    max_failed_lifts_same_object: int = setting(Whole(1, 100), "failed lifts in a row on one object before it "
                                                "gives up", 3)
    max_sim_seconds: float = setting(Number(0.0, 86_400.0, " s", lo_open=True), "simulated time before it gives up",
                                     900.0)
    max_pushes_before_lift: int = setting(Whole(0, 10_000), "pushes in a row after which the hand lifts whatever Φ "
                                          "says (0: no limit)", 5)

    @property
    def push_cap(self) -> int | None:
        """``max_pushes_before_lift``, None for no limit."""
        return self.max_pushes_before_lift or None


_LINE = "the line, cell/line"


@dataclass(frozen=True)
class SupplySection:
    """Continuous work (``pickcell serve``, :mod:`cell.line.supply`): where new objects come from
    (totes of ``tote`` objects of the named set, key ``set``, drawn from ``classes`` at random or as
    the orders need them), when a tote comes (``when``: starved, low, or every ``period`` s; ``delay``
    s after the cell asked), how many objects the workspace takes (``max_on_table``) and how many
    objects a bin holds (``bin_capacity``, None: no limit)."""

    object_set: str = setting(OneOf("object set", registry.SUPPLY_SETS), "the named set a tote's objects are drawn "
                              "from", "toy_blocks", key="set", used_by=_LINE)
    tote: int = setting(Whole(1, 30), "objects per tote", 8, used_by=_LINE)
    classes: tuple[str, ...] = setting(ListOf("class", CLASSES), "the classes drawn", CLASSES, used_by=_LINE)
    when: str = setting(OneOf("arrival", ("starved", "low", "period")), "`starved`: a tote arrives `supply.delay` "
                        "after the cell found nothing the order needs; `low`: also, at once, whenever fewer than "
                        "`supply.low` objects (with `draw: orders`, or none of a class the orders need) are left in "
                        "the workspace after a placement (the arm is over a bin; the old tote leaves first if there is "
                        "no room); `period`: every `supply.period`", "starved", used_by=_LINE)
    low: int = setting(Whole(0, 50), "with `when: low`, the workspace's objects below which a tote is tipped in", 4,
                       used_by=_LINE)
    draw: str = setting(OneOf("draw", ("random", "orders")), "`random`: each object's class from `supply.classes`; "
                        "`orders`: in proportion to what the stored orders still need (a warehouse sending the right "
                        "totes)", "random", used_by=_LINE)
    period: float = setting(Number(1.0, 86_400.0, " s"), "time between totes (with `when: period`)", 60.0,
                            used_by=_LINE)
    delay: float = setting(Number(0.0, 600.0, " s"), "from the cell asking for a tote to its objects on the table",
                           4.0, used_by=_LINE)
    max_on_table: int = setting(Whole(1, 50), "no tote is added to this many objects in the workspace: when the cell "
                                "is starved the old tote leaves with them first", 16, used_by=_LINE)
    bin_capacity: int | None = setting(Whole(1, 1000), "objects a bin holds; full, it blocks the cell until emptied",
                                       default_doc="no limit", used_by=_LINE)


@dataclass(frozen=True)
class BackendSection:
    """Where the cell runs (``kind``) and that backend's own declared ``settings``."""

    kind: str = setting(OneOf("backend", options_of=backend_names), "where the cell runs: " + "; ".join(
        f"`{name}`, {plugin.summary}" for name, plugin in registered().items()), "sim", used_by="the backends")
    settings: Any = variant("kind", settings_class, settings_classes, "the backend's own settings (the keys below, "
                            "by backend)", default_doc="each setting's default", used_by="the backends")
    #: The settings as written (not a key): another backend re-reads them (``--backend``).
    given: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))


# -- the file -------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ScenarioFile:
    """A scenario file: one cell, the objects on its table, and how to run it."""

    name: str = setting(Text(), "the scenario's name (reports)", REQUIRED)
    description: str = setting(Text(allow_empty=True), "one line for people", "")
    seed: int = setting(Whole(0, 2**32 - 1), "seeds the random drop and the run; `--seed` overrides it", 0)
    tree: str = setting(Text(what=f"{', '.join(f'`{t}`' for t in registry.BUILTIN_TREES)}, a name an installed "
                             "package declares (entry point group `pickcell.trees`), or `module:function`, imported "
                             "only with `--allow-import`"),
                        "the behaviour tree: a built-in or installed tree's name, or `module:function` returning one",
                        REQUIRED)
    cell: CellSection = section(CellSection, "the cell: workspace, camera, bins")
    objects: tuple[ObjectSection, ...] | None = items(ObjectSection, "explicit objects (this and/or "
                                                      "`random_objects`)", default_doc="none")
    random_objects: RandomObjectsSection | None = section(RandomObjectsSection, "objects dropped at random from the "
                                                          "seed, after the explicit ones", optional=True,
                                                          default_doc="none")
    sort: Any = section(SortSection, "class → bin; `default` takes every class not listed", required=True,
                        allowed_doc="every class the scene can hold needs a bin")
    perception: PerceptionSection = section(PerceptionSection, "the affordance model and the metric Φ that judges "
                                            "its map")
    policy: str = setting(OneOf("policy", registry.POLICIES), "the push policy (`none`: lift from the static map, "
                          "never push)", "dqn")
    protocol: str = setting(OneOf("protocol", registry.PROTOCOLS), "how a run is judged: `pick-and-sort`; "
                            "`paper-sim` (remove the object when Φ reaches the threshold; success = 5 removed within "
                            "30 operations); `paper-real` (lift; failure = 3 failed lifts in a row on one object, "
                            "success = all 10 lifted)", "pick-and-sort")
    goal: GoalSection | None = section(GoalSection, "what done means, when it is not \"every object in its bin\"",
                                       optional=True, default_doc="none", allowed_doc="`objects` and/or `classes`",
                                       used_by="the run's success rule")
    limits: LimitsSection = section(LimitsSection, "when a run gives up")
    supply: SupplySection | None = section(SupplySection, "continuous work (`pickcell serve`): totes that refill "
                                           "the workspace, bins that fill up", optional=True, default_doc="none",
                                           used_by=_LINE)
    backend: BackendSection = section(BackendSection, "where the cell runs", used_by="the backends")
