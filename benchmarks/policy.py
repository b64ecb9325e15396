"""Speed of active exploration: the push Q-network, one push decision, the training environment.

Run from the repository root: ``python benchmarks/policy.py``.  Everything runs on one core
(``torch.set_num_threads(1)``).  The last line is one JSON object:

- ``qnet_ms``: one forward pass of the committed push Q-network on a 5 x 32 x 32 patch, ms (median);
- ``decision_ms``: one push decision of the cell without the capture: affordance map (analytic,
  640 x 480), Φ, patch, Q-network and the choice of the push, ms (median over the maps of a scene);
- ``env_steps_per_s``: steps (pushes) per second of ``pickcell/PushToPick-v0`` with random pushes
  starting inside the image, resets included (each step simulates the push and the next capture).
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from cell.cell import Cell  # noqa: E402
from cell.envs import PUSH_TO_PICK_ID  # noqa: E402
from skills.perception.phi import evaluate_phi  # noqa: E402
from skills.policy.patch import extract_patch  # noqa: E402
from skills.workspace import workspace_mask  # noqa: E402

SCENE = Path(__file__).resolve().parents[1] / "scenarios" / "situations" / "staircase.yaml"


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


def env_steps_per_s(steps: int = 40) -> float:
    import gymnasium as gym

    env = gym.make(PUSH_TO_PICK_ID, scenes="mixed")
    rng = np.random.default_rng(0)
    try:
        start = time.perf_counter()
        _, info = env.reset(seed=0)
        for _ in range(steps):
            _, _, terminated, truncated, info = env.step(int(rng.choice(np.flatnonzero(info["action_mask"]))))
            if terminated or truncated:
                _, info = env.reset()
        return steps / (time.perf_counter() - start)
    finally:
        env.close()


def main() -> None:
    torch.set_num_threads(1)
    qnet, decision = qnet_and_decision_ms()
    result = {"qnet_ms": round(qnet, 2), "decision_ms": round(decision, 1),
              "env_steps_per_s": round(env_steps_per_s(), 2)}
    print(json.dumps(result))


if __name__ == "__main__":
    main()
