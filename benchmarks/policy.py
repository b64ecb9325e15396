"""Speed of active exploration: the push Q-network, one push decision, the training environment.

Run from the repository root: ``python benchmarks/policy.py``.  Everything runs on one core
(``torch.set_num_threads(1)``).  The last line is one JSON object:

- ``qnet_ms``: one forward pass of the committed push Q-network on a 5 x 32 x 32 patch, ms (median);
- ``decision_ms``: one push decision of the cell without the capture: affordance map (analytic,
  640 x 480), Φ, patch, Q-network and the choice of the push, ms (median over the maps of a scene);
- ``env_steps_per_s``: steps (pushes) per second of ``pickcell/PushToPick-v0`` on the fast path
  (decisions at ``FAST_RESOLUTION``, 160 x 120: ``pickcell train-push --resolution 160x120``) with
  random pushes starting inside the image, resets included (each step simulates the push and the
  next capture); ``env_steps_per_s_by_resolution``: the same at 640 x 480 (the scenes' own) and
  at the fast path;
- ``sim_s_per_step``: simulated seconds per step on the fast path (the arm's motion from one
  observation pose to the next: to the push, down, the sweep, up and back out of the camera's view);
  ``physics_ms_per_step``: the wall time of its physics steps (``SimWorld.step``: Bullet's step at
  240 Hz with the arm's servo and the hand's controllers), ms per step;
  ``physics_bound_steps_per_s``: 1000 / ``physics_ms_per_step``, the step rate if everything but the
  physics took no time: the most that cheaper capture, maps, planning or ticking can give;
- ``env_steps_per_s_parallel``: the fast path with two environments in worker processes
  (:class:`cell.training.collectors.ProcessCollectors`, what ``pickcell train-push --envs 2
  --round-episodes 4`` runs: 8 episodes, each to the next free process), pushes of both per second
  of wall time, process start-up excluded;
- ``step_breakdown``: the share of a step's time per stage (:mod:`cell.profiling`: capture, point
  cloud, map, Φ, patch, network, planning, physics, build, other) on the fast path, over steps that
  also run the Q-network on each observation as the learner does, and ``step_ms``: the mean step of
  that pass, ms;
- ``capture_ms_by_resolution``: one render of the staircase scene at 640 x 480, 320 x 240 and
  160 x 120 (what a lower decision resolution saves on the capture alone), ms (median).

The breakdown lines are printed before the JSON line.
"""

from __future__ import annotations

import contextlib
import functools
import json
import statistics
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import torch

from cell.cell import Cell
from cell.envs import PUSH_TO_PICK_ID, PushToPickEnv
from cell.profiling import StepProfiler
from cell.training.collectors import ENV_STREAM, CollectorSettings, ProcessCollectors, seed_of
from cell.training.episodes import EpisodeTask
from robots.pybullet.world import PHYSICS_HZ, SimWorld
from skills.perception.phi import evaluate_phi
from skills.policy.patch import extract_patch
from skills.workspace import workspace_mask

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "scenarios" / "situations" / "staircase.yaml"
QNET_WEIGHTS = ROOT / "skills" / "policy" / "weights" / "push_dqn.pt"
#: The decision resolution of the fast path, (width, height) px.
FAST_RESOLUTION = (160, 120)


def _median_ms(function, repeats: int) -> float:
    function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times) * 1e3


def qnet_and_decision_ms(repeats: int = 30) -> tuple[float, float]:
    """The Q-network alone and a whole decision, on the first capture of the staircase scene."""
    with Cell.from_scenario(SCENE, policy="dqn", protocol="paper-sim") as cell:
        services = cell.services
        frame = cell.robot.camera.capture()
        rng = np.random.default_rng(0)

        def decide() -> None:
            affordance = services.affordance(frame) * workspace_mask(frame, services.layout)
            phi = evaluate_phi(affordance, services.phi)
            services.policy.choose(frame, affordance, phi.p_max, rng)

        affordance = services.affordance(frame) * workspace_mask(frame, services.layout)
        observation = extract_patch(frame, affordance, evaluate_phi(affordance, services.phi).p_max).observation
        qnet = _median_ms(lambda: services.policy.model.q_values(observation), repeats * 10)
        return qnet, _median_ms(decide, repeats)


