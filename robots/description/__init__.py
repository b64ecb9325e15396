"""The robot description shared by the simulator and the kinematics: UR5 + composite hand.

The UR5 comes from the installed ``example-robot-data`` package (found through its installed file
list, since its wheel ships no Python loader); its ``package://`` mesh paths are resolved to that
installation at run time.  The composite hand (``composite_hand.urdf`` beside this file) is joined
to the arm's ``tool0`` by a fixed joint, giving one URDF that PyBullet and Pinocchio both load.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import re
import tempfile
from pathlib import Path

import numpy as np

from robots.interface import HandGeometry

__all__ = [
    "ARM_JOINTS",
    "COMPOSITE_HAND",
    "CUP_TIP_FRAME",
    "FINGER_JOINTS",
    "FINGER_MID_FRAME",
    "FINGER_TIP_FRAME",
    "ROD_JOINT",
    "TOOL_FRAME",
    "arm_with_hand_urdf",
    "arm_with_hand_urdf_text",
    "links_with_mesh_visuals",
    "example_robot_data_share",
    "ur5_velocity_limits",
]

#: The UR5's six revolute joints, base to wrist.
ARM_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
FINGER_JOINTS = ("finger_left_joint", "finger_right_joint")
ROD_JOINT = "rod_joint"
TOOL_FRAME = "tool0"
CUP_TIP_FRAME = "cup_tip"
FINGER_MID_FRAME = "finger_mid"
FINGER_TIP_FRAME = "finger_tip"

#: Dimensions of ``composite_hand.urdf`` (keep the two in step).  Vacuum: 60 kPa over a 16 mm
#: rim radius cup gives ~48 N of holding force.
COMPOSITE_HAND = HandGeometry(
    finger_max_width=0.110,
    finger_tip_z=0.090,
    rod_travel=0.075,
    cup_tip_z_retracted=0.040,
    cup_radius=0.016,
    max_seal_angle=np.radians(30.0),
    vacuum_force=60e3 * np.pi * 0.016**2,
)

_HAND_URDF = Path(__file__).with_name("composite_hand.urdf")
_PACKAGE_PREFIX = "package://example-robot-data/"


@functools.lru_cache(maxsize=1)
def example_robot_data_share() -> Path:
    """The installed ``share/example-robot-data`` folder (holds ``robots/ur_description``)."""
    try:
        files = importlib.metadata.files("example-robot-data") or []
    except importlib.metadata.PackageNotFoundError as exc:
        raise RuntimeError(
            "the 'example-robot-data' package is not installed; it provides the UR5 model "
            "(pip install -c constraints.txt example-robot-data)"
        ) from exc
    for f in files:
        s = str(f).replace("\\", "/")
        if s.endswith("robots/ur_description/urdf/ur5_joint_limited_robot.urdf"):
            urdf = Path(str(f.locate()))
            return urdf.parents[3]
    raise RuntimeError("example-robot-data is installed but holds no ur5_joint_limited_robot.urdf")


def _arm_urdf_text() -> str:
    share = example_robot_data_share()
    text = (share / "robots/ur_description/urdf/ur5_joint_limited_robot.urdf").read_text()
    return text.replace(_PACKAGE_PREFIX, str(share) + "/")


def _hand_body_text() -> str:
    """The hand's links and joints, without the <robot> wrapper and XML header."""
    text = _HAND_URDF.read_text()
    text = re.sub(r"<\?xml[^>]*\?>", "", text)
    inner = re.search(r"<robot[^>]*>(.*)</robot>", text, flags=re.S)
    if inner is None:
        raise RuntimeError(f"{_HAND_URDF} holds no <robot> element")
    return inner.group(1)


@functools.lru_cache(maxsize=1)
def arm_with_hand_urdf_text() -> str:
    """URDF text of the UR5 with the composite hand fixed at tool0, meshes as absolute paths."""
    mount = (
        '  <joint name="tool0_hand_joint" type="fixed">\n'
        '    <parent link="tool0"/><child link="hand_palm"/><origin xyz="0 0 0" rpy="0 0 0"/>\n'
        "  </joint>\n"
    )
    arm = _arm_urdf_text()
    return arm.replace("</robot>", _hand_body_text() + mount + "</robot>")


def links_with_mesh_visuals() -> tuple[str, ...]:
    """Names of the links whose visual shapes are meshes (what ``arm_with_hand_urdf(False)`` leaves out)."""
    links = re.findall(r'<link name="([^"]+)"\s*>(.*?)</link>', arm_with_hand_urdf_text(), flags=re.S)
    return tuple(name for name, body in links if re.search(r"<visual>(?:(?!</visual>).)*<mesh ", body, flags=re.S))


@functools.lru_cache(maxsize=2)
def arm_with_hand_urdf(mesh_visuals: bool = True) -> Path:
    """Path of the combined URDF, written once per content into the temp folder.

    ``mesh_visuals=False``: without the COLLADA visual meshes of the UR5's links (PyBullet then draws
    their collision meshes; the hand's visual shapes stay), for a simulated cell whose camera never
    sees the arm: parsing the COLLADA files is nearly all of the ~0.25 s PyBullet takes to load the
    robot.  Collisions and dynamics are the same.
    """
    text = arm_with_hand_urdf_text()
    if not mesh_visuals:
        text = re.sub(r"<visual>(?:(?!</visual>).)*<mesh (?:(?!</visual>).)*</visual>", "", text, flags=re.S)
    digest = hashlib.sha1(text.encode()).hexdigest()[:12]
    path = Path(tempfile.gettempdir()) / f"pickcell-ur5-hand-{digest}.urdf"
    if not path.exists():
        tmp = path.with_suffix(f".{id(text)}.tmp")
        tmp.write_text(text)
        tmp.replace(path)
    return path


@functools.lru_cache(maxsize=1)
def _velocity_limits() -> tuple[float, ...]:
    text = _arm_urdf_text()
    limits = []
    for name in ARM_JOINTS:
        joint = re.search(rf'<joint name="{name}".*?</joint>', text, flags=re.S)
        limit = re.search(r'velocity="([0-9.]+)"', joint.group(0)) if joint else None
        if limit is None:
            raise RuntimeError(f"joint {name} has no velocity limit in the UR5 URDF")
        limits.append(float(limit.group(1)))
    return tuple(limits)


def ur5_velocity_limits() -> np.ndarray:
    """Joint velocity limits of the six arm joints from the URDF, rad/s."""
    return np.array(_velocity_limits())
