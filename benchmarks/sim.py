"""Speed of the simulated cell: physics real-time factor and camera capture time.

Run from the repository root: ``python benchmarks/sim.py``.  The last line is one JSON object:

- ``physics_rtf``: simulated seconds per wall second with the UR5 + hand moving and 11 objects on
  the table, headless (target >= 20);
- ``capture_ms_640x480`` / ``capture_ms_320x240``: one RGB-D capture, ms;
- ``peak_rss_mb``: peak resident memory of the process, MiB.
"""

from __future__ import annotations

import json
import resource
import time

import numpy as np

from robots.interface import JointTrajectory
from robots.layout import CameraMount, CellLayout
from robots.pybullet import build_sim_cell
from robots.pybullet.objects import random_objects


def sweep(q0: np.ndarray, duration: float, dt: float) -> JointTrajectory:
    """A smooth back-and-forth motion of the shoulder and elbow (keeps the servos busy)."""
    t = np.arange(0.0, duration + dt / 2, dt)
    phase = 0.5 * (1 - np.cos(2 * np.pi * t / duration))
    q = np.repeat(q0[None, :], len(t), axis=0)
    q[:, 0] += 0.6 * phase
    q[:, 1] += 0.3 * phase
    return JointTrajectory(t, q, np.gradient(q, t, axis=0))


def physics_rtf(seconds: float = 10.0) -> float:
    objects = random_objects(np.random.default_rng(0), 11, (0.5, 0.0), (0.3, 0.3))
    cell = build_sim_cell(objects=objects, settle=1.0)
    try:
        cell.arm.follow(sweep(cell.arm.joint_positions(), seconds, cell.robot.control_period))
        start = time.perf_counter()
        cell.world.advance(seconds)
        return seconds / (time.perf_counter() - start)
    finally:
        cell.close()


def capture_ms(width: int, height: int, repeats: int = 10) -> float:
    layout = CellLayout(camera=CameraMount(width=width, height_px=height))
    objects = random_objects(np.random.default_rng(1), 11, (0.5, 0.0), (0.3, 0.3))
    cell = build_sim_cell(layout, objects)
    try:
        camera = cell.robot.camera
        camera.capture()
        start = time.perf_counter()
        for _ in range(repeats):
            camera.capture()
        return (time.perf_counter() - start) / repeats * 1e3
    finally:
        cell.close()


def main() -> None:
    result = {
        "physics_rtf": round(physics_rtf(), 1),
        "capture_ms_640x480": round(capture_ms(640, 480), 1),
        "capture_ms_320x240": round(capture_ms(320, 240), 1),
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
