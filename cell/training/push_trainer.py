"""Training the push Q-network by DQN on the paper's simulation experiment (``pickcell train-push``).

Paper, "Training details": RMSProp (momentum 0.9), learning rate 1e-3 decaying to 2.5e-4,
discount 0.6, exploration ε from 1 down to 0.2, reward ±1 from Φ (:mod:`cell.envs.push_env`).  The
environment runs the real paper-sim tree; scenes are procedural only (:mod:`cell.scenes.sources`,
"procedural": clutters of 11 boxes, packed masses like the challenging set, tight arrangements of
mixed toy blocks): no shipped scenario file under ``scenarios/`` is ever a training scene (they are
the test scenes; the trainer refuses them).

Validation: every ``validation_every`` gradient updates (and at the end), the greedy policy (argmax
of Q over the allowed pushes, no exploration) plays ``validation_scenes`` procedural scenes drawn
from seeds no training run uses (:func:`cell.scenes.sources.validation_seeds`, the same scenes every
time); its score is (success rate, mean removals, fewer operations), compared in that order.  The
weights that score best so far are kept as ``best.pt`` + ``best.json``, each validation is a row of
``validation.csv``.  It costs about 10 s of simulation per scene; the one-environment trainer plays
the scenes one after the other, a run with ``--envs N`` or ``--ray`` on its N collectors at once.

One loop for every way of collecting (:mod:`cell.training.collectors`): the learner plans a round
of episodes, its collectors play them, and it learns from their pushes in episode order.  With one
environment (the default) a round is one episode, played live by the learner itself, which learns
after every push before it chooses the next; with ``--envs N`` or ``--ray`` a round is N * M
episodes played by N collectors with the learner's weights of the round's start (``--pipeline``:
the collectors play the next round while the learner learns from this one).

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

import concurrent.futures
import dataclasses
import math
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from cell.envs.push_env import PushToPickEnv
from cell.errors import UserError
from cell.scenes.sources import PROCEDURAL_SOURCES, VALIDATION_SEED0, refuse_shipped, validation_seeds
from cell.training.collectors import (
    ENV_STREAM,
    EXPLORE_STREAM,
    Collectors,
    CollectorSettings,
    InlineCollector,
    NetworkWeights,
    remote_collectors,
    seed_of,
    weights_of,
)
from cell.training.episodes import EpisodeTask, validation_task
from cell.training.prioritised import PrioritisedReplay
from cell.training.push_config import PushTrainingConfig, config_from_state, config_state, scene_spec
from cell.training.push_log import WINDOW, open_log, plot_learning_curve, write_validations
from cell.training.revision import source_revision
from cell.training.symmetries import SYMMETRY_STREAM, Symmetries
from skills.policy.dqn import DQNAgent, Transition
from skills.policy.qnet import load_weights, save_weights
from skills.weights import WeightsError, load_torch, save_torch

CHECKPOINT_FORMAT = "pickcell.train-push/1"
DEFAULT_OUT = Path("runs/push")
BEST_NAME = "best.pt"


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


@dataclass(frozen=True)
class RoundPlan:
    """One round: its first episode, the ε it is played at and the stored pushes the run has left."""

    first: int
    epsilon: float
    left: int


class PushTrainer:
    """One training run in ``out``: the agent, its collectors, the symmetries and the log.

    Args:
        config: what to train.
        out: the run's folder.
        collection: remote collectors (``--envs N`` or ``--ray``); None: one environment in this
            process, played live by the learner.
        env: the one environment to train in instead of one on ``config.scenes`` (tests, custom scenes).
        validation_env: the one-environment run's validation environment instead of one on
            ``config.scenes`` (made when first needed); it is reset with the seeds :func:`validation_seeds`.
    """

    def __init__(self, config: PushTrainingConfig, out: Path, collection: CollectorSettings | None = None,
                 env: PushToPickEnv | None = None, validation_env: PushToPickEnv | None = None,
                 _resuming: bool = False) -> None:
        if not 0 <= config.seed < VALIDATION_SEED0:
            raise UserError(f"--seed {config.seed}: give 0 to {VALIDATION_SEED0 - 1} (the validation scenes' "
                            "seeds start there)")
        if env is None and (collection is None or collection.env_factory is None):
            check_training_scenes(config.scenes)
        self.config = config
        self.out = out
        self.collection = collection
        self.command: str | None = None  # the command line, for the sidecars (set by the command)
        self.agent = DQNAgent(config.dqn(), seed=config.seed)
        if config.init_weights is not None and not _resuming:  # a resumed run's networks are its checkpoint's
            start_from(self.agent, config.init_weights)
        if collection is not None and collection.prioritised:
            self.agent.replay = PrioritisedReplay.replacing(self.agent.replay)
        self.symmetries = Symmetries(np.random.SeedSequence((config.seed, SYMMETRY_STREAM)))
        self.progress = Progress()
        self._factory = (collection.env_factory if collection is not None and collection.env_factory is not None
                         else _EnvFactory(config))
        self._inline_env = env if collection is None else None
        self._inline_validation_env = validation_env
        self._collectors: Collectors | None = None
        self._sent_at = 0  # the learner's gradient steps when the collectors got their weights
        self._sent: NetworkWeights | None = None  # the weights the collectors hold
        self._ahead: RoundPlan | None = None  # the round planned before the one being learned from (--pipeline)
        self._playing: concurrent.futures.Future | None = None  # the collectors' work on it
        self._dispatcher = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="collect")
        self._seed_next_reset = True  # the one-environment run's first episode seeds its environment
        self.source_revision = source_revision()  # the code this session runs (HEAD may move on)

    @property
    def collectors(self) -> Collectors:
        """The collectors, started when first needed (a resumed run's get the weights they had)."""
        if self._collectors is None:
            if self.collection is None:
                env = self._inline_env if self._inline_env is not None else self._factory()
                self._collectors = InlineCollector(self.agent, env, self._inline_validation_env, self._factory)
            else:
                self._collectors = remote_collectors(self.collection, self._factory, self.config.base_channels)
                if self._sent is not None:
                    self._collectors.set_weights(self._sent)
        return self._collectors

    # -- checkpoints ----------------------------------------------------------------------------------
    @property
    def checkpoint_path(self) -> Path:
        return self.out / "checkpoint.pt"

    def save_checkpoint(self) -> None:
        """Write the whole run's state atomically (call between rounds)."""
        state = {
            "format": CHECKPOINT_FORMAT,
            "config": config_state(self.config),
            "agent": self.agent.state_dict(),
            "symmetry_rng": self.symmetries.rng.bit_generator.state,
            "progress": self.progress.state(),
            **(self.collectors.state() if self.collection is None else {}),  # the one environment's generator
        }
        if self.collection is not None:
            sent = None if self._sent is None else {k: torch.from_numpy(v) for k, v in self._sent.items()}
            ahead = None if self._ahead is None else dataclasses.asdict(self._ahead)
            state["collectors"] = {**self.collection.state(), "sent_weights": sent, "sent_at": self._sent_at,
                                   "ahead": ahead}
        save_torch(self.checkpoint_path, state)

    @classmethod
    def resume(cls, out: Path, steps: int | None = None, collection: CollectorSettings | None = None,
               env: PushToPickEnv | None = None, validation_env: PushToPickEnv | None = None) -> PushTrainer:
        """The run saved in ``out``, ready to continue exactly as if never stopped; ``collection`` must
        be how it was collected (UserError otherwise), ``steps`` None or its own."""
        path = out / "checkpoint.pt"
        state = load_torch(path, "push training checkpoint")
        if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
            raise WeightsError(path, f"not a {CHECKPOINT_FORMAT} checkpoint")
        config = config_from_state(state["config"])
        if steps is not None and steps != config.steps:
            raise UserError(f"{path}: the run was sized for --steps {config.steps} (its decays and replay follow it); "
                            "resume it without --steps or start a new run in another --out")
        _check_same_collection(path, state.get("collectors"), collection)
        trainer = cls(config, out, collection, env, validation_env, _resuming=True)
        trainer.agent.load_state_dict(state["agent"])
        trainer.symmetries.rng.bit_generator.state = state["symmetry_rng"]
        trainer.progress = Progress.from_state(state["progress"])
        trainer._seed_next_reset = False
        saved = state.get("collectors")
        if saved is None:
            trainer.collectors.restore(state)
        else:
            if saved["sent_weights"] is not None:
                trainer._sent = {k: v.numpy().copy() for k, v in saved["sent_weights"].items()}
            trainer._sent_at = int(saved["sent_at"])
            if saved.get("ahead") is not None:  # the round in flight at the checkpoint: played again
                trainer._ahead = RoundPlan(**saved["ahead"])
        return trainer

    # -- training ----------------------------------------------------------------------------------------
    def train(self, show_progress: bool = True, episodes: int | None = None) -> dict:
        """Train until ``config.steps`` pushes are learned from, ``episodes`` more episodes were played
        (None: no limit), or a Ctrl-C; the checkpoint is saved in every case."""
        from tqdm import tqdm

        config, agent, progress = self.config, self.agent, self.progress
        log_file, log = open_log(self.out / "log.csv", progress.log_rows)
        bar = tqdm(total=config.steps, initial=agent.env_steps, unit="push", disable=not show_progress,
                   desc="train-push")
        next_checkpoint, next_validation = self._next_checkpoint(), self._next_validation()
        started = time.perf_counter() - progress.wall_seconds
        try:
            with _stop_on_ctrl_c() as stop:
                end_episode = math.inf if episodes is None else progress.episodes + episodes
                while agent.env_steps < config.steps and progress.episodes < end_episode and not stop.requested:
                    self._round(log, bar)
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

    # -- one round -------------------------------------------------------------------------------------------
    def _round(self, log, bar) -> None:
        """Play one round and learn from its pushes in episode order, each push as it comes; with
        ``--pipeline``, plan and start the next round first."""
        config, agent, collectors = self.config, self.agent, self.collectors
        count = collectors.size * collectors.round_episodes
        if self._ahead is None:
            self._ahead = self._plan_round(self.progress.episodes)
        plan = self._ahead
        if self._playing is None:  # not started ahead (the first round, a resumed one, no --pipeline)
            self._playing = self._dispatcher.submit(collectors.play, self._tasks(plan, count))
        rounds = self._playing.result()
        self._ahead = self._playing = None
        if self.collection is not None and self.collection.pipeline:
            stored = sum(push.phi_after is not None for played in rounds for push in played.pushes)
            if agent.env_steps + stored < config.steps:  # the run needs another round
                self._ahead = self._plan_round(plan.first + count)
                self._playing = self._dispatcher.submit(collectors.play, self._tasks(self._ahead, count))
        for played in rounds:
            if agent.env_steps >= config.steps:
                break
            live = played.task.explore_seed is None  # chosen by the learner: its ε is the one to log
            episode_return, last, pushes = 0.0, None, iter(played.pushes)
            while agent.env_steps < config.steps and (push := next(pushes, None)) is not None:
                episode_return += push.transition.reward
                self._learn_from_push(log, bar, push.transition, push.phi, push.phi_after, push.done,
                                      None if live else plan.epsilon)
                last = push
            self._end_episode(last is not None and last.done, episode_return, last is not None and last.success)

    def _plan_round(self, first: int) -> RoundPlan:
        """The round starting at episode ``first``, at the learner's ε and steps left now; remote
        collectors (none busy) get the learner's weights first when ``weights_every`` steps passed."""
        agent, collectors = self.agent, self.collectors
        if self.collection is not None and (
                self._sent is None or agent.updates - self._sent_at >= self.collection.weights_every):
            self._sent, self._sent_at = weights_of(agent.online), agent.updates
            collectors.set_weights(self._sent)
        return RoundPlan(first, agent.epsilon, self.config.steps - agent.env_steps)

    def _tasks(self, plan: RoundPlan, count: int) -> list[EpisodeTask]:
        """The round's ``count`` episodes: from seeds for remote collectors; the one-environment
        run's episode goes on with its environment's generator (seeded at the run's first) and the
        learner's own exploration."""
        seed = self.config.seed
        if self.collection is None:
            env_seed = seed if self._seed_next_reset else None
            self._seed_next_reset = False
            return [EpisodeTask(plan.first, env_seed, None, plan.epsilon, plan.left)]
        return [EpisodeTask(k, seed_of(seed, ENV_STREAM, k), seed_of(seed, EXPLORE_STREAM, k), plan.epsilon,
                            plan.left) for k in range(plan.first, plan.first + count)]

    def _learn_from_push(self, log, bar, transition: Transition, phi: float, phi_after: float | None, done: bool,
                         epsilon: float | None) -> None:
        """Store one push (unless it has no measured reward), learn after it and log it; ``epsilon``:
        the exploration probability to log (None: the agent's after the push)."""
        agent, progress = self.agent, self.progress
        progress.pushes += 1
        loss = None
        if phi_after is not None:  # the budget's last push has no measured reward
            agent.observe(transition)
            bar.update(1)
            for _ in range(self.config.updates_per_step):
                loss = self._learn()
                if loss is not None:
                    progress.losses.append(loss)
        epsilon = agent.epsilon if epsilon is None else epsilon
        log.writerow([progress.pushes, progress.episodes, transition.reward, "" if loss is None else f"{loss:.5f}",
                      f"{epsilon:.4f}", phi, int(transition.done) if done else ""])
        progress.log_rows += 1

    def _end_episode(self, done: bool, episode_return: float, success: bool) -> None:
        """Count an episode played (its result when it ended, not when the run's steps cut it)."""
        progress = self.progress
        progress.episodes += 1
        if done:
            progress.returns.append(episode_return)
            progress.successes.append(float(success))

    def _learn(self) -> float | None:
        """One gradient step on a replay batch seen under random symmetries (None before learning
        starts); a prioritised replay draws by priority and gets the TD errors back."""
        agent, replay = self.agent, self.agent.replay
        if len(replay) < max(agent.config.batch_size, agent.config.learning_starts):
            return None
        batch = replay.sample(agent.config.batch_size)
        batch = self.symmetries.apply(batch) if self.config.symmetries else batch
        if not isinstance(replay, PrioritisedReplay):
            return agent.train_on_batch(batch)
        loss = agent.train_on_batch(batch, replay.last_weights)
        replay.update_priorities(replay.last_indices, agent.last_td_errors)
        return loss

    def _postfix(self) -> dict:
        p = self.progress
        return {"episodes": p.episodes, "eps": f"{self.agent.epsilon:.2f}",
                "loss": f"{np.mean(p.losses):.3f}" if p.losses else "-",
                "return": f"{np.mean(p.returns):.1f}" if p.returns else "-",
                "success": f"{np.mean(p.successes):.0%}" if p.successes else "-"}

    # -- validation ------------------------------------------------------------------------------------------
    def validate(self) -> dict:
        """Play the validation scenes with the greedy policy (on the collectors, with the learner's
        weights of the moment; the round in flight ends first and keeps its weights); keep the
        weights as ``best.pt`` if they score best so far; returns the validation's row (also
        appended to ``validation.csv``).  A validation changes only ``best.pt`` and ``validation.csv``."""
        agent, progress = self.agent, self.progress
        tasks = [validation_task(i, seed) for i, seed in enumerate(validation_seeds(self.config.validation_scenes))]
        if self._playing is not None:
            concurrent.futures.wait([self._playing])  # its episodes wait for the learner in the future
        episodes = self.collectors.validate(tasks, weights_of(agent.online))
        row = {"updates": agent.updates, "pushes": agent.env_steps,
               "success_rate": round(float(np.mean([e.success for e in episodes])), 4),
               "mean_removed": round(float(np.mean([e.removed for e in episodes])), 4),
               "mean_operations": round(float(np.mean([e.operations for e in episodes])), 4)}
        progress.validations.append(row)
        if progress.best is None or validation_score(row) > validation_score(progress.best):
            progress.best = row
            save_weights(self.out / BEST_NAME, agent.online, self._sidecar(
                "best on validation of the run so far", {"validation": row, **self._validation_set()}))
        write_validations(self.out / "validation.csv", progress.validations, progress.best)
        return row

    def _validation_set(self) -> dict:
        seeds = validation_seeds(self.config.validation_scenes)
        return {"validation_seeds": [seeds.start, seeds.stop], "validation_scenes": scene_spec(self.config.scenes),
                "sensors": None if self.config.sensors is None else list(self.config.sensors),
                "resolution": None if self.config.resolution is None else list(self.config.resolution)}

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
            "scenes": scene_spec(self.config.scenes),
            "training": config_state(self.config),
            "dqn": dataclasses.asdict(self.agent.config),
            "steps": self.agent.env_steps,
            "updates": self.agent.updates,
            "wall_seconds": round(self.progress.wall_seconds, 1),
            "torch": torch.__version__,
            "source_revision": self.source_revision,
            **extra,
        }

    def close(self) -> None:
        if self._playing is not None:  # the round in flight ends first (the checkpoint plans it again)
            concurrent.futures.wait([self._playing])
            self._playing = None
        self._dispatcher.shutdown()
        if self._collectors is not None:
            self._collectors.close()
            self._collectors = None
        else:  # never started: close what was handed in
            for env in (self._inline_env, self._inline_validation_env):
                if env is not None:
                    env.close()


