"""The push environment (paper-sim experiment, one step per push), its scenes, and the external policy."""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from py_trees.common import Status

import cell.envs  # noqa: F401  (registers the environment)
from behaviours.pushing import ChoosePush
from cell.envs import ProceduralClutter, SceneJitter, ShippedScenes
from cell.errors import UserError
from cell.scenario import load_scenario, parse_resolution
from skills.policy.policies import ExternalPushPolicy
from skills.policy.reward import push_reward

STAIRCASE = "scenarios/situations/staircase.yaml"  # Φ starts at ~0.65: the first decision is a push


def test_check_env_passes_on_the_registered_environment(make_env):
    env = make_env.registered(scenes=STAIRCASE, max_operations=3)  # short tests of a jittered scene
    try:
        check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()


def test_step_rewards_phi_and_ends_at_the_operations_budget(make_env):
    env = make_env(ShippedScenes.from_paths([STAIRCASE]), max_operations=2)
    try:
        observation, info = env.reset(seed=4)
        assert env.observation_space.contains(observation) and info["action_mask"].shape == (8192,)
        rewards, done = [], False
        while not done:
            action = int(np.flatnonzero(info["action_mask"])[0])
            observation, reward, terminated, truncated, info = env.step(action)
            done = terminated or truncated
            rewards.append(reward)
            if info["phi_after"] is None:
                assert reward == -1.0
            else:
                assert reward == push_reward(info["phi_before"], info["phi_after"])
        assert truncated and not terminated and info["operations"] == 2 and info["phi_after"] is None
        with pytest.raises(RuntimeError, match="reset"):
            env.step(0)
    finally:
        env.close()


def test_sensor_presets_are_drawn_per_scene_and_checked(make_env):
    env = make_env(ShippedScenes.from_paths([STAIRCASE]), max_operations=1, sensors=("ideal", "d435"))
    try:
        drawn = {env.reset(seed=seed)[1]["sensor"] for seed in range(6)}
        assert drawn == {"ideal", "d435"}
        assert env.cell.scenario.cell.camera.sensor == env._info()["sensor"]
    finally:
        env.close()
    with pytest.raises(ValueError, match="d999"):
        make_env("packed", sensors=("d999",))


def test_the_decision_resolution_renders_and_decides_at_that_size(make_env):
    env = make_env(ShippedScenes.from_paths([STAIRCASE]), max_operations=1, resolution=(160, 120))
    try:
        observation, info = env.reset(seed=2)
        assert info["resolution"] == (160, 120) and env.policy.request.frame.shape == (120, 160)
        assert env.observation_space.contains(observation)  # the same 5 x 32 x 32 patch, in metres
        assert env.policy.request.patch.size_px == 32  # 0.155 m of table: 128 px at 640 x 480
    finally:
        env.close()
    scenario = load_scenario(STAIRCASE)
    with pytest.raises(UserError, match="another aspect ratio than cell.camera's 640x480"):
        scenario.with_overrides(resolution=(320, 200))
    with pytest.raises(UserError, match="below the smallest, 160x120"):
        scenario.with_overrides(resolution=(80, 60))
    assert parse_resolution("320X240") == (320, 240)
    with pytest.raises(ValueError, match="give WIDTHxHEIGHT"):
        parse_resolution("320")


def test_choose_push_waits_for_the_host_without_an_action(new_cell):
    policy = ExternalPushPolicy()
    cell = new_cell.from_scenario(load_scenario(STAIRCASE), seed=0, policy="none", protocol="paper-sim")
    cell.services.policy = policy
    try:
        while not policy.waiting:
            cell.tick()
        choose = next(b for b in cell.root.iterate() if isinstance(b, ChoosePush))
        for _ in range(3):  # no action: the tree waits, the request stays the same
            request = policy.request
            assert choose.status is Status.RUNNING and choose.feedback_message == "waiting for the host's push"
            cell.tick()
            assert policy.request is request and cell.record.pushes == 0
        assert request.observation.shape == (5, 32, 32) and request.action_mask.any()
        policy.set_action(int(np.flatnonzero(request.action_mask)[0]))
        cell.tick()
        assert choose.status is Status.SUCCESS and not policy.waiting and cell.record.pushes == 1
        with pytest.raises(ValueError, match="8191"):
            policy.set_action(8192)
    finally:
        cell.close()


def test_procedural_clutter_is_seeded_and_challenging():
    source = ProceduralClutter()
    first, again = source.sample(np.random.default_rng(3)), source.sample(np.random.default_rng(3))
    assert first == dataclasses.replace(again, source=first.source)
    assert first != source.sample(np.random.default_rng(4))
    assert len(first.objects) == 11 and first.protocol == "paper-sim" and first.limits.max_operations == 30
    sides = np.array([obj.size[:2] for obj in first.objects])
    assert sides.min() >= 0.03 - 1e-9 and sides.max() <= 0.06 + 1e-9


def test_jitter_moves_a_scene_rigidly_inside_the_workspace():
    scenario = load_scenario("scenarios/situations/pairs.yaml")
    moved = SceneJitter(shift_m=0.01, turn_deg=10).apply(scenario, np.random.default_rng(0))
    before = np.array([obj.position[:2] for obj in scenario.objects])
    after = np.array([obj.position[:2] for obj in moved.objects])
    assert np.allclose(_distances(before), _distances(after), atol=1e-4) and not np.allclose(before, after)
    turns = {round(b.rpy[2] - a.rpy[2], 9) for a, b in zip(scenario.objects, moved.objects, strict=True)}
    assert len(turns) == 1 and abs(turns.pop()) <= math.radians(10)
    assert [obj.position[2] for obj in moved.objects] == [obj.position[2] for obj in scenario.objects]


def _distances(xy: np.ndarray) -> np.ndarray:
    """Pairwise distances of the points ``xy`` (n, 2)."""
    return np.linalg.norm(xy[:, None] - xy[None], axis=-1)


def test_two_environments_in_one_process_under_sync_vector_env(make_env):
    envs = gym.vector.SyncVectorEnv([lambda: make_env(ShippedScenes.from_paths([STAIRCASE]),
                                                       max_operations=3) for _ in range(2)])
    try:
        observations, infos = envs.reset(seed=[1, 2])
        assert observations.shape == (2, 5, 32, 32)
        namespaces = {env.cell.namespace for env in envs.envs}
        assert len(namespaces) == 2, "each environment has its own cell"
        for _ in range(2):
            masks = infos["action_mask"]
            actions = np.array([int(np.flatnonzero(mask)[0]) for mask in masks])
            observations, rewards, terminated, truncated, infos = envs.step(actions)
            assert observations.shape == (2, 5, 32, 32) and set(rewards.tolist()) <= {-1.0, 1.0}
        pushes = [env.cell.record.pushes for env in envs.envs]
        assert pushes == [2, 2], "each cell made its own two pushes"
    finally:
        envs.close()
