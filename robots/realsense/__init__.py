"""The RGB-D camera backend: an Intel RealSense over ``pyrealsense2`` (pinned 2.59.1.11053, extra ``camera``).

- :mod:`robots.realsense.camera` -- :class:`~robots.realsense.camera.RealSenseCamera`, a
  :class:`robots.interface.Camera` reading one ``rs.pipeline`` whether its source is a connected
  camera (serial number) or a recording; depth aligned to colour, intrinsics and depth units from
  the device.
- :mod:`robots.realsense.feeder` -- :class:`~robots.realsense.feeder.SoftwareDeviceRecorder`, which
  turns :class:`robots.interface.RGBDFrame` s (e.g. the simulated camera's) into frames of a
  librealsense ``software_device`` and records them, so the pipeline code runs with no camera;
  :class:`~robots.realsense.feeder.SoftwareDeviceCamera`, a live camera that passes another
  camera's frames (the simulated one's) through a software device, ``rs.align`` and the same
  frame conversion.

``import pyrealsense2`` needs the system library libusb-1.0 (Debian package ``libusb-1.0-0``;
``make`` installs it).  Nothing else in ``robots`` imports this package, so the simulation runs
without pyrealsense2.
"""

from robots.realsense.camera import CameraStreamSettings, RealSenseCamera, RealSenseError
from robots.realsense.feeder import SoftwareDeviceCamera, SoftwareDeviceRecorder, record_frames

__all__ = [
    "CameraStreamSettings", "RealSenseCamera", "RealSenseError", "SoftwareDeviceCamera", "SoftwareDeviceRecorder",
    "record_frames",
]
