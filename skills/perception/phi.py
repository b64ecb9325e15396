"""The metric Φ of an affordance map (Deng et al. 2019, "The metric of affordance map"), two variants.

Φ = λ_f·Φ_f·Φ_b + λ_d·Φ_d + λ_v·v_M judges whether the best suction point of a map is worth trying:

* v_M, p_M: the map's maximum and where it is, p_M = argmax (first in row-major order on ties).
  With ``peak_tie`` > 0, the peaks within that fraction of v_M tie (the analytic map scores every
  flat, upright face ~1, so which is the argmax can be float rounding) and the highest of them
  wins, then the one nearest the middle of the view (:func:`.peaks.choose_peak`): a choice that turns on
  where the faces are, not on rounding or on the camera's resolution.
* The region: the map binarised at ``region_level``·v_M; the 8-connected component holding p_M.
* Φ_f = exp(-σ) (flatness): a 2D Gaussian ŝ is fitted to the values s of the region's pixels, and σ
  measures the relative deviation e = (ŝ - s)/v_M over every pixel of the region's box (m rows x n
  columns, the paper's double sum; so a neighbour reaching into the box counts too).  A lone object
  gives a compact, Gaussian-like hump; piled-up or tilted ones a "directional" one.
* Φ_d = min(min_i ||p_M - p_i|| / a, 1) (interpeak interval), a = (m + n)/2 the mean side of the
  region's box, p_i the other peaks; 1 when there are none.  Close peaks mean objects crowding the
  lift point.
* Φ_b (boundary): the share of the region's mass in its largest piece once the frame's boundaries
  inside it are cut; 1 in the "paper" variant and when no frame is given.

``variant`` picks how the region is read:

* "paper": the box is the region's axis-aligned bounding box, the Gaussian "isotropic" (round) or
  "full" (``gaussian``), Φ_b = 1: the paper's metric as printed (σ read as ``sigma_mode``).
* "boundary" (the default): the box is the region's smallest-area rectangle at any angle, the map
  resampled along its sides, and the Gaussian's axes are the rectangle's (any elongation); with the
  frame, Φ_b cuts the region where two 4-neighbours differ in colour by more than ``colour_step`` or
  in depth by more than ``depth_step``.

Why "boundary".  The paper's box turns with the image, not with the object, so Φ depends on yaw (a
lone 10 x 5 x 5 cm brick: 0.87 axis-aligned, 0.72 turned 30°; a touching pair of 5 cm cubes 0.87
and 0.75 turned 10°), and its round Gaussian, which is what pushes gathered pairs, pushes every lone
oblong face too (a brick stays oblong however it is pushed).  The map cannot do better: two touching
5 cm cubes of one height give the analytic map of one 10 x 5 cm brick.  The frame often can: touching
objects of two sort classes differ in colour, of two heights in depth; cut there, a pair's region
falls into two halves (Φ_b ≈ 0.5, Φ ≈ 0.59: push).  What no variant can see is a flush pair of one
colour and one height: its frame is the brick's, pixel for pixel (in the simulator: identical RGB,
depth within 3 µm), so "boundary" lifts it like a brick, where the seal model then finds the rim
over two objects (and the active tree pushes after a failed lift).  Creases are not cut: the
analytic map is already 0 on them (its flatness window straddles them), and a per-pixel crease test
drowns in 1 mm of depth noise.  A box resting on another ("covering") is one lone face to both
variants; the seal holds on it.

Measured by ``python benchmarks/phi_calibration.py`` (12 simulated scenes per kind, analytic map,
threshold 0.85; good: isolated, oblong 1.5:1, lone 10x5 brick at any yaw; bad with evidence in the
region: tilted, pairs of two colours turned 10°/30°/45°, rows of three turned; bad without:
one-colour gathered pair, row, pair at any yaw, covering; "vs seal": AUC of Φ against whether the
seal model seals at p_M, over every scene):

lifted at the threshold, per kind:

| kind (seal holds at p_M)                          | paper: rms, round, 0.35 | boundary    |
|---------------------------------------------------|-------------------------|-------------|
| isolated (100 %)                                  | 100 %                   | 100 %       |
| oblong 1.5:1 (100 %)                              | 67 %                    | 100 %       |
| lone 10x5 brick, any yaw (100 %)                  | 8 %                     | 100 %       |
| two colours, turned 10° / 30° / 45° (0 / 8 / 8 %) | 0 / 0 / 0 %             | 0 / 0 / 0 % |
| row of three, turned (50 %)                       | 0 %                     | 0 %         |
| tilted (0 %)                                      | 0 %                     | 0 %         |
| one colour: gathered / row / pair (0 / 25 / 0 %)  | 0 / 0 / 0 %             | 100 % each  |
| covering (100 %)                                  | 100 %                   | 100 %       |
| one colour, 3 mm step, unlabelled (100 %)         | 0 %                     | 100 %       |
| AUC good vs bad: all kinds / with evidence        | 0.80 / 0.91             | 0.86 / 1.00 |
| AUC against the seal at p_M, every scene          | 0.71                    | 0.81        |
| median ms per Φ (640x480 map)                     | 2.45                    | 2.87        |

The map is sanitised first: NaN -> 0, +inf -> 1, -inf -> 0, then clipped to [0, 1], so Φ is in
[0, 1] and finite for any input.  A map with no positive value (or no pixel) has Φ = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import cv2
import numpy as np

from robots.interface import RGBDFrame
from skills.perception.peaks import choose_peak, other_peaks

SigmaMode = Literal["paper", "rms"]
GaussianShape = Literal["isotropic", "full"]
PhiVariant = Literal["paper", "boundary"]
VARIANTS = ("paper", "boundary")

# Above this many bounding-box pixels the Gaussian fit and σ use a regular subsample (stride grid).
_MAX_FIT_SAMPLES = 16384
# The fitted Gaussian may be no wider (standard deviation) than this many region bounding-box sides;
# it keeps a flat or bowl-shaped region's fit a Gaussian (a peak), as the metric assumes.
_MAX_SPREAD_SIDES = 2.0


@dataclass(frozen=True)
class PhiConfig:
    """Parameters of :func:`evaluate_phi`.  Fractions are of the map's maximum v_M.

    Attributes:
        lambda_f, lambda_d, lambda_v: weights of Φ_f, Φ_d and v_M; non-negative, summing to 1.
        threshold: Φ above which the map is good enough to lift (the paper's 0.85).
        region_level: binarisation level of the region around p_M.
        sigma_mode: how σ aggregates e over the m x n bounding box.  "paper" is the printed formula
            σ = sqrt(Σ e²)/(m·n); "rms" is the root mean square σ = sqrt(Σ e²/(m·n)).  The printed
            one divides the RMS by sqrt(m·n) (by 40 for a 40x40 px region), so Φ_f > 0.99 for
            almost any map and Φ stops telling gathered objects from lone ones; on synthetic maps
            "rms" separates them (benchmarks/perception.py measures both, on any maps given).
        gaussian: the "paper" variant's fitted Gaussian: "full" covariance (any elongation and
            direction) or "isotropic" (round), which also counts an elongated, "directional" hump as
            a bad fit.  The "boundary" variant always fits one with its axes along the region's
            rectangle (any elongation: a 10 x 5 cm face is one face).
        peak_window: side, pixels (odd), of the window a peak must be the maximum of.
        peak_floor: lowest value an other peak may have.
        peak_dip: how far below the lower of two peaks in the same region the map must dip on the
            segment between them for them to count as separate peaks.
        peak_tie: the fraction of v_M within which peaks tie for p_M (:func:`.peaks.choose_peak`); 0 (the
            default): the paper's argmax, first in row-major order on exact ties.  0.1 makes the
            lift point resolution-proof where 0.01 does not: a face that scores 0.9999 at 640 x 480
            scores down to ~0.94 at 320 x 240 (the normals' stencil is pixels wide).  It is not
            the default because it costs the cell suction success (docs/benchmarks.md, *Decision resolution*).
        variant: "paper" (the paper's axis-aligned box, flatness alone) or "boundary" (the region in
            its own axes, and Φ_b from the frame; module docstring).
        colour_step: "boundary": a colour difference between 4-neighbours above this, in some RGB
            channel (0-255), is a boundary (a flat-shaded face varies by ~0; two sort classes by > 100).
        depth_step: "boundary": a depth difference between 4-neighbours above this, metres (after a
            3x3 median), is a boundary (a face tilted 30° changes ~0.7 mm per pixel at 0.65 m).
    """

    lambda_f: float = 0.75
    lambda_d: float = 0.15
    lambda_v: float = 0.10
    gaussian: GaussianShape = "isotropic"
    threshold: float = 0.85
    region_level: float = 0.35
    sigma_mode: SigmaMode = "rms"
    peak_window: int = 7
    peak_floor: float = 0.3
    peak_dip: float = 0.1
    peak_tie: float = 0.0
    variant: PhiVariant = "boundary"
    colour_step: float = 40.0
    depth_step: float = 0.004

    def __post_init__(self) -> None:
        weights = {"lambda_f": self.lambda_f, "lambda_d": self.lambda_d, "lambda_v": self.lambda_v}
        for name, value in weights.items():
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"PhiConfig.{name} must be a non-negative number, got {value!r}")
        if abs(sum(weights.values()) - 1.0) > 1e-6:
            raise ValueError(
                "PhiConfig weights lambda_f + lambda_d + lambda_v must sum to 1, got "
                f"{self.lambda_f} + {self.lambda_d} + {self.lambda_v} = {sum(weights.values())}"
            )
        for name in ("threshold", "peak_floor", "peak_dip"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"PhiConfig.{name} must be in [0, 1], got {getattr(self, name)!r}")
        if not 0.0 <= self.peak_tie < 1.0:
            raise ValueError(f"PhiConfig.peak_tie must be in [0, 1), got {self.peak_tie!r}")
        if not 0.0 < self.region_level <= 1.0:
            raise ValueError(f"PhiConfig.region_level must be in (0, 1], got {self.region_level!r}")
        if self.sigma_mode not in ("paper", "rms"):
            raise ValueError(f"PhiConfig.sigma_mode must be 'paper' or 'rms', got {self.sigma_mode!r}")
        if self.gaussian not in ("isotropic", "full"):
            raise ValueError(f"PhiConfig.gaussian must be 'isotropic' or 'full', got {self.gaussian!r}")
        if self.variant not in VARIANTS:
            raise ValueError(f"PhiConfig.variant must be one of {VARIANTS}, got {self.variant!r}")
        if not (math.isfinite(self.colour_step) and self.colour_step > 0):
            raise ValueError(f"PhiConfig.colour_step must be a positive number, got {self.colour_step!r}")
        if not (math.isfinite(self.depth_step) and self.depth_step > 0):
            raise ValueError(f"PhiConfig.depth_step must be a positive number of metres, got {self.depth_step!r}")
        if not (isinstance(self.peak_window, int) and self.peak_window >= 3 and self.peak_window % 2):
            raise ValueError(f"PhiConfig.peak_window must be an odd integer >= 3, got {self.peak_window!r}")


@dataclass(frozen=True)
class PixelBox:
    """An axis-aligned box of pixels: top-left (row, col) and size (height rows, width columns)."""

    row: int
    col: int
    height: int
    width: int

    @property
    def center(self) -> tuple[float, float]:
        """(row, col) of the box's centre, pixels."""
        return self.row + (self.height - 1) / 2, self.col + (self.width - 1) / 2


@dataclass(frozen=True, eq=False)
class PhiResult:
    """Φ of one affordance map and the pieces it is made of.

    Attributes:
        phi: Φ in [0, 1].
        phi_f: flatness Φ_f = exp(-σ) in [0, 1].
        phi_d: interpeak interval Φ_d in [0, 1].
        v_max: the map's maximum v_M in [0, 1] (after sanitising).
        sigma: σ of the Gaussian fit's relative deviation (inf when the map has no region).
        p_max: (row, col) of p_M, the lift point (:func:`.peaks.choose_peak`); None when no value is positive.
        region_box: axis-aligned bounding box of the region around p_M (in either variant); None
            when no value is positive.
        region_mask: bool array of region_box's shape, True on the region's pixels ((0, 0) if none).
        other_peaks: (row, col) of the other peaks, nearest to p_M first.
        above_threshold: Φ > the config's threshold (the map is good enough to lift).
        boundary: Φ_b, the share of the region's affordance mass in its largest part once the
            boundaries the frame shows inside it are cut ("boundary" variant with a frame; else 1).
    """

    phi: float
    phi_f: float
    phi_d: float
    v_max: float
    sigma: float
    p_max: tuple[int, int] | None
    region_box: PixelBox | None
    region_mask: np.ndarray
    other_peaks: tuple[tuple[int, int], ...]
    above_threshold: bool
    boundary: float = 1.0


def sanitize_affordance(affordance: np.ndarray) -> np.ndarray:
    """``affordance`` as a float32 2D array in [0, 1]: NaN -> 0, +inf -> 1, -inf -> 0, then clipped."""
    values = np.asarray(affordance, dtype=np.float32)
    if values.ndim != 2:
        raise ValueError(f"an affordance map must be a 2D array (rows, cols), got shape {values.shape}")
    values = np.clip(values, 0.0, 1.0)  # a copy; +inf -> 1, -inf -> 0, NaN stays
    missing = np.isnan(values)
    if missing.any():
        values[missing] = 0.0
    return values


def evaluate_phi(
    affordance: np.ndarray, config: PhiConfig = PhiConfig(), frame: RGBDFrame | None = None
) -> PhiResult:
    """Φ of an affordance map (2D, values expected in [0, 1]; see :func:`sanitize_affordance`).

    ``frame`` is the RGB-D capture the map was computed from (same pixel grid); the "boundary" variant
    looks in it for boundaries inside the region, the "paper" variant ignores it.  Without it the
    "boundary" variant has Φ_b = 1 (the map alone).  Both read the heights of tied peaks from it
    (:func:`.peaks.choose_peak`; without it the position alone breaks the tie)."""
    s = sanitize_affordance(affordance)
    if s.size == 0 or not s.any():
        return PhiResult(0.0, 0.0, 0.0, 0.0, math.inf, None, None, np.zeros((0, 0), bool), (), False)
    p_max, plateau = choose_peak(s, config.peak_tie, frame)
    v_max = float(s.max())

    relative = s / np.float32(v_max)  # in [0, 1] with maximum 1: every level below is a fraction of v_M

    region, box = _region(relative, p_max, config.region_level)
    box_rows = slice(box.row, box.row + box.height)
    box_cols = slice(box.col, box.col + box.width)
    region_mask = region[box_rows, box_cols].copy()
    region_mask.flags.writeable = False

    if config.variant == "paper":
        values, mask = relative[box_rows, box_cols], region_mask
        boundary = 1.0
    else:
        values, mask = _principal_box(relative, region)
        boundary = 1.0 if frame is None else _boundary_share(relative, region, box, frame, config)
    rms = _gaussian_fit_rms(values, mask, config.gaussian if config.variant == "paper" else "aligned")
    m, n = values.shape
    sigma = rms if config.sigma_mode == "rms" else rms / math.sqrt(m * n)
    phi_f = math.exp(-sigma)

    peaks = other_peaks(relative, p_max, plateau, region, config.peak_window, config.peak_floor, config.peak_dip)
    a = (m + n) / 2
    phi_d = min(_distance(p_max, peaks[0]) / a, 1.0) if peaks else 1.0

    phi = config.lambda_f * phi_f * boundary + config.lambda_d * phi_d + config.lambda_v * v_max
    phi = min(max(phi, 0.0), 1.0)
    return PhiResult(
        phi=phi,
        phi_f=phi_f,
        phi_d=phi_d,
        v_max=v_max,
        sigma=sigma,
        p_max=p_max,
        region_box=box,
        region_mask=region_mask,
        other_peaks=peaks,
        above_threshold=phi > config.threshold,
        boundary=boundary,
    )


def _region(s: np.ndarray, p_max: tuple[int, int], level: float) -> tuple[np.ndarray, PixelBox]:
    """Bool mask of the 8-connected component of ``s >= level`` holding p_max, and its bounding box."""
    binary = (s >= np.float32(level)).astype(np.uint8)
    labels = cv2.connectedComponents(binary, connectivity=8)[1]
    region = labels == labels[p_max]
    col, row, width, height = cv2.boundingRect(region.astype(np.uint8))
    return region, PixelBox(row, col, height, width)


def _principal_box(s: np.ndarray, region: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The map ``s`` and the region's mask resampled on the region's smallest-area enclosing rectangle,
    rows and columns along the rectangle's sides (long side along the columns): the paper's m x n
    box, turned with the region.

    The smallest-area rectangle, not the principal axes of the pixels' second moments: a square
    region (a cube's face) has equal moments in every direction, so its principal axes are noise,
    while its smallest rectangle is the square itself.  Bilinear for the map, nearest for the mask.
    """
    points = cv2.findNonZero(region.astype(np.uint8))
    (cx, cy), (width, height), angle = cv2.minAreaRect(points)
    theta = math.radians(angle)
    if height > width:
        width, height, theta = height, width, theta + math.pi / 2
    n, m = int(round(width)) + 1, int(round(height)) + 1  # pixel centres span side - 1
    cos, sin = math.cos(theta), math.sin(theta)
    # output (col x', row y') -> input (x, y) = centre + R (x' - (n-1)/2, y' - (m-1)/2)
    warp = np.array([[cos, -sin, cx - cos * (n - 1) / 2 + sin * (m - 1) / 2],
                     [sin, cos, cy - sin * (n - 1) / 2 - cos * (m - 1) / 2]])
    flags = cv2.WARP_INVERSE_MAP
    values = cv2.warpAffine(s, warp, (n, m), flags=cv2.INTER_LINEAR | flags, borderMode=cv2.BORDER_CONSTANT)
    inside = cv2.warpAffine(region.astype(np.uint8), warp, (n, m), flags=cv2.INTER_NEAREST | flags,
                            borderMode=cv2.BORDER_CONSTANT)
    mask = (inside > 0) & (values > 0)
    if not mask.any():  # a region of one or two pixels
        mask = values == values.max()
    return values, mask


def _boundary_share(s: np.ndarray, region: np.ndarray, box: PixelBox, frame: RGBDFrame, config: PhiConfig) -> float:
    """Φ_b: the share of the region's affordance mass (Σ s) in its largest part once the pixels on a
    boundary the frame shows are cut out; 1 when nothing inside the region is a boundary.

    A boundary pixel is one of two 4-neighbours whose colours differ by more than ``colour_step`` (in
    some channel, 0-255) or whose depths (both read) differ by more than ``depth_step`` metres.  The
    parts are the 4-connected pieces of what remains: a two-pixel-wide cut separates them whatever
    its direction.
    """
    if frame.depth.shape != s.shape:
        raise ValueError(f"the frame's images {frame.depth.shape} and the affordance map {s.shape} differ in size")
    rows = slice(max(box.row - 1, 0), box.row + box.height + 1)
    cols = slice(max(box.col - 1, 0), box.col + box.width + 1)
    inside = region[rows, cols]
    mass = np.where(inside, s[rows, cols], 0)
    total = float(mass.sum())
    rgb = np.asarray(frame.rgb[rows, cols], dtype=np.int16)
    depth = np.asarray(frame.depth[rows, cols], dtype=np.float32)
    read = np.isfinite(depth) & (depth > 0)
    # A 3x3 median keeps steps and removes most sensor noise (1-2 mm would otherwise cut everywhere).
    depth = cv2.medianBlur(np.where(read, depth, 0).astype(np.float32), 3)
    read = depth > 0
    step = np.float32(config.depth_step)
    cut = np.zeros(inside.shape, bool)
    for axis in (0, 1):
        colour = np.abs(np.diff(rgb, axis=axis)).max(axis=2) > config.colour_step
        with np.errstate(invalid="ignore"):
            jump = (np.abs(np.diff(depth, axis=axis)) > step) & _both(read, axis)
        edge = colour | jump
        if axis == 0:
            cut[:-1] |= edge
            cut[1:] |= edge
        else:
            cut[:, :-1] |= edge
            cut[:, 1:] |= edge
    pieces = inside & ~cut
    if not cut[inside].any() or total <= 0:
        return 1.0
    count, labels = cv2.connectedComponents(pieces.astype(np.uint8), connectivity=4)
    if count <= 1:
        return 0.0
    part_mass = np.bincount(labels.ravel(), mass.ravel(), count)[1:]
    return float(part_mass.max() / total)


def _both(read: np.ndarray, axis: int) -> np.ndarray:
    """Bool: both of two neighbours along ``axis`` have a depth reading."""
    return (read[:-1] & read[1:]) if axis == 0 else (read[:, :-1] & read[:, 1:])


def _gaussian_fit_rms(s: np.ndarray, mask: np.ndarray, shape: str = "full") -> float:
    """Root mean square over the whole box of ŝ - s, ŝ the Gaussian fitted to ``s`` on ``mask``.

    ``s`` is the box's values divided by v_M (so the deviation is already relative), positive on
    ``mask``.  The fit is Guo's weighted linear least squares: log s = c0 + c1 u + c2 v + c3 u² +
    c4 uv + c5 v² with weights s² over the region's pixels, (u, v) the box's column and row
    coordinates scaled to about [-1, 1]; ``shape`` "isotropic" ties the quadratic part to c3 (u² + v²),
    "aligned" drops c4 (the Gaussian's axes are the box's), "full" keeps all six.  If
    the quadratic part is not a peak of at most ``_MAX_SPREAD_SIDES`` box sides' spread, its
    curvatures are clamped to that and the linear part refitted.
    """
    height, width = s.shape
    stride = max(1, math.ceil(math.sqrt(height * width / _MAX_FIT_SAMPLES)))
    s, mask = s[::stride, ::stride].astype(np.float64), mask[::stride, ::stride]
    half_side = max(height, width) / 2
    v = ((np.arange(s.shape[0]) * stride - (height - 1) / 2) / half_side)[:, None]
    u = ((np.arange(s.shape[1]) * stride - (width - 1) / 2) / half_side)[None, :]
    u, v = np.broadcast_to(u, s.shape), np.broadcast_to(v, s.shape)

    values = s[mask]
    log_values = np.log(values)
    weights = values**2
    linear = np.stack([np.ones_like(log_values), u[mask], v[mask]], axis=1)
    quadratic = np.stack([u[mask] ** 2, u[mask] * v[mask], v[mask] ** 2], axis=1)
    if shape == "isotropic":
        radial = _weighted_lstsq(np.hstack([linear, quadratic[:, :1] + quadratic[:, 2:]]), log_values, weights)
        coef = np.array([*radial[:3], radial[3], 0.0, radial[3]])
    elif shape == "aligned":
        axes = _weighted_lstsq(np.hstack([linear, quadratic[:, ::2]]), log_values, weights)
        coef = np.array([*axes[:3], axes[3], 0.0, axes[4]])
    else:
        coef = _weighted_lstsq(np.hstack([linear, quadratic]), log_values, weights)

    # Curvature matrix of the log-Gaussian; a peak needs both eigenvalues <= -1/spread².
    curvature = np.array([[2 * coef[3], coef[4]], [coef[4], 2 * coef[5]]])
    eigenvalues, eigenvectors = np.linalg.eigh(curvature)
    max_eigenvalue = -1.0 / (_MAX_SPREAD_SIDES * 2) ** 2  # spread in units of half_side
    if eigenvalues.max() > max_eigenvalue:
        clamped = eigenvectors @ np.diag(np.minimum(eigenvalues, max_eigenvalue)) @ eigenvectors.T
        coef[3:] = clamped[0, 0] / 2, clamped[0, 1], clamped[1, 1] / 2
        coef[:3] = _weighted_lstsq(linear, log_values - quadratic @ coef[3:], weights)

    log_fit = coef[0] + coef[1] * u + coef[2] * v + coef[3] * u**2 + coef[4] * u * v + coef[5] * v**2
    # The guard keeps exp finite; a fit reaching e² x v_M inside its own box is a wild fit anyway.
    error = np.exp(np.minimum(log_fit, 2.0)) - s
    return float(np.sqrt(np.mean(error**2)))


def _weighted_lstsq(design: np.ndarray, target: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """argmin_c Σ w (design c - target)² by the normal equations (minimum-norm when rank-deficient)."""
    weighted = design * weights[:, None]
    return np.linalg.lstsq(weighted.T @ design, weighted.T @ target, rcond=None)[0]


def _distance(a: tuple[int, int], b: tuple[int, int]) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])
