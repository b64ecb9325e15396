"""Pictures of a run while it goes: an affordance overlay per decision and an animation of the scene.

The overlays come from the frames the tree itself captured (read from the blackboard when Φ is
evaluated) and are labelled with the decision the tree took next (the following ``lift_attempt``,
``push``, ``removed`` or ``pass_failed`` event, or the end of the run), so a push after a failed
lift on a map above the threshold reads "PUSH", not "lift".  A decision against Φ says why, from
what the tree recorded: a push on a map above the threshold follows a failed lift; a lift below it
is by the fingers (their grasp scored well enough), or the tree has no push (or no push policy), or
the pushes since the last lift reached the cap (``max_pushes_before_lift``).

The animation puts two views side by side above a caption: a second, low-resolution simulated
camera at the tree's camera mount (so filming never changes what the tree sees) and, where the
backend offers ``render_overview`` (the PyBullet cell does), a perspective view of the whole cell
with its arm, table and bins, seen from behind the arm as the camera view is (the bin on the arm's
left is on the left in both).  Frames are taken every :data:`FILM_PERIOD` simulated seconds and
played :data:`FRAME_MS` milliseconds each; the last frame, held :data:`RESULT_MS`, shows the result.
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

from behaviours.base import AFFORDANCE, FRAME, PHI
from cell.cell import Cell
from cell.report import run_times, tree_and_policy, tree_pushes, verdict
from skills.perception.overlay import Decision, text_panel, write_phi_overlay
from skills.policy.actions import push_angle_rad

#: Simulated seconds between two frames of the animation.
FILM_PERIOD = 0.25
#: How long each frame shows, milliseconds (a multiple of 10: GIF delays are centiseconds); 100 ms
#: for 0.25 s plays the run at 2.5 times its simulated speed.
FRAME_MS = 100
#: How long the last frame (the result) shows, milliseconds.
RESULT_MS = 4000
#: Size of each of the two views, pixels (width, height).
VIEW_SIZE = (320, 240)
#: Colour of the verdict on the last frame: a success, a stop (RGB).
SUCCESS_RGB, STOPPED_RGB = (120, 255, 120), (255, 170, 80)
#: Left and right margin of the result's panel on the last frame, pixels.
RESULT_MARGIN = 24
#: Height of the caption band under the views, pixels.
CAPTION_PX = 24
#: How far beyond the face's half width the overlay draws the finger pads of a turned suction lift, m.
FINGER_MARK_MARGIN = 0.01
#: Events that say what the tree did after judging a map, with the action the overlay names.
DECISION_EVENTS = {"lift_attempt": "lift", "push": "push", "removed": "remove", "pass_failed": "no operation"}

_FONT = cv2.FONT_HERSHEY_SIMPLEX


class RunRecorder:
    """Writes ``DIR/overlays/decision_NNN.png`` for every Φ evaluation and films ``DIR/run.gif``.

    Args:
        cell: the running cell (simulated backend).
        directory: the report folder.
        film: whether to film the animation.
    """

    def __init__(self, cell: Cell, directory: Path, film: bool = True) -> None:
        self.cell = cell
        self.directory = directory
        (directory / "overlays").mkdir(parents=True, exist_ok=True)
        self.decisions = 0
        #: The decision label of each overlay written, in order (e.g. "decision: LIFT (a red object)").
        self.labels: list[str] = []
        self.frames: list[np.ndarray] = []
        self._next_film = 0.0
        self._camera = None
        self._overview = None
        self._pending: tuple | None = None  # the judged map waiting for its decision
        self._last_action = ""
        self._lift_failed = False  # the last operation was a lift that failed
        self._pushes_since_lift = 0  # push events since the last lift_attempt
        self._finger_score: float | None = None  # the score of the latest finger grasp chosen
        self._tree_pushes = tree_pushes(cell.root)
        if film:
            if not getattr(cell.sim, "arm_visuals", True):
                raise RuntimeError("a film of the run needs the arm's visual meshes; this cell was built without them")
            from dataclasses import replace

            from robots.pybullet.camera import SimCamera

            width, height = VIEW_SIZE
            mount = replace(cell.scenario.layout().camera, width=width, height_px=height, depth_noise=0.0,
                            missing_depth=0.0)
            self._camera = SimCamera(cell.sim.world, mount)
            self._overview = getattr(cell.sim, "render_overview", None)
            has_pixels = hasattr(cell.sim, "overview_pixels")
            self._bin_labels = self._overview_labels() if self._overview is not None and has_pixels else []
            cell.sim.world.on_post_step(self._film)
        cell.on_event(self._on_event)
        self._blackboard = cell.blackboard  # the cell's own client, in its namespace

    # -- overlays ----------------------------------------------------------------------------------
    def _on_event(self, event: dict) -> None:
        name = event["event"]
        if name == "phi":
            self._write_pending(Decision("no operation", "judged again"))
            bb = self._blackboard
            record = self.cell.record
            title = f"decision {self.decisions} | op {record.operations + 1} | t {event['t']:.1f} s"
            self._pending = (self.decisions, bb.get(FRAME), bb.get(AFFORDANCE), bb.get(PHI), title)
            self.decisions += 1
        elif name in DECISION_EVENTS:
            self._last_action = DECISION_EVENTS[name]
            if self._pending is not None:
                self._write_pending(self._decision(event))
            self._lift_failed = False
            if name == "push":
                self._pushes_since_lift += 1
            elif name == "lift_attempt":
                self._pushes_since_lift = 0
                if event.get("mode") == "fingers":
                    self._last_action = "finger lift"
        elif name == "lift_failed":
            self._lift_failed = True
        elif name == "finger_grasp":
            self._finger_score = float(event["score"])

    def _decision(self, event: dict) -> Decision:
        """The overlay's :class:`Decision` for a decision event, with its marks in the judged frame."""
        name = event["event"]
        if name == "lift_attempt":
            cls = event.get("object_class")
            what = f"a {cls} object" if cls else ""
            why = "" if self._pending[3].above_threshold else self._why_lift_below_threshold(event)
            return Decision("finger lift" if event.get("mode") == "fingers" else "lift",
                            "; ".join(part for part in (what, why) if part), pixel=tuple(event["pixel"]),
                            finger_pixels=self._finger_pixels(event))
        if name == "push":
            frame, phi = self._pending[1], self._pending[3]
            angle, distance = push_angle_rad(int(event["direction"])), float(event["distance"])
            start = np.array([*event["start"], 0.0])
            end = start + distance * np.array([math.cos(angle), math.sin(angle), 0.0])
            why = "; the last lift failed" if self._lift_failed and phi.above_threshold else ""
            return Decision("push", f"{distance * 100:.1f} cm along the arrow{why}",
                            pixel=frame.project(start), end_pixel=frame.project(end))
        if name == "removed":
            return Decision("remove", str(event.get("object", "")))
        return Decision(DECISION_EVENTS[name], str(event.get("reason", "")))

    def _why_lift_below_threshold(self, event: dict) -> str:
        services = self.cell.services
        return lift_below_threshold_reason(event.get("mode"), self._tree_pushes, services.policy is not None,
                                           services.max_pushes_before_lift, self._pushes_since_lift,
                                           self._finger_score)

    def _finger_pixels(self, event: dict) -> tuple | None:
        """Where the finger pads close in the judged frame, for a suction lift that turns the fingers
        to the face (``closing_yaw_deg``): half the face's width plus FINGER_MARK_MARGIN either side."""
        if "closing_yaw_deg" not in event or event.get("position") is None:
            return None
        frame, yaw = self._pending[1], math.radians(float(event["closing_yaw_deg"]))
        half = float(event.get("face_width", 0.05)) / 2 + FINGER_MARK_MARGIN
        axis = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        centre = np.asarray(event["position"], float)
        return frame.project(centre + half * axis), frame.project(centre - half * axis)

    def _write_pending(self, decision: Decision) -> None:
        if self._pending is None:
            return
        index, frame, affordance, phi, title = self._pending
        self._pending = None
        self.labels.append(decision.label)
        write_phi_overlay(self.directory / "overlays" / f"decision_{index:03d}.png", frame.rgb, affordance, phi,
                          title, decision)

    # -- animation ---------------------------------------------------------------------------------
    def _overview_labels(self) -> list[tuple[str, tuple[int, int]]]:
        """Bin names and where to write them in the overview: just beyond the rim of each bin nearer
        the viewer (the lower of the two rims across x in the image)."""
        labels = []
        for b in self.cell.scenario.layout().bins:
            rims = np.array([[b.center[0] + side * (b.size[0] / 2 + 0.03), b.center[1], 0.0] for side in (1, -1)])
            row, col = max(self.cell.sim.overview_pixels(rims, *VIEW_SIZE), key=lambda pixel: pixel[0])
            labels.append((b.name, (int(col), int(row))))
        return labels

    def _film(self) -> None:
        now = self.cell.robot.clock.now()
        if now + 1e-9 < self._next_film:
            return
        self._next_film = now + FILM_PERIOD
        views = [_label(self._camera.capture().rgb, "top camera")]
        if self._overview is not None:
            overview = self._overview(*VIEW_SIZE)
            for name, (x, y) in self._bin_labels:
                _centred_text(overview, f"bin {name}", x, y)
            views.append(_label(overview, "cell"))
        record = self.cell.record
        caption = (f"t {now:5.1f} s   operations {record.operations}   lifted {record.lifts_succeeded}"
                   + (f"   last: {self._last_action}" if self._last_action else ""))
        self.frames.append(np.vstack([np.hstack(views), _caption(caption, len(views) * VIEW_SIZE[0])]))

    def result_frame(self, report: dict) -> np.ndarray:
        """The animation's last frame: the last filmed views, dimmed, with the run's result over
        them (the verdict, the objects sorted, the operations, the tree and the times) and the last
        caption under them."""
        last = self.frames[-1]
        height, width = VIEW_SIZE[1], last.shape[1]
        views = (last[:height] * 0.3).astype(np.uint8)
        colour = SUCCESS_RGB if report["success"] else STOPPED_RGB
        pushes, attempts = report["pushes"], report["lift_attempts"]
        lines = [(verdict(report), colour),
                 (f"objects {report['objects_total']}: sorted correctly {report['objects_sorted_correctly']}, "
                  f"picked {report['objects_picked']}, lost {report['objects_lost']}", (255, 255, 255)),
                 (f"operations {report['operations']}: {pushes} push{'es' if pushes != 1 else ''}, "
                  f"{attempts} lift attempt{'s' if attempts != 1 else ''}, {report['lifts_succeeded']} succeeded",
                  (255, 255, 255)),
                 (tree_and_policy(report), (200, 200, 200)), (run_times(report), (200, 200, 200))]
        panel = text_panel(lines, width - 2 * RESULT_MARGIN, scale=0.5)
        top = max(0, (height - panel.shape[0]) // 2)
        shown = panel[: height - top]
        views[top: top + shown.shape[0], RESULT_MARGIN: RESULT_MARGIN + shown.shape[1]] = shown
        return np.vstack([views, last[height:]])

    def write_animation(self, report: dict | None = None) -> Path | None:
        """``DIR/run.gif`` of the filmed frames, :data:`FRAME_MS` ms each, looping (None if nothing
        was filmed), ending with :meth:`result_frame` of ``report`` held :data:`RESULT_MS` ms (when
        given).  Also writes the overlay of a map judged last, labelled "stop" (the run ended)."""
        reason = self.cell.record.stop_reason
        self._write_pending(Decision("stop", reason or "the run ended"))
        if not self.frames:
            return None
        from PIL import Image

        frames = self.frames + ([self.result_frame(report)] if report is not None else [])
        durations = [FRAME_MS] * len(self.frames) + ([RESULT_MS] if report is not None else [])
        path = self.directory / "run.gif"
        first, *rest = (Image.fromarray(frame) for frame in frames)
        first.save(path, save_all=True, append_images=rest, duration=durations, loop=0)
        return path


def lift_below_threshold_reason(mode: str | None, tree_pushes: bool, has_policy: bool, push_cap: int | None,
                                pushes_since_lift: int, finger_score: float | None = None) -> str:
    """Why a tree lifted although Φ was below the threshold, from what it recorded: the lift's
    ``mode`` ("fingers": the finger grasp map found a grasp, ``finger_score``), whether the tree can
    push at all, whether the cell has a push policy, and the pushes since the last lift against
    the cell's ``push_cap`` (``max_pushes_before_lift``)."""
    if mode == "fingers":
        score = f" (grasp score {finger_score:.2f})" if finger_score is not None else ""
        return f"Phi below the threshold: the fingers instead of the cup{score}"
    if not tree_pushes:
        return "Phi below the threshold: this tree never pushes"
    if not has_policy:
        return "Phi below the threshold: no push policy"
    if push_cap is not None and pushes_since_lift >= push_cap:
        return f"Phi below the threshold: {pushes_since_lift} pushes since the last lift (the cap)"
    return "Phi below the threshold: the tree lifts anyway (its own rule)"


def _label(view: np.ndarray, text: str) -> np.ndarray:
    """``view`` with ``text`` in its top-left corner, white on a dark band."""
    (width, height), baseline = cv2.getTextSize(text, _FONT, 0.4, 1)
    view[: height + baseline + 6, : width + 8] //= 3
    cv2.putText(view, text, (4, height + 3), _FONT, 0.4, (255, 255, 255), 1, cv2.LINE_AA)
    return view


def _centred_text(view: np.ndarray, text: str, x: int, y: int) -> None:
    """``text`` centred on pixel (x, y) of ``view``, black on a light band (on the grey table)."""
    (width, height), baseline = cv2.getTextSize(text, _FONT, 0.35, 1)
    x0, y0 = max(0, x - width // 2), max(0, y - height // 2)
    view[max(0, y0 - 2): y0 + height + baseline, max(0, x0 - 3): x0 + width + 3] = (235, 235, 235)
    cv2.putText(view, text, (x0, y0 + height), _FONT, 0.35, (0, 0, 0), 1, cv2.LINE_AA)


def _caption(text: str, width: int) -> np.ndarray:
    """A black band ``width`` pixels wide with ``text`` in white, one clean stroke (no outline)."""
    band = np.zeros((CAPTION_PX, width, 3), np.uint8)
    (_, height), _ = cv2.getTextSize(text, _FONT, 0.5, 1)
    cv2.putText(band, text, (8, (CAPTION_PX + height) // 2), _FONT, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
    return band