@contextlib.contextmanager
def physics_clock() -> Iterator[dict[str, float]]:
    """While inside: the wall time (``seconds``) and the number (``steps``) of every physics step
    (:meth:`SimWorld.step`: the simulator's step with the arm's servo and the hand's controllers) of
    every simulated cell of this process."""
    spent = {"seconds": 0.0, "steps": 0}
    step = SimWorld.step

    def timed(world: SimWorld) -> None:
        start = time.perf_counter()
        step(world)
        spent["seconds"] += time.perf_counter() - start
        spent["steps"] += 1

    SimWorld.step = timed
    try:
        yield spent
    finally:
        SimWorld.step = step


def env_steps(steps: int = 40, resolution: tuple[int, int] | None = FAST_RESOLUTION) -> dict[str, float]:
    """One environment deciding at ``resolution`` (None: the scenes' own) for ``steps`` random
    pushes: ``per_s`` (pushes per second), ``physics_ms`` (the wall time of its physics steps per
    push, ms) and ``sim_s`` (the simulated time per push, s: the arm's motion from one observation
    pose to the next)."""
    import gymnasium as gym

    env = gym.make(PUSH_TO_PICK_ID, scenes="mixed", resolution=resolution)
    rng = np.random.default_rng(0)
    try:
        with physics_clock() as physics:
            start = time.perf_counter()
            _, info = env.reset(seed=0)
            for _ in range(steps):
                _, _, terminated, truncated, info = env.step(int(rng.choice(np.flatnonzero(info["action_mask"]))))
                if terminated or truncated:
                    _, info = env.reset()
            wall = time.perf_counter() - start
        return {"per_s": steps / wall, "physics_ms": physics["seconds"] / steps * 1e3,
                "sim_s": physics["steps"] / PHYSICS_HZ / steps}
    finally:
        env.close()


def env_steps_per_s_parallel(envs: int = 2, episodes: int = 8, pushes: int = 10) -> float:
    """Pushes per second of ``envs`` fast-path environments in worker processes playing ``episodes``
    episodes of at most ``pushes`` random pushes, each to the next free process (one round of
    ``--round-episodes episodes / envs``; resets included, process start-up excluded)."""
    factory = functools.partial(PushToPickEnv, "mixed", resolution=FAST_RESOLUTION)
    collectors = ProcessCollectors(CollectorSettings(size=envs), factory, base_channels=8)
    try:
        collectors.play([EpisodeTask(-1 - i, i, i, 1.0, 1) for i in range(envs)])  # start-up and imports
        start = time.perf_counter()
        tasks = [EpisodeTask(k, seed_of(0, ENV_STREAM, k), k, 1.0, pushes) for k in range(episodes)]
        total = sum(len(played.pushes) for played in collectors.play(tasks))
        return total / (time.perf_counter() - start)
    finally:
        collectors.close()


def step_breakdown(steps: int = 15) -> tuple[dict[str, float], float]:
    """Shares of a step's time per stage and the mean step (ms), random pushes, the committed
    Q-network run on every observation (as a learner acting greedily would)."""
    import gymnasium as gym

    from skills.policy.qnet import load_weights

    model = load_weights(QNET_WEIGHTS)
    env = gym.make(PUSH_TO_PICK_ID, scenes="mixed", resolution=FAST_RESOLUTION)
    rng = np.random.default_rng(1)
    profiler = StepProfiler()
    try:
        observation, info = env.reset(seed=1)

        def step(observation, info):
            model.q_values(observation)
            observation, _, terminated, truncated, info = env.step(int(rng.choice(np.flatnonzero(info["action_mask"]))))
            return env.reset() if terminated or truncated else (observation, info)

        start = time.perf_counter()
        for _ in range(steps):
            observation, info = profiler.run(step, observation, info)
        return profiler.fractions(), (time.perf_counter() - start) / steps * 1e3
    finally:
        env.close()