class _EnvFactory:
    """Makes the run's environment (picklable, for the collector processes)."""

    def __init__(self, config: PushTrainingConfig) -> None:
        self.arguments = config.env_arguments()

    def __call__(self) -> PushToPickEnv:
        return PushToPickEnv(**self.arguments)


def validation_score(row: dict) -> tuple[float, float, float]:
    """What "best on validation" compares: success rate, then mean removals, then fewer operations."""
    return row["success_rate"], row["mean_removed"], -row["mean_operations"]


def start_from(agent: DQNAgent, path: str) -> None:
    """Give ``agent``'s online and target networks the weights of the push policy at ``path``
    (fine-tuning); UserError when they are another architecture than the run's."""
    network = load_weights(path)
    if network.architecture != agent.online.architecture:
        raise UserError(f"{path}: a push policy of {network.architecture}, this run's network is "
                        f"{agent.online.architecture}")
    agent.online.load_state_dict(network.state_dict())
    agent.target.load_state_dict(network.state_dict())


def check_training_scenes(scenes: str | tuple[str, ...] | list[str]) -> None:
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


def _check_same_collection(path: Path, saved: dict | None, asked: CollectorSettings | None) -> None:
    """UserError unless ``asked`` collects as the checkpoint at ``path`` says its run did (``saved``:
    its collectors entry, None for a one-environment run)."""
    keys = ("size", "ray", "prioritised", "round_episodes", "pipeline")
    before = None if saved is None else CollectorSettings.from_state(saved)
    same = (before is None and asked is None) or (before is not None and asked is not None and all(
        getattr(before, key) == getattr(asked, key) for key in keys))
    if not same:
        one = "with one environment (no --envs, no --ray)"
        raise UserError(f"{path}: the run was collected {before.describe() if before else one}; resume it the same "
                        f"way (it was asked {asked.describe() if asked else one})")


class _StopFlag:
    requested = False


@contextmanager
def _stop_on_ctrl_c() -> Iterator[_StopFlag]:
    """The first Ctrl-C asks the loop to stop after the current round; a second one stops at once.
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
