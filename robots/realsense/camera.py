"""An Intel RealSense RGB-D camera as a :class:`robots.interface.Camera`, over one ``rs.pipeline``.

The same code opens a connected camera (``rs.config.enable_device(serial)``) or a recording
(``rs.config.enable_device_from_file(path)``, played back not in real time -- set on the device
``config.resolve`` returns, before ``pipeline.start`` -- so that no frame is dropped while the
caller is busy); from then on both are the same: the pipeline streams depth
(z16) and colour (rgb8) at the configured resolution and rate, ``rs.align(rs.stream.color)``
re-projects each depth frame into the colour camera, and a frame comes out as an
:class:`~robots.interface.RGBDFrame` whose depth is float32 metres (z16 x the depth sensor's
``depth_units``, 0 where the camera has no reading) and whose intrinsics are the colour stream's,
read from the device.

Facts of pyrealsense2 2.59 this relies on (checked without a camera):

- Recordings are ROS 2 bags (``.db3``): ``rs.recorder`` refuses any other extension.  A legacy
  ROS 1 ``.bag`` is converted once with ``rs.context().convert_bag_to_db3`` (done here, beside
  the original, when a ``.bag`` is opened).
- A live ``rs.software_device`` added to a context with ``add_to(ctx)`` is not listed by
  ``ctx.query_devices()`` (whatever product-line mask is asked for), so a pipeline cannot open it;
  the software device is instead recorded (:mod:`robots.realsense.feeder`) and the recording is
  opened here -- the path librealsense's own "Record software-device" test takes.
- ``pipeline.start`` with a serial that is not connected fails with the bare "No device
  connected"; this class checks the serial against ``query_devices()`` first and names it.
- ``rs.align`` maps each depth pixel's footprint into the colour image and rounds it to pixels;
  even when both streams share one viewpoint (a recording of the simulated camera) about 5 % of
  the pixels, in a regular pattern, get no depth (0, "no reading"), and the others keep their
  value to the z16 quantum.
- The colour stream's distortion model and coefficients are not applied (the interface's model is
  a pinhole); they are kept in ``RGBDFrame.meta["distortion"]``.  D400 colour streams are nearly
  distortion-free at their default calibration.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyrealsense2 as rs

from robots.interface import CameraIntrinsics, Clock, RGBDFrame

__all__ = ["CameraStreamSettings", "RealSenseCamera", "RealSenseError", "frames_to_rgbd", "intrinsics_of"]

#: Recording formats the pipeline plays back.
RECORDING_SUFFIXES = (".db3", ".bag")


class RealSenseError(RuntimeError):
    """The camera cannot be opened or stopped delivering frames (the message names the source)."""


@dataclass(frozen=True)
class CameraStreamSettings:
    """What the pipeline asks the RealSense device for: the depth and colour streams' size and rate.

    Attributes:
        width, height: image size in pixels, the same for depth and colour (depth is aligned to
            colour anyway; a D435 offers e.g. 640 x 480 and 1280 x 720 for both).
        fps: frames per second of both streams.
        timeout: seconds :meth:`RealSenseCamera.capture` waits for a frame before failing.
    """

    width: int = 640
    height: int = 480
    fps: int = 30
    timeout: float = 2.0


def intrinsics_of(profile: rs.video_stream_profile) -> tuple[CameraIntrinsics, dict]:
    """The pinhole model (K in pixels) of a stream and its distortion {"model", "coeffs"}."""
    i = profile.get_intrinsics()
    K = np.array([[i.fx, 0.0, i.ppx], [0.0, i.fy, i.ppy], [0.0, 0.0, 1.0]])
    return CameraIntrinsics(K, int(i.width), int(i.height)), {"model": str(i.model), "coeffs": list(i.coeffs)}


class RealSenseCamera:
    """A RealSense (or a recording of one) giving registered colour + metric depth.

    Build it with :meth:`from_serial` or :meth:`from_recording`; both run the same pipeline.

    Args:
        source: a serial number, or the path of a recording (``.db3``, or ``.bag``).
        world_T_camera: 4x4 pose of the colour optical frame in the world (from the calibration
            file written by ``pickcell calibrate``).
        settings: resolution, frame rate and capture timeout.
        clock: stamps each frame with ``clock.now()`` s; without one, the device's frame
            timestamp in seconds.
        repeat: a recording starts over at its end instead of failing (ignored for a camera).
    """

    def __init__(self, source: str | Path, world_T_camera: np.ndarray, settings: CameraStreamSettings | None = None,
                 clock: Clock | None = None, repeat: bool = False) -> None:
        self.settings = settings or CameraStreamSettings()
        self.world_T_camera = np.asarray(world_T_camera, float).copy()
        self._clock = clock
        self._context = rs.context()
        self._recording = _recording_path(source)
        self.source = str(self._recording) if self._recording is not None else str(source)
        s = self.settings
        config = rs.config()
        if self._recording is not None:
            config.enable_device_from_file(str(self._recording), repeat)
        else:
            config.enable_device(self._connected_serial(str(source)))
        config.enable_stream(rs.stream.depth, s.width, s.height, rs.format.z16, s.fps)
        config.enable_stream(rs.stream.color, s.width, s.height, rs.format.rgb8, s.fps)
        self._pipeline = rs.pipeline(self._context)
        try:
            # Resolving first gives the device the pipeline will start: a recording is switched to
            # non-real-time playback before its first frame is sent (set after start, the first
            # frame pair is lost), so that playback waits for the reader instead of dropping frames.
            device = config.resolve(rs.pipeline_wrapper(self._pipeline)).get_device()
            if device.is_playback():
                device.as_playback().set_real_time(False)
            profile = self._pipeline.start(config)
        except RuntimeError as error:
            raise RealSenseError(f"RealSense {self.source}: cannot stream depth z16 + colour rgb8 at "
                                 f"{s.width}x{s.height} {s.fps} fps: {error}") from None
        device = profile.get_device()
        self._running = True
        self.depth_units = float(device.first_depth_sensor().get_depth_scale())  # metres per z16 unit
        self.serial = device.get_info(rs.camera_info.serial_number)
        colour = profile.get_stream(rs.stream.color).as_video_stream_profile()
        self._intrinsics, self._distortion = intrinsics_of(colour)
        self._align = rs.align(rs.stream.color)
        self.frames_read = 0

    @classmethod
    def from_serial(cls, serial: str, world_T_camera: np.ndarray, settings: CameraStreamSettings | None = None,
                    clock: Clock | None = None) -> RealSenseCamera:
        """Open the connected camera with this serial number (printed on it; ``rs-enumerate-devices``)."""
        return cls(serial, world_T_camera, settings, clock)

    @classmethod
    def from_recording(cls, path: str | Path, world_T_camera: np.ndarray, settings: CameraStreamSettings | None = None,
                       clock: Clock | None = None, repeat: bool = False) -> RealSenseCamera:
        """Play back a recording (``.db3``, or a ``.bag`` converted on the way) as the camera."""
        if _recording_path(path) is None:
            raise RealSenseError(f"RealSense recording {str(path)!r}: expected a file ending in "
                                 f"{' or '.join(RECORDING_SUFFIXES)}")
        return cls(path, world_T_camera, settings, clock, repeat)

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return self._intrinsics

    def capture(self) -> RGBDFrame:
        """The next frame pair, depth aligned to colour; raises RealSenseError when none comes in time
        (a recording that has ended, a camera unplugged)."""
        if not self._running:
            raise RealSenseError(f"RealSense {self.source}: the camera is closed")
        ok, frames = self._pipeline.try_wait_for_frames(int(self.settings.timeout * 1000))
        if not ok:
            what = "the recording has ended" if self._recording is not None else "no frame arrived"
            raise RealSenseError(f"RealSense {self.source}: {what} after {self.frames_read} frames "
                                 f"(waited {self.settings.timeout:g} s)")
        self.frames_read += 1
        t = self._clock.now() if self._clock is not None else None
        return frames_to_rgbd(frames, self._align, self._intrinsics, self.world_T_camera, t,
                              {"source": self.source, "distortion": self._distortion})

    def close(self) -> None:
        """Stop the pipeline; safe to call twice."""
        if self._running:
            self._running = False
            self._pipeline.stop()

    def __enter__(self) -> RealSenseCamera:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _connected_serial(self, serial: str) -> str:
        connected = [d.get_info(rs.camera_info.serial_number) for d in self._context.query_devices()]
        if serial not in connected:
            raise RealSenseError(f"RealSense serial {serial!r}: no such camera connected (connected: "
                                 f"{', '.join(connected) or 'none'}); check the USB 3 cable or the serial number")
        return serial


def frames_to_rgbd(frames: rs.composite_frame, align: rs.align, intrinsics: CameraIntrinsics,
                   world_T_camera: np.ndarray, t: float | None = None, meta: dict | None = None) -> RGBDFrame:
    """An RGBDFrame of a librealsense frameset of depth (z16) + colour (rgb8): depth aligned to colour
    by ``align`` and scaled by the depth frame's own units (metres per count; 0 stays "no reading").

    ``t`` (s) defaults to the colour frame's device timestamp in seconds; ``meta`` gets the colour
    frame's ``frame_number`` and ``timestamp_ms``."""
    aligned = align.process(frames)
    depth_frame, colour_frame = aligned.get_depth_frame(), aligned.get_color_frame()
    units = np.float32(depth_frame.get_units())
    depth = np.asanyarray(depth_frame.get_data()).astype(np.float32) * units
    rgb = np.array(np.asanyarray(colour_frame.get_data()), dtype=np.uint8)
    stamp_ms = float(colour_frame.get_timestamp())
    meta = {**(meta or {}), "frame_number": int(colour_frame.get_frame_number()), "timestamp_ms": stamp_ms}
    return RGBDFrame(rgb, depth, intrinsics, np.asarray(world_T_camera, float).copy(),
                     t=stamp_ms / 1000.0 if t is None else t, meta=meta)


def _recording_path(source: str | Path) -> Path | None:
    """The .db3 file to play for ``source``, or None when ``source`` is a serial number.

    A ``.bag`` (ROS 1) is converted to a ``.db3`` beside it, once (pyrealsense2 2.59 records and
    plays ROS 2 bags)."""
    path = Path(source)
    if path.suffix.lower() not in RECORDING_SUFFIXES:
        return None
    if not path.is_file():
        raise RealSenseError(f"RealSense recording {str(path)!r}: no such file")
    if path.suffix.lower() == ".db3":
        return path
    converted = path.with_suffix(".db3")
    if not converted.is_file() or converted.stat().st_mtime < path.stat().st_mtime:
        try:
            rs.context().convert_bag_to_db3(str(path), str(converted))
        except RuntimeError as error:
            raise RealSenseError(f"RealSense recording {str(path)!r}: cannot convert it to {converted.name}: "
                                 f"{error}") from None
    return converted
