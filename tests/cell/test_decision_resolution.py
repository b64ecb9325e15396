"""The decision resolution (``cell.camera.width/height``): the push patch covers the same table area
in the same 32 x 32 cells at 640 x 480 and 320 x 240, and the decision picks the same lift point."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks import resolution as benchmark
from cell.scenes.sources import procedural_source
from skills.perception.phi import evaluate_phi
from skills.policy.patch import PATCH_CELLS, extract_patch
from skills.workspace import workspace_mask


def _pixel_of(frame, point: np.ndarray) -> tuple[int, int]:
    """Image pixel (row, col) of the world ``point`` in ``frame``."""
    camera_T_world = np.linalg.inv(frame.world_T_camera)
    x, y, z = camera_T_world[:3, :3] @ point + camera_T_world[:3, 3]
    k = frame.intrinsics
    return int(round(k.fy * y / z + k.cy)), int(round(k.fx * x / z + k.cx))


def test_the_patch_covers_the_same_table_area_at_both_resolutions(new_cell):
    scenario = procedural_source("clutter").sample(np.random.default_rng(3))
    patches, crops = [], []
    for width, height in benchmark.RESOLUTIONS:
        with new_cell.from_scenario(scenario, seed=3, policy="none", protocol="paper-sim",
                                    resolution=(width, height)) as cell:
            frame = cell.robot.camera.capture()
            assert frame.shape == (height, width)
            affordance = cell.services.affordance(frame) * workspace_mask(frame, cell.services.layout)
            phi = evaluate_phi(affordance, cell.services.phi, frame)
            if not patches:  # the 640 x 480 map's p_M, on the table plane, seen by both frames
                centre = frame.deproject(*phi.p_max, depth=float(frame.depth[phi.p_max]))
            rc = _pixel_of(frame, centre)
            patches.append(extract_patch(frame, affordance, rc))
            crops.append(extract_patch(frame, affordance, rc, side_m=2 * patches[0].side_m) if width == 320 else None)
    full, low = patches
    assert full.observation.shape == low.observation.shape == (5, PATCH_CELLS, PATCH_CELLS)
    assert (full.size_px, low.size_px) == (128, 64)
    assert full.cell_m == pytest.approx(low.cell_m) == pytest.approx(0.00483, abs=1e-4)
    height_full, height_low = full.observation[3] * 0.1, low.observation[3] * 0.1  # metres above the table
    assert height_full.max() > 0.02  # objects in the patch: the comparison means something
    assert np.median(np.abs(height_full - height_low)) < 0.001
    assert np.mean(np.abs(height_full - height_low)) < 0.002  # metres; 0.3 mm when written
    assert np.mean(np.abs(full.observation[:3] - low.observation[:3])) < 0.05  # colour, [0, 1]
    # a patch of twice the side (what 128 px are at 320 x 240) differs: the test can tell areas apart
    assert np.mean(np.abs(height_full - crops[1].observation[3] * 0.1)) > 5 * np.mean(np.abs(height_full - height_low))


@pytest.mark.parametrize("seed", [0, 9])
def test_the_decision_picks_the_same_lift_point_at_both_resolutions(simulation, seed):
    scenario = procedural_source("procedural").sample(np.random.default_rng(seed))
    result = benchmark.compare_map(scenario, seed)
    assert result["lift_agrees"], result
    assert result["lift_distance_m"] < benchmark.LIFT_TOLERANCE_M
    if result["push"] is not None:  # Φ below the threshold: the committed DQN pushes the same way
        assert result["push"]["same_direction"], result