def _render(cell: Cell, renderer: int, width: int | None = None, height: int | None = None):
    """The cell's camera view rendered by ``renderer`` at width x height (default the camera's), without
    the depth noise: an RGBDFrame when at the camera's resolution (for the map), else None."""
    from robots.interface import RGBDFrame
    from robots.pybullet.bullet import pb
    from robots.pybullet.camera import FAR, NEAR

    mount = cell.scenario.layout().camera
    width, height = width or mount.width, height or mount.height_px
    world_T_camera = mount.world_T_camera()
    eye, forward, up = world_T_camera[:3, 3], world_T_camera[:3, 2], -world_T_camera[:3, 1]
    view = pb.computeViewMatrix(eye.tolist(), (eye + forward).tolist(), up.tolist())
    projection = pb.computeProjectionMatrixFOV(mount.fov_y, width / height, NEAR, FAR)
    _, _, rgba, zbuffer, _ = pb.getCameraImage(width, height, view, projection, renderer=renderer,
                                               flags=pb.ER_NO_SEGMENTATION_MASK, physicsClientId=cell.sim.world.client)
    if (width, height) != (mount.width, mount.height_px):
        return None
    zbuffer = np.asarray(zbuffer, np.float32).reshape(height, width)
    depth = (FAR * NEAR / (FAR - (FAR - NEAR) * zbuffer)).astype(np.float32)  # as robots/pybullet/camera.py
    depth[zbuffer >= 1.0] = 0.0
    rgb = np.asarray(rgba, np.uint8).reshape(height, width, 4)[:, :, :3].copy()
    return RGBDFrame(rgb, depth, cell.robot.camera.intrinsics, world_T_camera, t=0.0)


def capture_ms_by_resolution(repeats: int = 5) -> dict[str, float]:
    """One render of the staircase scene's camera view at three resolutions, ms (median)."""
    from robots.pybullet.bullet import pb

    with Cell.from_scenario(SCENE, policy="none", protocol="paper-sim") as cell:
        return {f"{w}x{h}": round(_median_ms(lambda w=w, h=h: _render(cell, pb.ER_TINY_RENDERER, w, h), repeats), 1)
                for w, h in ((640, 480), (320, 240), (160, 120))}


def main() -> None:
    torch.set_num_threads(1)
    qnet, decision = qnet_and_decision_ms()
    fractions, step_ms = step_breakdown()
    for stage, share in fractions.items():
        print(f"{stage:12s} {share:6.1%}  {share * step_ms:7.1f} ms")
    full, fast = env_steps(resolution=None), env_steps()
    by_resolution = {"640x480": round(full["per_s"], 2), "x".join(map(str, FAST_RESOLUTION)): round(fast["per_s"], 2)}
    result = {"qnet_ms": round(qnet, 2), "decision_ms": round(decision, 1),
              "env_steps_per_s": by_resolution["x".join(map(str, FAST_RESOLUTION))],
              "env_steps_per_s_by_resolution": by_resolution,
              "sim_s_per_step": round(fast["sim_s"], 3), "physics_ms_per_step": round(fast["physics_ms"], 1),
              "physics_bound_steps_per_s": round(1e3 / fast["physics_ms"], 2),
              "env_steps_per_s_parallel": round(env_steps_per_s_parallel(), 2),
              "step_ms": round(step_ms, 1), "step_breakdown": fractions,
              "capture_ms_by_resolution": capture_ms_by_resolution()}
    print(json.dumps(result))


if __name__ == "__main__":
    main()
