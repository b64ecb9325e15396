"""Pictures of a run while it goes: an affordance overlay per decision and an animation of the scene.

The overlays come from the frames the tree itself captured (read from the blackboard when Φ is
evaluated) and are labelled with the decision the tree took next (the following ``lift_attempt``,
``push``, ``removed`` or ``pass_failed`` event, or the end of the run), so a push after a failed
lift on a map above the threshold reads "PUSH", not "lift".

The animation puts two views side by side above a caption: a second, low-resolution simulated
camera at the tree's camera mount (so filming never changes what the tree sees) and, where the
backend offers ``render_overview`` (the PyBullet cell does), a perspective view of the whole cell
with its arm, table and bins.  Frames are taken every :data:`FILM_PERIOD` simulated seconds and
played :data:`FRAME_MS` milliseconds each.
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

from behaviours.base import AFFORDANCE, FRAME, PHI
from cell.cell import Cell
from skills.perception.overlay import Decision, write_phi_overlay
from skills.policy.actions import push_angle_rad

#: Simulated seconds between two frames of the animation.
FILM_PERIOD = 0.25
#: How long each frame shows, milliseconds (a multiple of 10: GIF delays are centiseconds); 100 ms
#: for 0.25 s plays the run at 2.5 times its simulated speed.
FRAME_MS = 100
#: Size of each of the two views, pixels (width, height).
VIEW_SIZE = (320, 240)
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
        elif name == "lift_failed":
            self._lift_failed = True

    def _decision(self, event: dict) -> Decision:
        """The overlay's :class:`Decision` for a decision event, with its marks in the judged frame."""
        name = event["event"]
        if name == "lift_attempt":
            cls = event.get("object_class")
            return Decision("lift", f"a {cls} object" if cls else "", pixel=tuple(event["pixel"]),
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
        return Decision(DECISION_EVENTS[name], str(event.get("reason", ""))[:60])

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
        """Bin names and where to write them in the overview (just beyond each bin's near rim)."""
        labels = []
        for b in self.cell.scenario.layout().bins:
            near_rim = np.array([b.center[0] + b.size[0] / 2 + 0.03, b.center[1], 0.0])
            row, col = self.cell.sim.overview_pixels(near_rim, *VIEW_SIZE)[0]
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

    def write_animation(self) -> Path | None:
        """``DIR/run.gif`` of the filmed frames, :data:`FRAME_MS` ms each, looping (None if nothing
        was filmed).  Also writes the overlay of a map judged last, labelled "stop" (the run ended)."""
        reason = self.cell.record.stop_reason
        self._write_pending(Decision("stop", reason[:60] if reason else "the run ended"))
        if not self.frames:
            return None
        from PIL import Image

        path = self.directory / "run.gif"
        first, *rest = (Image.fromarray(frame) for frame in self.frames)
        first.save(path, save_all=True, append_images=rest, duration=FRAME_MS, loop=0)
        return path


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
