"""The tests of an evaluation: which scene, seed and policy each episode runs, and running them
(one after the other, in local processes, or as Ray tasks); each episode is one run of the real
behaviour tree through :class:`~cell.cell.Cell`."""

from __future__ import annotations

import multiprocessing
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cell.cell import Cell
from cell.distributed import map_on_ray
from cell.judge import UNKNOWN, lost_objects
from cell.scenario import load_scenario
from cell.scenes.sources import DEFAULT_JITTER, paper_sim

#: Names the command accepts for a policy -> the name the cell knows.
POLICY_ALIASES = {"static": "none", "none": "none", "random": "random", "dqn": "dqn"}
#: How a policy is reported (the cell's name -> the paper's).
REPORTED_NAME = {"none": "static", "random": "random", "dqn": "dqn"}


@dataclass(frozen=True)
class Episode:
    """One test to run: ``policy`` (the cell's name) on scenario ``path`` with ``seed`` under
    ``protocol``, moved by the seeded jitter when ``jitter``; ``overrides`` are further
    ``Scenario.with_overrides`` keywords of every test (the sensor, the backend, weight files, the
    decision resolution)."""

    index: int
    policy: str
    path: str
    seed: int
    protocol: str
    jitter: bool
    overrides: dict[str, Any] = field(default_factory=dict)


def plan_episodes(paths: Sequence[Path], policies: Sequence[str], episodes: int, seed: int, protocol: str,
                  jitter: bool, overrides: dict[str, Any] | None = None) -> list[Episode]:
    """Episode k of every policy on file k mod len(paths) with seed ``seed + k``, policy by policy."""
    return [Episode(k, policy, str(paths[k % len(paths)]), seed + k, protocol, jitter, dict(overrides or {}))
            for policy in policies for k in range(episodes)]


def run_episode(episode: Episode) -> dict:
    """Run one test through the cell; its per-episode row (no event log; ``lost``: the objects lost
    from the workspace and the operation that moved each out, :func:`cell.judge.lost_objects`)."""
    scenario = load_scenario(episode.path)
    if episode.protocol == "paper-sim":
        scenario = paper_sim(scenario)
    if episode.jitter:
        scenario = DEFAULT_JITTER.apply(scenario, np.random.default_rng(episode.seed))
    scenario = scenario.with_overrides(policy=episode.policy, protocol=episode.protocol, **episode.overrides)
    with Cell(scenario, episode.seed) as cell:
        report = cell.run()
    return {
        "policy": REPORTED_NAME[episode.policy],
        "episode": episode.index,
        "scenario": episode.path,
        "scenario_name": report["scenario_name"],
        "seed": episode.seed,
        "sensor": report["sensor"],
        **{key: report[key] for key in ("success", "stop_reason", "operations", "pushes", "lift_attempts",
                                        "lifts_succeeded", "lift_attempts_by_mode", "lifts_succeeded_by_mode",
                                        "objects_total", "objects_picked", "objects_removed",
                                        "objects_lost", "phi_history", "sim_seconds", "wall_seconds")},
        "phi_increments": phi_increments(report["events"]),
        "lost": lost_objects(report["objects"]) if report["objects_lost"] != UNKNOWN else UNKNOWN,
    }


def phi_increments(events: Iterable[dict]) -> list[float]:
    """Φ after minus Φ before, for every push followed by another evaluated map."""
    increments, before, pushed = [], None, False
    for event in events:
        if event["event"] == "phi":
            if pushed and before is not None:
                increments.append(round(event["phi"] - before, 4))
            before, pushed = event["phi"], False
        elif event["event"] == "push":
            pushed = True
    return increments


def evaluate(episodes: Sequence[Episode], workers: int = 1, show_progress: bool = True,
             ray_address: str | None = None) -> list[dict]:
    """Run ``episodes`` (in ``workers`` processes when > 1, or as Ray tasks on the cluster at
    ``ray_address`` when it is not None: "" starts a local Ray); the rows in the order of ``episodes``."""
    if ray_address is not None:
        return map_on_ray(_run_in_one_thread, episodes, ray_address, "eval (ray)", show_progress)
    from tqdm import tqdm

    bar = tqdm(total=len(episodes), unit="test", desc="eval", disable=not show_progress)
    rows: list[dict] = []
    try:
        if workers <= 1:
            _one_thread()
            for episode in episodes:
                rows.append(run_episode(episode))
                bar.update(1)
        else:
            context = multiprocessing.get_context("spawn")
            with context.Pool(workers, initializer=_one_thread) as pool:
                for row in pool.imap(run_episode, episodes):
                    rows.append(row)
                    bar.update(1)
    finally:
        bar.close()
    return rows


def _one_thread() -> None:
    """Each episode process uses one core (the Q-network and the affordance model)."""
    import torch

    torch.set_num_threads(1)


def _run_in_one_thread(episode: Episode) -> dict:
    _one_thread()
    return run_episode(episode)
