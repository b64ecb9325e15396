"""Speed and accuracy of the motion skills.

Run from the repository root: ``python benchmarks/motion.py``.  The last line is one JSON object:

- ``ik_ms``: one warm-started IK solve (targets 10 mm apart, the previous solution as seed), ms
  (target <= 0.3);
- ``ruckig_us``: one time-optimal 6-DOF Ruckig calculation, µs;
- ``fk_err_mm``: largest Pinocchio-vs-PyBullet tool-frame error over random configurations, mm;
- ``pick_sim_s``: simulated time of one steady-state pick-and-place cycle of an isolated box with
  a 0.5 m carry — from a bin the hand has risen out of, pick, carry to the other bin, release and
  rise out of it — with the production
  limits (``MotionLimits.fast()``), s (target <= 2.5); the arm passes its via points at speed and
  the hand moves during the arm's motions where that is safe (``skills.grasp``, *Cycle time*);
- ``picks_per_hour``: 3600 / ``pick_sim_s`` (target >= 1440);
- ``time_optimal_ratio``: executed time of the arm segments (each to its via point or its end)
  over the sum of their Ruckig time-optimal durations (target <= 1.15);
- ``pick_wall_s``: wall time of that cycle, headless, s (target <= 0.25);
- ``pick_steps``: the cycle's steps and their simulated durations, s (a step that runs motions
  together is one entry).
"""

from __future__ import annotations

import json
import time

import numpy as np
from ruckig import InputParameter, Ruckig, Trajectory

from robots.description import ARM_JOINTS, TOOL_FRAME, arm_with_hand_urdf
from robots.pybullet import ObjectSpec, build_sim_cell
from robots.pybullet.bullet import pb
from skills.grasp import GraspSkill
from skills.grasp_modes.suction import SuctionMode
from skills.kinematics import Kinematics
from skills.lift_point import lift_point_from_pixel
from skills.limits import MotionLimits
from skills.motion import ArmMotions, pose
from skills.steps import ArmMotionStep, ParallelStep, SequenceStep, Step, run_steps


def ik_ms(kin: Kinematics, n: int = 2000) -> float:
    q = np.array([0.0, -1.6, 1.8, -1.77, -1.571, 0.0])
    centre = kin.fk(q, "cup_tip")[:3, 3]
    radius = 0.10  # m; consecutive targets 10 mm apart along the circle
    angles = np.arange(n) * (0.01 / radius)
    targets = [pose(centre + [radius * (np.cos(a) - 1), radius * np.sin(a), 0.0]) for a in angles]
    start = time.perf_counter()
    for target in targets:
        result = kin.ik(target, q, "cup_tip")
        q = result.q
    return (time.perf_counter() - start) / n * 1e3


def ruckig_us(n: int = 2000) -> float:
    rng = np.random.default_rng(0)
    otg, trajectory = Ruckig(6), Trajectory(6)
    inp = InputParameter(6)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [3.15] * 6, [15.0] * 6, [150.0] * 6
    goals = rng.uniform(-2, 2, size=(n, 6))
    start = time.perf_counter()
    for goal in goals:
        inp.target_position = goal.tolist()
        otg.calculate(inp, trajectory)
    return (time.perf_counter() - start) / n * 1e6


def fk_err_mm(kin: Kinematics, n: int = 100) -> float:
    client = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(arm_with_hand_urdf()), useFixedBase=True, physicsClientId=client)
        index = {pb.getJointInfo(body, i, physicsClientId=client)[1].decode(): i
                 for i in range(pb.getNumJoints(body, physicsClientId=client))}
        tool_link = next(i for i in range(pb.getNumJoints(body, physicsClientId=client))
                         if pb.getJointInfo(body, i, physicsClientId=client)[12].decode() == TOOL_FRAME)
        rng = np.random.default_rng(1)
        worst = 0.0
        for _ in range(n):
            q = rng.uniform(-np.pi, np.pi, 6)
            for name, value in zip(ARM_JOINTS, q, strict=True):
                pb.resetJointState(body, index[name], value, physicsClientId=client)
            state = pb.getLinkState(body, tool_link, computeForwardKinematics=True, physicsClientId=client)
            worst = max(worst, float(np.linalg.norm(np.array(state[4]) - kin.fk(q, TOOL_FRAME)[:3, 3])))
        return worst * 1e3
    finally:
        pb.disconnect(client)


def arm_motions(steps: list[Step]) -> list[ArmMotionStep]:
    """The arm motion steps in ``steps``, inside sequences and parallel steps too."""
    found: list[ArmMotionStep] = []
    for step in steps:
        if isinstance(step, ArmMotionStep):
            found.append(step)
        elif isinstance(step, SequenceStep | ParallelStep):
            found.extend(arm_motions(list(step.steps)))
    return found


def pick_cycle(kin: Kinematics) -> dict:
    box = ObjectSpec("box", "box", (0.05, 0.05, 0.05), "red", (0.5, 0.0, None))
    cell = build_sim_cell(objects=[box])
    try:
        robot = cell.robot
        motions = ArmMotions(robot, kin, MotionLimits.fast())
        grasp = GraspSkill(robot, motions)
        left, right = cell.world.layout.bins
        # the steady state: the previous pick ended with a release in a bin (and the rise out of it)
        assert run_steps(robot, [grasp.move_to_bin(right), grasp.release(right)]).success
        frame = robot.camera.capture()
        row, col = frame.project(np.array([0.5, 0.0, 0.05]))
        lift = lift_point_from_pixel(frame, (int(round(row)), int(round(col))), robot.hand.geometry.cup_radius,
                                     robot.hand.geometry.max_seal_angle)
        suction = SuctionMode(grasp)
        steps = suction.pick_steps(lift) + suction.place_steps(suction.placement(lift, left))
        start = time.perf_counter()
        report = run_steps(robot, steps)
        wall = time.perf_counter() - start
        if not report.success:
            raise RuntimeError(f"the benchmark pick failed: {report.message}")
        (state,) = cell.ground_truth()
        if state.location != f"bin:{left.name}":
            raise RuntimeError(f"the benchmark box ended in {state.location}")
        arm_steps = arm_motions(steps)
        executed = sum(s.executed_duration for s in arm_steps)
        optimal = sum(s.planned_duration for s in arm_steps)
        return {
            "pick_sim_s": round(report.duration, 3),
            "picks_per_hour": round(3600.0 / report.duration),
            "time_optimal_ratio": round(executed / optimal, 3),
            "pick_wall_s": round(wall, 3),
            "pick_steps": {name: round(t, 3) for name, t in report.step_times},
        }
    finally:
        cell.close()


def main() -> None:
    kin = Kinematics()
    result = {
        "ik_ms": round(ik_ms(kin), 4),
        "ruckig_us": round(ruckig_us(), 2),
        "fk_err_mm": round(fk_err_mm(kin), 6),
        **pick_cycle(kin),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
