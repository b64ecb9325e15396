"""The RealSense camera's one pipeline path, run with no camera: frames rendered by the simulated
camera go through a librealsense software_device, are recorded, and come back through rs.pipeline
and rs.align as RGBDFrames."""

from __future__ import annotations

import numpy as np
import pytest

rs = pytest.importorskip("pyrealsense2")

from robots.layout import CameraMount, CellLayout  # noqa: E402
from robots.pybullet.objects import ObjectSpec  # noqa: E402
from robots.realsense import (  # noqa: E402
    CameraStreamSettings,
    RealSenseCamera,
    RealSenseError,
    SoftwareDeviceCamera,
    record_frames,
)
from robots.realsense.feeder import depth_to_z16  # noqa: E402

W, H = 320, 240


@pytest.fixture(scope="module")
def sim_frames():
    """Three frames of the simulated camera over a few objects (the arm moves nothing: the scene settles)."""
    from robots.pybullet import build_sim_cell

    layout = CellLayout(camera=CameraMount(width=W, height_px=H))
    objects = [ObjectSpec(name="box", cls="red", shape="box", size=(0.05, 0.04, 0.03), position=(0.5, 0.05, None)),
               ObjectSpec(name="cyl", cls="blue", shape="cylinder", size=(0.03, 0.03, 0.06),
                          position=(0.45, -0.08, None))]
    cell = build_sim_cell(layout, objects, settle=0.3)
    try:
        frames = []
        for _ in range(3):
            frames.append(cell.robot.camera.capture())
            cell.world.advance(0.05)
        return frames
    finally:
        cell.close()


def test_depth_to_z16_rounds_to_units_and_marks_missing():
    z = depth_to_z16(np.array([0.7004, 0.7006, np.nan, -1.0, 0.0, 70.0], np.float32), 0.001)
    assert z.tolist() == [700, 701, 0, 0, 0, 65535]


def test_simulated_frames_come_back_through_the_pipeline(sim_frames, tmp_path):
    path = record_frames(tmp_path / "sim.db3", sim_frames, fps=30)
    settings = CameraStreamSettings(width=W, height=H, fps=30)
    with RealSenseCamera.from_recording(path, sim_frames[0].world_T_camera, settings) as camera:
        assert camera.depth_units == pytest.approx(0.001, rel=1e-6)
        np.testing.assert_allclose(camera.intrinsics.K, sim_frames[0].intrinsics.K, atol=1e-4)
        assert (camera.intrinsics.width, camera.intrinsics.height) == (W, H)
        for sent in sim_frames:
            got = camera.capture()
            assert got.rgb.dtype == np.uint8 and got.depth.dtype == np.float32
            assert got.shape == (H, W)
            np.testing.assert_array_equal(got.rgb, sent.rgb)
            valid = sent.depth > 0
            assert valid.mean() > 0.9
            # rs.align re-projects every depth pixel into the colour image: with one viewpoint it lands
            # where it was, quantised to the 1 mm z16 unit; its pixel rounding leaves a few holes (0)
            kept = got.depth > 0
            assert not np.any(kept & ~valid)
            assert kept.sum() >= 0.9 * valid.sum()
            assert np.abs(got.depth[kept] - sent.depth[kept]).max() <= 0.0005 + 1e-6
            np.testing.assert_allclose(got.world_T_camera, sent.world_T_camera)
            assert got.meta["frame_number"] >= 1
        with pytest.raises(RealSenseError, match="recording has ended after 3 frames"):
            camera.capture()


class _Replay:
    """A Camera that returns prepared frames in turn (the simulated camera's, rendered once)."""

    def __init__(self, frames):
        self.frames = list(frames)
        self.intrinsics = self.frames[0].intrinsics

    def capture(self):
        return self.frames.pop(0)


def test_live_software_device_camera_passes_frames_through_librealsense(sim_frames):
    calibrated = np.eye(4)
    calibrated[:3, 3] = [0.1, 0.2, 0.3]
    camera = SoftwareDeviceCamera(_Replay(sim_frames), world_T_camera=calibrated)
    try:
        np.testing.assert_allclose(camera.intrinsics.K, sim_frames[0].intrinsics.K, atol=1e-4)
        for n, sent in enumerate(sim_frames, 1):
            got = camera.capture()
            assert got.meta["frame_number"] == n and got.t == sent.t
            np.testing.assert_array_equal(got.rgb, sent.rgb)
            kept, valid = got.depth > 0, sent.depth > 0
            assert not np.any(kept & ~valid) and kept.sum() >= 0.9 * valid.sum()
            assert np.abs(got.depth[kept] - sent.depth[kept]).max() <= 0.0005 + 1e-6
            np.testing.assert_array_equal(got.world_T_camera, calibrated)
    finally:
        camera.close()
        camera.close()
    with pytest.raises(RealSenseError, match="closed"):
        camera.capture()


def test_repeat_playback_starts_over(sim_frames, tmp_path):
    path = record_frames(tmp_path / "one.db3", sim_frames[:1], fps=15)
    with RealSenseCamera.from_recording(path, np.eye(4), CameraStreamSettings(W, H, 15), repeat=True) as camera:
        first, second = camera.capture(), camera.capture()
    np.testing.assert_array_equal(first.rgb, second.rgb)


def test_wrong_resolution_names_the_source_and_the_request(sim_frames, tmp_path):
    path = record_frames(tmp_path / "sim.db3", sim_frames[:1])
    with pytest.raises(RealSenseError, match=r"sim\.db3.*640x480 30 fps"):
        RealSenseCamera.from_recording(path, np.eye(4), CameraStreamSettings(640, 480, 30))


def test_missing_serial_gives_a_clear_error():
    with pytest.raises(RealSenseError, match=r"serial '0123456789': no such camera connected"):
        RealSenseCamera.from_serial("0123456789", np.eye(4))


def test_missing_recording_gives_a_clear_error(tmp_path):
    with pytest.raises(RealSenseError, match="no such file"):
        RealSenseCamera.from_recording(tmp_path / "absent.db3", np.eye(4))


def test_unreadable_bag_names_the_file(tmp_path):
    bag = tmp_path / "old.bag"
    bag.write_text("not a bag")
    with pytest.raises(RealSenseError, match=r"old\.bag': cannot convert it to old\.db3"):
        RealSenseCamera.from_recording(bag, np.eye(4))
    with pytest.raises(RealSenseError, match="expected a file ending in .db3 or .bag"):
        RealSenseCamera.from_recording(tmp_path / "video.mp4", np.eye(4))
