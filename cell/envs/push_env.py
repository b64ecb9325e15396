"""The paper's simulation experiment as a Gymnasium environment: one step is one push.

The environment drives a whole :class:`~cell.cell.Cell` under the paper-sim protocol, so it runs
the very behaviour tree the evaluation runs (``cell.trees.paper_sim``): observe, affordance, Φ,
remove the object at p_M while Φ > 0.85, otherwise ask the push policy.  The policy is an
:class:`~skills.policy.policies.ExternalPushPolicy`; :meth:`PushToPickEnv.step` hands it the agent's
action and ticks the cell until the tree asks for the next push or the test is over.

- Observation: the 5 x 32 x 32 local patch around p_M (:mod:`skills.policy.patch`): colour and
  affordance in [0, 1], height above the table in units of 0.1 m (bounded by ±2 m: the camera is
  at most 2 m above the table).
- Action: ``Discrete(8192)``, the flat push index (:mod:`skills.policy.actions`).  Every index is
  legal; a push starting outside the image is clipped or refused by the cell (still one operation).
  ``info["action_mask"]`` marks the pushes worth making: they start inside the image, can touch
  something (:func:`~skills.policy.actions.pushes_worth_making`: some cell near the push path stands
  above the table) and carry nothing past the workspace's edge, so a push over empty table under
  its whole path, or one that would shove an object out, is ruled out; when no push is left it
  marks those starting inside the image that carry nothing out (the cell's DQN chooses among the
  same).
- Reward (paper, "Reward design"): +1 if the Φ after the push exceeds the Φ before it by more than
  δ = 0.01, else -1.  When the push spends the last operation the test ends before the cell looks
  again: there is no Φ after it, ``info["phi_after"]`` is None and the reward is -1.
- Episode (paper, "EXPERIMENT"): terminated when 5 objects are removed (a success); truncated when
  the 30 operations (pushes and removals) are spent or the cell stops for another reason.
- ``info``: ``phi`` (Φ of the map the observation comes from), ``removed``, ``operations``,
  ``pushes``, ``success``, ``action_mask``, ``scene``, ``sensor``, ``resolution`` (width, height px);
  after a step also ``phi_before`` and ``phi_after``; after a reset ``skipped_scenes``.

At the end of an episode the observation is the patch of its last decision.
``reset()`` draws the scene and the cell's seed from ``self.np_random`` (``options={"validation":
True}``: a scene of the source's validation set, e.g. ``everyday:validation`` products) and only observes: it runs
the tree up to its first push decision, and a scene where the tree would remove an object first
(Φ already passes) or clears without a single push is skipped (``info["skipped_scenes"]`` counts
them), so after a reset ``info["operations"]``, ``removed`` and ``pushes`` are 0.
Every environment has its own cell (its own blackboard namespace and services), so several can
live in one process, e.g. under ``gymnasium.vector.SyncVectorEnv``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from cell.cell import Cell
from cell.registry import CAMERA_SENSORS
from cell.scenario import Scenario
from cell.scenes.sources import DEFAULT_JITTER, PAPER_SIM_OPERATIONS, SceneJitter, SceneSource, make_scene_source
from skills.policy.actions import NUM_ACTIONS, pushes_worth_making
from skills.policy.patch import HEIGHT_UNIT_M, NUM_CHANNELS, PATCH_CELLS
from skills.policy.policies import ExternalPushPolicy
from skills.policy.reward import push_reward

#: Largest height (m) above or below the table a patch can show (the camera mounts at most 2 m up).
MAX_HEIGHT_M = 2.0
#: Scenes in a row that need no push before reset() gives up.
MAX_SKIPPED_SCENES = 50
#: The simulated cell of every scene: the tree captures only with the arm at its observation pose,
#: out of view, so the arm is built without its visual meshes (the same frames; a scene loads in
#: ~0.25 s less, and a capture with the arm in view would raise).
SIM_SETTINGS = {"arm_visuals": False}


def patch_space() -> spaces.Box:
    """The observation space of the local patch (channels red, green, blue, height, affordance)."""
    low = np.zeros((NUM_CHANNELS, PATCH_CELLS, PATCH_CELLS), np.float32)
    high = np.ones_like(low)
    low[3], high[3] = -MAX_HEIGHT_M / HEIGHT_UNIT_M, MAX_HEIGHT_M / HEIGHT_UNIT_M
    return spaces.Box(low, high, dtype=np.float32)


class PushToPickEnv(gym.Env[np.ndarray, np.int64]):
    """Push until the affordance map is good, remove, repeat: 5 removals within 30 operations.

    Args:
        scenes: where the scenes come from: a :class:`~cell.scenes.sources.SceneSource`, or a name or
            paths for :func:`~cell.scenes.sources.make_scene_source` ("procedural", the default: never a
            shipped scenario, since those are the tests; "mixed", "shipped", scenario files and folders).
        jitter: the rigid move of each draw of a shipped scene (None: exactly as written); ignored
            when ``scenes`` is a SceneSource.
        max_operations: the operations budget of every test (the paper's 30).
        sensors: depth-camera presets (:data:`cell.registry.CAMERA_SENSORS`) to draw one from for each
            scene, uniformly (None: each scene's own, ``ideal`` for the procedural ones); the draw
            comes from ``self.np_random`` after the scene's.  ``info["sensor"]`` names the scene's.
        resolution: (width, height) px every scene's camera renders and its cell decides at (None:
            each scene's own, 640 x 480; ``Scenario.with_overrides(resolution=...)``).  The patch and the push
            are in metres, so a policy trained at one resolution runs at another; a lower one costs
            less per step (``benchmarks/policy.py``).

    Give ``scenes`` by name or paths when the environment is made with ``gymnasium.make``: its
    spec keeps the arguments and copies them to make more environments.
    """

    def __init__(self, scenes: SceneSource | str | list[str] = "procedural",
                 jitter: SceneJitter | None = DEFAULT_JITTER,
                 max_operations: int = PAPER_SIM_OPERATIONS, sensors: Sequence[str] | None = None,
                 resolution: tuple[int, int] | None = None) -> None:
        self.scenes = make_scene_source(scenes, jitter) if isinstance(scenes, (str, list)) else scenes
        self.max_operations = max_operations
        unknown = sorted(set(sensors or ()) - set(CAMERA_SENSORS))
        if unknown or (sensors is not None and not sensors):
            raise ValueError(f"sensors {list(sensors)}: give one or more of {', '.join(CAMERA_SENSORS)}")
        self.sensors = None if sensors is None else tuple(sensors)
        self.resolution = None if resolution is None else (int(resolution[0]), int(resolution[1]))
        self.observation_space = patch_space()
        self.action_space = spaces.Discrete(NUM_ACTIONS)
        self.cell: Cell | None = None
        self.policy = ExternalPushPolicy()
        self._phi_index = 0  # index in the record's phi_history of the Φ the pending push answers

    # -- Gymnasium API ------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        validation = bool((options or {}).get("validation", False))
        for skipped in range(MAX_SKIPPED_SCENES):
            scenario = self.scenes.sample(self.np_random, validation)
            sensor = None if self.sensors is None else self.sensors[int(self.np_random.integers(len(self.sensors)))]
            self._start_cell(scenario, int(self.np_random.integers(2**31 - 1)), sensor)
            if self._run_to_decision() and self.cell.record.operations == 0:
                return self._observation(), self._info(skipped_scenes=skipped)
        raise RuntimeError(f"{MAX_SKIPPED_SCENES} scenes in a row did not start with a push decision; "
                           "the scene source is too easy")

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self.cell is None or not self.policy.waiting:
            raise RuntimeError("call reset() before step(), and again once an episode has ended")
        history = self.cell.record.phi_history
        asked = self._phi_index
        self.policy.set_action(int(action))
        waiting = self._run_to_decision()
        phi_after = history[asked + 1] if len(history) > asked + 1 else None
        reward = -1.0 if phi_after is None else push_reward(history[asked], phi_after)
        terminated = self.cell.record.finished
        truncated = not waiting and not terminated
        info = self._info(phi_before=history[asked], phi_after=phi_after)
        return self._observation(), float(reward), terminated, truncated, info

    def close(self) -> None:
        if self.cell is not None:
            self.cell.close()
            self.cell = None

    # -- driving the cell ------------------------------------------------------------------------------
    def _start_cell(self, scenario: Scenario, seed: int, sensor: str | None = None) -> None:
        self.close()
        scenario = replace(scenario, limits=replace(scenario.limits, max_operations=self.max_operations))
        scenario = scenario.with_overrides(protocol="paper-sim", sensor=sensor, resolution=self.resolution,
                                           backend_settings=SIM_SETTINGS)
        self.policy = ExternalPushPolicy()  # the agent decides
        self.cell = Cell(scenario, seed, policy=self.policy)

    def _run_to_decision(self) -> bool:
        """Tick until the tree waits for a push (True) or the test is over (False)."""
        cell = self.cell
        while not cell.done:
            cell.tick()
            if self.policy.waiting:
                self._phi_index = len(cell.record.phi_history) - 1
                return True
        return False

    def _observation(self) -> np.ndarray:
        return self.policy.request.observation.copy()

    def _action_mask(self) -> np.ndarray:
        """The pushes that start inside the image, can touch something and carry nothing out of the
        workspace (module docstring)."""
        request = self.policy.request
        return pushes_worth_making(request.patch, request.frame.world_T_camera,
                                   self.cell.services.layout.workspace_bounds())

    def _info(self, **extra: Any) -> dict[str, Any]:
        record = self.cell.record
        return {
            "phi": record.phi_history[-1] if record.phi_history else 0.0,
            "removed": record.lifts_succeeded,
            "operations": record.operations,
            "pushes": record.pushes,
            "success": record.finished,
            "action_mask": self._action_mask(),
            "scene": self.cell.scenario.name,
            "sensor": self.cell.scenario.cell.camera.sensor,
            "resolution": (self.cell.scenario.cell.camera.width, self.cell.scenario.cell.camera.height_px),
            **extra,
        }
