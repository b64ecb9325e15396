"""``pickcell train-push``: train the push Q-network by DQN on the paper's simulation experiment.

Paper, "Training details": RMSProp (momentum 0.9), learning rate 1e-3 decaying to 2.5e-4,
discount 0.6, exploration ε from 1 down to 0.2, reward ±1 from Φ (:mod:`cell.envs.push_env`).  The
environment runs the real paper-sim tree; scenes are procedural only (:mod:`cell.envs.scenes`,
"procedural": clutters of 11 boxes, packed masses like the challenging set, tight arrangements of
mixed toy blocks): no shipped scenario file under ``scenarios/`` is ever a training scene (they are
the test scenes; the trainer refuses them).

Validation: every ``validation_every`` gradient updates (and at the end), the greedy policy (argmax
of Q over the allowed pushes, no exploration) plays ``validation_scenes`` procedural scenes drawn
from seeds no training run uses (:func:`cell.envs.scenes.validation_seeds`, the same scenes every
time); its score is (success rate, mean removals, fewer operations), compared in that order.  The
weights that score best so far are kept as ``best.pt`` + ``best.json``, each validation is a row of
``validation.csv``.  It costs about 10 s of simulation per scene; the one-environment trainer plays
the scenes one after the other, a run with ``--envs N`` or ``--ray`` on its N collectors at once.

Sample efficiency on two cores:

- pushes are chosen among those worth making (``info["action_mask"]``: they start inside the image
  and can touch something, :func:`skills.policy.actions.pushes_worth_making`), the set the cell's
  DQN policy chooses from too;
- every replayed transition is seen under one of the 8 symmetries of the square patch (4 turns,
  each optionally mirrored): the patch, the next patch and the push are turned together, the
  reward is the same (Φ does not depend on the orientation of the scene);
- the decay lengths and the replay capacity scale with ``--steps``.

Folder ``--out`` (default ``runs/push``): ``checkpoint.pt`` (written every ``checkpoint_every``
steps at the end of an episode, at the end, and on Ctrl-C after the current episode), ``log.csv``
(one row per push), ``validation.csv``, ``learning_curve.png``, the final (last) ``push_dqn.pt`` +
``push_dqn.json`` sidecar and the best on validation, ``best.pt`` + ``best.json`` (the ones to
install).  ``--resume`` continues from the checkpoint exactly as if never stopped: the networks,
optimiser, replay (with its sampling generator), ε and step counters, the exploration and symmetry
generators, the scene generator of the environment and the validation results are all in it (the
validation scenes are drawn afresh from their fixed seeds).  Checkpoints are taken
between episodes because the physics of an episode in progress is not saved.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from cell.envs.push_env import PushToPickEnv
from cell.envs.scenes import PROCEDURAL_SOURCES, VALIDATION_SEED0, refuse_shipped, validation_seeds
from cell.errors import UserError
from cell.training.device import place_agent, resolve_device
from cell.training.episodes import EpisodeTask, PlayedEpisode, play_episode, validation_task
from cell.training.revision import source_revision
from skills.policy.actions import NUM_ACTIONS, NUM_DIRECTIONS
from skills.policy.dqn import DQNAgent, DQNConfig, Transition, TransitionBatch
from skills.policy.files import PolicyFileError, load_torch_file
from skills.policy.patch import PATCH_CELLS
from skills.policy.qnet import save_weights
from skills.weights import save_torch

CHECKPOINT_FORMAT = "pickcell.train-push/1"
#: Second entropy word of the symmetry generator's seed (independent of the agent's streams).
SYMMETRY_STREAM = 1
DEFAULT_OUT = Path("runs/push")
BEST_NAME = "best.pt"
VALIDATION_FIELDS = ("updates", "pushes", "success_rate", "mean_removed", "mean_operations")
LOG_FIELDS = ("step", "episode", "reward", "loss", "epsilon", "phi", "success")
#: Episodes in the running means of the progress bar, the curve and the sidecar.
WINDOW = 50


@dataclass(frozen=True)
class PushTrainingConfig:
    """What a training run does (everything but the output folder).

    Attributes:
        steps: pushes to learn from (stored transitions).
        scenes: a procedural scene source name (:data:`cell.envs.scenes.PROCEDURAL_SOURCES`), or
            scenario paths of the user's own (never the shipped ``scenarios/``).
        seed: seeds the scenes, the cells, the networks, exploration and replay sampling (below 2**31:
            the validation scenes' seeds start there).
        updates_per_step: gradient steps after each push.
        symmetries: replay each transition under a random symmetry of the patch.
        checkpoint_every: pushes between checkpoints (taken at the next end of an episode).
        base_channels: width of the Q-network (8 fits two cores; see skills/policy/qnet.py).
        batch_size, learning_starts, target_sync_every: as in :class:`~skills.policy.dqn.DQNConfig`.
        validation_every: gradient updates between validations (0: no validation, no best.pt).
        validation_scenes: scenes of each validation.
        sensors: depth-camera presets drawn one per scene, for training and validation alike (None:
            the scenes' own, ``ideal``); see :class:`~cell.envs.push_env.PushToPickEnv`.
        resolution: (width, height) px the cells decide at, for training and validation alike (None:
            the scenes' own, 640 x 480); the fast path is 160 x 120 (``pickcell train-push --resolution``).
    """

    steps: int = 5000
    scenes: str | tuple[str, ...] = "procedural"
    seed: int = 0
    updates_per_step: int = 1
    symmetries: bool = True
    checkpoint_every: int = 500
    base_channels: int = 8
    batch_size: int = 16
    learning_starts: int = 200
    target_sync_every: int = 250
    validation_every: int = 1000
    validation_scenes: int = 6
    sensors: tuple[str, ...] | None = None
    resolution: tuple[int, int] | None = None

    def env_arguments(self) -> dict:
        """The keyword arguments of every :class:`~cell.envs.push_env.PushToPickEnv` of the run."""
        return {"scenes": _scene_spec(self.scenes), "sensors": self.sensors, "resolution": self.resolution}

    def dqn(self) -> DQNConfig:
        """The learner's hyper-parameters: the paper's, with the decays sized to ``steps``.

        ε reaches 0.2 at half the run; the learning rate reaches 2.5e-4 at the last update; the
        replay keeps the whole run (40 kB a push: 200 MB for 5000).  5000 pushes take about an hour
        on two busy cores (~1.4 pushes per second with the learning).
        """
        return DQNConfig(
            learning_rate_decay_updates=self.steps * self.updates_per_step,
            epsilon_decay_steps=max(1, self.steps // 2),
            batch_size=self.batch_size,
            learning_starts=min(self.learning_starts, self.steps),
            replay_capacity=self.steps,
            target_sync_every=self.target_sync_every,
            base_channels=self.base_channels,
        )


# -- the symmetries of the patch ---------------------------------------------------------------------------
def _turn(images: np.ndarray, symmetry: int) -> np.ndarray:
    """``images`` (..., H, W) turned by ``symmetry // 2`` quarter turns counter-clockwise, then
    mirrored left-right if ``symmetry`` is odd."""
    turned = np.rot90(images, symmetry // 2, axes=(-2, -1))
    return np.flip(turned, axis=-1) if symmetry % 2 else turned


def _turned_direction(direction: np.ndarray | int, symmetry: int) -> np.ndarray | int:
    """The push direction after :func:`_turn`: a quarter turn counter-clockwise moves an image
    direction two steps (up -> left, skills/policy/actions.py), a mirror maps i to -i."""
    turned = (direction + 2 * (symmetry // 2)) % NUM_DIRECTIONS
    return (-turned) % NUM_DIRECTIONS if symmetry % 2 else turned


def symmetry_tables() -> np.ndarray:
    """int64 (8, 8192): entry [s, a] is the action that does what ``a`` does, in the patch turned by ``s``."""
    grid = np.arange(NUM_ACTIONS).reshape(NUM_DIRECTIONS, PATCH_CELLS, PATCH_CELLS)
    tables = np.empty((8, NUM_ACTIONS), np.int64)
    for symmetry in range(8):
        moved = np.empty_like(grid)
        for direction in range(NUM_DIRECTIONS):
            moved[_turned_direction(direction, symmetry)] = _turn(grid[direction], symmetry)
        tables[symmetry, moved.ravel()] = np.arange(NUM_ACTIONS)
    return tables


class Symmetries:
    """Turns each transition of a batch by a random symmetry of the patch (its own generator)."""

    def __init__(self, seed: np.random.SeedSequence) -> None:
        self.rng = np.random.default_rng(seed)
        self.tables = symmetry_tables()

    def apply(self, batch: TransitionBatch) -> TransitionBatch:
        chosen = self.rng.integers(8, size=len(batch.actions))
        observations, next_observations = batch.observations.copy(), batch.next_observations.copy()
        actions = batch.actions.copy()
        allowed = None if batch.next_allowed is None else batch.next_allowed.copy()
        for symmetry in np.unique(chosen):
            rows = chosen == symmetry
            observations[rows] = _turn(batch.observations[rows], symmetry)
            next_observations[rows] = _turn(batch.next_observations[rows], symmetry)
            actions[rows] = self.tables[symmetry, batch.actions[rows]]
            if allowed is not None:  # action a of the patch is action tables[s, a] of the turned one
                turned = np.empty_like(allowed[rows])
                turned[:, self.tables[symmetry]] = batch.next_allowed[rows]
                allowed[rows] = turned
        return dataclasses.replace(batch, observations=observations, actions=actions,
                                   next_observations=next_observations, next_allowed=allowed)


# -- the run -------------------------------------------------------------------------------------------------
@dataclass
class Progress:
    """Counters and recent episode results (saved in the checkpoint)."""

    episodes: int = 0
    pushes: int = 0
    log_rows: int = 0
    wall_seconds: float = 0.0
    returns: deque = dataclasses.field(default_factory=lambda: deque(maxlen=WINDOW))
    successes: deque = dataclasses.field(default_factory=lambda: deque(maxlen=WINDOW))
    losses: deque = dataclasses.field(default_factory=lambda: deque(maxlen=200))
    validations: list = dataclasses.field(default_factory=list)  # one row (dict) per validation
    best: dict | None = None  # the best validation row so far (its weights are best.pt)

    def state(self) -> dict:
        return {"episodes": self.episodes, "pushes": self.pushes, "log_rows": self.log_rows,
                "wall_seconds": self.wall_seconds, "returns": list(self.returns),
                "successes": list(self.successes), "losses": list(self.losses),
                "validations": list(self.validations), "best": self.best}

    @classmethod
    def from_state(cls, state: dict) -> Progress:
        progress = cls(episodes=int(state["episodes"]), pushes=int(state["pushes"]),
                       log_rows=int(state["log_rows"]), wall_seconds=float(state["wall_seconds"]))
        progress.returns.extend(state["returns"])
        progress.successes.extend(state["successes"])
        progress.losses.extend(state["losses"])
        progress.validations = list(state.get("validations", []))
        progress.best = state.get("best")
        return progress

    def summary(self) -> dict:
        return {"episodes": self.episodes, "pushes": self.pushes, f"mean_return_last_{WINDOW}": _mean(self.returns),
                f"success_rate_last_{WINDOW}": _mean(self.successes), "mean_loss_last_200": _mean(self.losses),
                "best_validation": self.best}


def _mean(values: deque) -> float | None:
    return round(float(np.mean(values)), 4) if values else None


class PushTrainer:
    """One training run in ``out``: the agent, the environment, the symmetries and the log.

    Args:
        config: what to train.
        out: the run's folder.
        env: the environment to train in instead of one on ``config.scenes`` (tests, custom scenes).
        validation_env: the environment of the validation episodes instead of one on ``config.scenes``
            (made when first needed); it is reset with the seeds :func:`validation_seeds`.
    """

    def __init__(self, config: PushTrainingConfig, out: Path, env: PushToPickEnv | None = None,
                 validation_env: PushToPickEnv | None = None) -> None:
        if not 0 <= config.seed < VALIDATION_SEED0:
            raise UserError(f"--seed {config.seed}: give 0 to {VALIDATION_SEED0 - 1} (the validation scenes' "
                            "seeds start there)")
        if env is None:
            check_training_scenes(config.scenes)
        self.config = config
        self.out = out
        self.env = env if env is not None else PushToPickEnv(**config.env_arguments())
        self._validation_env = validation_env
        self.command: str | None = None  # the command line, for the sidecars (set by the command)
        self.agent = DQNAgent(config.dqn(), seed=config.seed)
        self.symmetries = Symmetries(np.random.SeedSequence((config.seed, SYMMETRY_STREAM)))
        self.progress = Progress()
        self._seed_next_reset = True  # the run's first episode seeds the environment
        self.source_revision = source_revision()  # the code this session runs (HEAD may move on)

    # -- checkpoints ----------------------------------------------------------------------------------
    @property
    def checkpoint_path(self) -> Path:
        return self.out / "checkpoint.pt"

    def save_checkpoint(self) -> None:
        """Write the whole run's state atomically (call between episodes)."""
        state = {
            "format": CHECKPOINT_FORMAT,
            "config": _config_state(self.config),
            "agent": self.agent.state_dict(),
            "symmetry_rng": self.symmetries.rng.bit_generator.state,
            "env_rng": self.env.np_random.bit_generator.state,
            "progress": self.progress.state(),
            **self._extra_state(),  # hook: what a subclass adds (the parallel collectors, cell/training/collect.py)
        }
        save_torch(self.checkpoint_path, state)

    def _extra_state(self) -> dict:
        """Entries a subclass adds to the checkpoint (none here)."""
        return {}

    @classmethod
    def resume(cls, out: Path, steps: int | None = None, env: PushToPickEnv | None = None,
               validation_env: PushToPickEnv | None = None) -> PushTrainer:
        """The run saved in ``out``, ready to continue (``steps`` raises its total)."""
        path = out / "checkpoint.pt"
        state = load_torch_file(path, "push training checkpoint")
        if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
            raise PolicyFileError(path, f"not a {CHECKPOINT_FORMAT} checkpoint")
        saved = state["config"]
        config = PushTrainingConfig(**{**saved, "scenes": _scene_spec(saved["scenes"]),
                                       "sensors": None if saved.get("sensors") is None else tuple(saved["sensors"]),
                                       "resolution": None if saved.get("resolution") is None
                                       else tuple(saved["resolution"])})
        if steps is not None and steps != config.steps:
            raise UserError(f"{path}: the run was sized for --steps {config.steps} (its decays and replay follow it); "
                            "resume it without --steps or start a new run in another --out")
        trainer = cls(config, out, env, validation_env)
        trainer.agent.load_state_dict(state["agent"])
        trainer.symmetries.rng.bit_generator.state = state["symmetry_rng"]
        scene_rng = np.random.default_rng()
        scene_rng.bit_generator.state = state["env_rng"]
        trainer.env.np_random = scene_rng
        trainer.progress = Progress.from_state(state["progress"])
        trainer._seed_next_reset = False
        return trainer

    # -- training ----------------------------------------------------------------------------------------
    def train(self, show_progress: bool = True, episodes: int | None = None) -> dict:
        """Train until ``config.steps`` pushes are learned from, ``episodes`` more episodes were played
        (None: no limit), or a Ctrl-C; the checkpoint is saved in every case."""
        from tqdm import tqdm

        config, agent, progress = self.config, self.agent, self.progress
        log_file, log = _open_log(self.out / "log.csv", progress.log_rows)
        bar = tqdm(total=config.steps, initial=agent.env_steps, unit="push", disable=not show_progress,
                   desc="train-push")
        next_checkpoint, next_validation = self._next_checkpoint(), self._next_validation()
        started = time.perf_counter() - progress.wall_seconds
        try:
            with _stop_on_ctrl_c() as stop:
                end_episode = math.inf if episodes is None else progress.episodes + episodes
                while agent.env_steps < config.steps and progress.episodes < end_episode and not stop.requested:
                    self._episode(log, bar)
                    progress.wall_seconds = time.perf_counter() - started
                    bar.set_postfix(self._postfix(), refresh=False)
                    if agent.updates >= next_validation:
                        self.validate()
                        next_validation = self._next_validation()
                    if agent.env_steps >= next_checkpoint:
                        log_file.flush()
                        self.save_checkpoint()
                        next_checkpoint = self._next_checkpoint()
                interrupted = stop.requested
            finished = agent.env_steps >= config.steps and not interrupted
            if finished and config.validation_every > 0 and (
                    not progress.validations or progress.validations[-1]["updates"] < agent.updates):
                self.validate()  # the last weights are candidates too
            log_file.flush()
            self.save_checkpoint()
        finally:
            bar.close()
            log_file.close()
        if interrupted:
            print(f"interrupted: checkpoint of step {agent.env_steps} in {self.checkpoint_path}; "
                  "continue with --resume", file=sys.stderr)
        return {"interrupted": interrupted, **progress.summary()}

    def _next_checkpoint(self) -> int:
        every = self.config.checkpoint_every
        return (self.agent.env_steps // every + 1) * every

    def _next_validation(self) -> float:
        every = self.config.validation_every
        return math.inf if every <= 0 else (self.agent.updates // every + 1) * every

    # -- validation ------------------------------------------------------------------------------------------
    @property
    def validation_env(self) -> PushToPickEnv:
        if self._validation_env is None:
            self._validation_env = PushToPickEnv(**self.config.env_arguments())
        return self._validation_env

    def validate(self) -> dict:
        """Play the validation scenes with the greedy policy; keep the weights as ``best.pt`` if they
        score best so far; returns the validation's row (also appended to ``validation.csv``)."""
        agent, progress = self.agent, self.progress
        tasks = [validation_task(i, seed) for i, seed in enumerate(validation_seeds(self.config.validation_scenes))]
        episodes = self._play_validation(tasks)
        row = {"updates": agent.updates, "pushes": agent.env_steps,
               "success_rate": round(float(np.mean([e.success for e in episodes])), 4),
               "mean_removed": round(float(np.mean([e.removed for e in episodes])), 4),
               "mean_operations": round(float(np.mean([e.operations for e in episodes])), 4)}
        progress.validations.append(row)
        if progress.best is None or validation_score(row) > validation_score(progress.best):
            progress.best = row
            save_weights(self.out / BEST_NAME, agent.online, self._sidecar(
                "best on validation of the run so far", {"validation": row, **self._validation_set()}))
        _write_rows(self.out / "validation.csv", progress.validations, progress.best)
        return row

    def _play_validation(self, tasks: list[EpisodeTask]) -> list[PlayedEpisode]:
        """The validation episodes, one after the other in :attr:`validation_env`, with the learner's network."""
        return [play_episode(self.validation_env, self.agent.online, task) for task in tasks]

    def _validation_set(self) -> dict:
        seeds = validation_seeds(self.config.validation_scenes)
        return {"validation_seeds": [seeds.start, seeds.stop], "validation_scenes": _scene_spec(self.config.scenes),
                "sensors": None if self.config.sensors is None else list(self.config.sensors),
                "resolution": None if self.config.resolution is None else list(self.config.resolution)}

    def _episode(self, log: csv.writer, bar) -> None:
        """Play one episode (or its part that fits in ``config.steps``), learning after every push."""
        config, agent = self.config, self.agent
        observation, info = self.env.reset(seed=config.seed if self._seed_next_reset else None)
        self._seed_next_reset = False
        episode_return, done = 0.0, False
        while not done and agent.env_steps < config.steps:
            action = agent.act(observation, allowed=info["action_mask"])
            next_observation, reward, terminated, truncated, info = self.env.step(action)
            done = terminated or truncated
            episode_return += reward
            self._learn_from_push(log, bar, Transition(observation, action, reward, next_observation, terminated,
                                                       info["action_mask"]), info, done)
            observation = next_observation
        self._end_episode(done, episode_return, info)

    def _learn_from_push(self, log: csv.writer, bar, transition: Transition, info: dict, done: bool,
                         epsilon: float | None = None) -> None:
        """Store one push (unless it has no measured reward), learn after it and log it; ``epsilon``:
        the exploration probability to log (default the agent's after the push)."""
        agent, progress = self.agent, self.progress
        progress.pushes += 1
        loss = None
        if info["phi_after"] is not None:  # the budget's last push has no measured reward
            agent.observe(transition)
            bar.update(1)
            for _ in range(self.config.updates_per_step):
                loss = self._learn()
                if loss is not None:
                    progress.losses.append(loss)
        epsilon = agent.epsilon if epsilon is None else epsilon
        log.writerow([progress.pushes, progress.episodes, transition.reward, "" if loss is None else f"{loss:.5f}",
                      f"{epsilon:.4f}", info["phi"], int(transition.done) if done else ""])
        progress.log_rows += 1

    def _end_episode(self, done: bool, episode_return: float, info: dict) -> None:
        """Count an episode played (its result when it ended, not when the run's steps cut it)."""
        progress = self.progress
        progress.episodes += 1
        if done:
            progress.returns.append(episode_return)
            progress.successes.append(float(info["success"]))

    def _learn(self) -> float | None:
        """One gradient step on a replay batch seen under random symmetries (None before learning starts)."""
        agent = self.agent
        if len(agent.replay) < max(agent.config.batch_size, agent.config.learning_starts):
            return None
        batch = agent.replay.sample(agent.config.batch_size)
        return agent.train_on_batch(self.symmetries.apply(batch) if self.config.symmetries else batch)

    def _postfix(self) -> dict:
        p = self.progress
        return {"episodes": p.episodes, "eps": f"{self.agent.epsilon:.2f}",
                "loss": f"{np.mean(p.losses):.3f}" if p.losses else "-",
                "return": f"{np.mean(p.returns):.1f}" if p.returns else "-",
                "success": f"{np.mean(p.successes):.0%}" if p.successes else "-"}

    # -- results -----------------------------------------------------------------------------------------------
    def write_results(self, command: str) -> Path:
        """The final (last) weights + sidecar and the learning curve in ``out``; returns the weight
        file (``best.pt``, written by :meth:`validate`, is the one to install)."""
        weights = self.out / "push_dqn.pt"
        plot_learning_curve(self.out / "log.csv", self.out / "learning_curve.png")
        self.command = command
        save_weights(weights, self.agent.online, self._sidecar("the last weights of the run", {
            "final_metrics": self.progress.summary(), "validations": self.progress.validations,
            **self._validation_set()}))
        return weights

    def _sidecar(self, what: str, extra: dict) -> dict:
        return {
            "trained_by": "pickcell train-push (DQN, paper-sim protocol: 5 removals within 30 operations)",
            "weights": what,
            "command": self.command,
            "scenes": self.config.scenes if isinstance(self.config.scenes, str) else list(self.config.scenes),
            "training": _config_state(self.config),
            "dqn": dataclasses.asdict(self.agent.config),
            "steps": self.agent.env_steps,
            "updates": self.agent.updates,
            "wall_seconds": round(self.progress.wall_seconds, 1),
            "torch": torch.__version__,
            "source_revision": self.source_revision,
            **extra,
        }

    def close(self) -> None:
        self.env.close()
        if self._validation_env is not None:
            self._validation_env.close()


def validation_score(row: dict) -> tuple[float, float, float]:
    """What "best on validation" compares: success rate, then mean removals, then fewer operations."""
    return row["success_rate"], row["mean_removed"], -row["mean_operations"]


def check_training_scenes(scenes: str | Sequence[str]) -> None:
    """Raise UserError unless ``scenes`` names a procedural source or scenario files of the user's own:
    the shipped scenes (``scenarios/``, and the sources "shipped" and "mixed" that draw them) are
    the test scenes and never train."""
    names = [scenes] if isinstance(scenes, str) else [str(name) for name in scenes]
    if len(names) == 1 and names[0] in PROCEDURAL_SOURCES:
        return
    for name in names:
        if name in ("shipped", "mixed"):
            raise UserError(f"train-push {name}: draws the shipped test scenes of scenarios/; training takes "
                            f"procedural scenes only ({', '.join(PROCEDURAL_SOURCES)}) or your own files")
    refuse_shipped(names, "train-push")


def _write_rows(path: Path, rows: list[dict], best: dict | None) -> None:
    """The validation rows as CSV (``best`` = 1 on the row whose weights are best.pt)."""
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow([*VALIDATION_FIELDS, "best"])
        for row in rows:
            writer.writerow([*(row[k] for k in VALIDATION_FIELDS), int(row == best)])


def _scene_spec(scenes: str | list[str] | tuple[str, ...]) -> str | list[str]:
    return scenes if isinstance(scenes, str) else list(scenes)


def _config_state(config: PushTrainingConfig) -> dict:
    state = dataclasses.asdict(config)
    state["scenes"] = config.scenes if isinstance(config.scenes, str) else list(config.scenes)
    state["sensors"] = None if config.sensors is None else list(config.sensors)
    state["resolution"] = None if config.resolution is None else list(config.resolution)
    return state


def _open_log(path: Path, keep_rows: int) -> tuple:
    """``path`` opened for appending after its first ``keep_rows`` rows (a resumed run drops the rows
    logged after its checkpoint); the header is written to a new log."""
    rows: list[list[str]] = []
    if keep_rows and path.is_file():
        with path.open(newline="") as f:
            rows = list(csv.reader(f))[1: keep_rows + 1]
    f = path.open("w", newline="")
    log = csv.writer(f)
    log.writerow(LOG_FIELDS)
    log.writerows(rows)
    return f, log


class _StopFlag:
    requested = False


@contextmanager
def _stop_on_ctrl_c() -> Iterator[_StopFlag]:
    """The first Ctrl-C asks the loop to stop after the current episode; a second one stops at once.
    (Only the main thread receives signals: elsewhere Ctrl-C is left alone.)"""
    flag = _StopFlag()
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return
    previous = signal.getsignal(signal.SIGINT)

    def handler(signum, frame) -> None:
        if flag.requested:
            raise KeyboardInterrupt
        flag.requested = True
        print("\nCtrl-C: finishing this episode, then saving a checkpoint (Ctrl-C again to quit now)",
              file=sys.stderr)

    signal.signal(signal.SIGINT, handler)
    try:
        yield flag
    finally:
        signal.signal(signal.SIGINT, previous)


def plot_learning_curve(log_path: Path, target: Path) -> Path:
    """Episode return and success rate (trailing means over ``WINDOW`` episodes) and the TD loss
    (over 200 updates) against the pushes made, from the run's ``log.csv``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with log_path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    ends, returns, total = [], [], 0.0
    for row in rows:
        total += float(row["reward"])
        if row["success"] != "":
            ends.append(row)
            returns.append(total)
            total = 0.0
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5.5), dpi=100, sharex=True)
    if ends:
        steps = [int(row["step"]) for row in ends]
        top.plot(steps, returns, ".", color="tab:blue", alpha=0.25, markersize=3)
        top.plot(steps, _trailing_mean(returns, WINDOW), color="tab:blue", label=f"return (mean of {WINDOW})")
        twin = top.twinx()
        twin.plot(steps, _trailing_mean([float(row["success"]) for row in ends], WINDOW), color="tab:green")
        twin.set_ylim(0, 1.02)
        twin.set_ylabel(f"success rate (mean of {WINDOW})", color="tab:green")
    top.set_ylabel("episode return (sum of ±1)", color="tab:blue")
    top.set_title("push DQN: 5 removals within 30 operations")
    top.grid(alpha=0.3)
    losses = [(int(row["step"]), float(row["loss"])) for row in rows if row["loss"]]
    if losses:
        x, y = zip(*losses, strict=True)
        bottom.plot(x, _trailing_mean(list(y), 200), color="tab:red")
    bottom.set_ylabel("TD loss (Huber, mean of 200)")
    bottom.set_xlabel("pushes")
    bottom.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(target)
    plt.close(fig)
    return target


def _trailing_mean(values: list[float], window: int) -> np.ndarray:
    """Mean of the last ``window`` values at each index (fewer at the start)."""
    sums = np.cumsum(np.concatenate([[0.0], values]))
    idx = np.arange(1, len(values) + 1)
    return (sums[idx] - sums[np.maximum(idx - window, 0)]) / np.minimum(idx, window)


def train_push_command(args: argparse.Namespace) -> int:
    """``pickcell train-push [SCENARIO ...] [--out DIR] [--resume] [--steps N] [--seed N]`` (read when
    present: ``--envs N``, ``--ray [ADDRESS] --actors N``, ``--weights-every K``, ``--prioritised``, all in
    :mod:`cell.training.collect`, and ``--device``, :mod:`cell.training.device`)."""
    torch.set_num_threads(1)
    out = Path(args.out) if args.out else DEFAULT_OUT
    from cell.training.collect import trainer_class  # hook: --envs N / --ray run the parallel collectors

    device = resolve_device(getattr(args, "device", None))  # hook: --device (cell/training/device.py)

    try:
        trainer_type = trainer_class(args, out)
        if args.resume:
            trainer = trainer_type.resume(out, args.steps)
        else:
            if (out / "checkpoint.pt").exists():
                raise UserError(f"{out} already holds a run: continue it with --resume or choose another --out")
            config = PushTrainingConfig(
                steps=args.steps or PushTrainingConfig.steps,
                scenes=tuple(args.scenarios) if args.scenarios else PushTrainingConfig.scenes, seed=args.seed,
                validation_every=_option(args, "validation_every", PushTrainingConfig.validation_every),
                validation_scenes=_option(args, "validation_scenes", PushTrainingConfig.validation_scenes),
                sensors=getattr(args, "sensors", None), resolution=getattr(args, "resolution", None))
            trainer = trainer_type(config, out)
            out.mkdir(parents=True, exist_ok=True)
    except PolicyFileError as exc:
        raise UserError(str(exc)) from None
    place_agent(trainer.agent, device)
    trainer.command = " ".join(["pickcell", *sys.argv[1:]])
    try:
        result = trainer.train()
        weights = trainer.write_results(trainer.command)
    finally:
        trainer.close()
    best = result["best_validation"]
    print(f"{result['pushes']} pushes in {result['episodes']} episodes; success rate of the last {WINDOW}: "
          f"{_percent(result[f'success_rate_last_{WINDOW}'])}; weights {weights}"
          + ("" if best is None else f"; best on validation {out / BEST_NAME} (after {best['updates']} updates: "
             f"{_percent(best['success_rate'])} of {trainer.config.validation_scenes} scenes)"))
    return 130 if result["interrupted"] else 0


def _option(args: argparse.Namespace, name: str, default: int) -> int:
    """``args.name`` where the parser has that option and it was given, else ``default``."""
    value = getattr(args, name, None)
    return default if value is None else value


def _percent(value: float | None) -> str:
    return "-" if value is None or math.isnan(value) else f"{value:.0%}"
