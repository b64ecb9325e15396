"""The DQN learner of the push Q-network, independent of any environment.

Paper, "Training details": RMSProp with momentum 0.9 and a learning rate decaying from 1e-3 to
2.5e-4, discount gamma = 0.6, exploration epsilon from 1.0 down to 0.2.  The paper does not say
how the two decay; here both are linear over a configurable number of steps, then constant.
Rewards are the paper's +1 / -1 (Phi improved by more than delta or not); the learner takes
whatever the environment gives.  The TD target's maximum over the next observation's actions runs
over those the environment allows there (each transition's ``next_allowed``: the pushes worth
making, the only actions the network is ever trained on), not over all 8192 outputs.

Counting: ``env_steps`` counts observed transitions (epsilon follows it), ``updates`` counts
gradient steps (the learning rate and the target network sync follow it).

The replay buffer and the transitions live in :mod:`.replay` (re-exported here).

A checkpoint (:func:`save_checkpoint`) holds everything an exact resume needs: both networks, the
optimiser, the replay buffer with its sampling generator, the counters and the exploration
generator.  The numpy generator states are stored as their plain ``bit_generator.state`` dicts
(Python ints, which ``torch.load(weights_only=True)`` accepts) and the replay arrays as tensors.
There is no torch random state to save: torch draws random numbers only to initialise the
networks (seeded from ``seed`` without touching torch's global generator), and the networks are
saved.
"""

from __future__ import annotations

import copy
import dataclasses
import os
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F

from skills.weights import WeightsError, load_torch, save_torch

from .actions import epsilon_greedy
from .patch import NUM_CHANNELS, PATCH_CELLS
from .qnet import PushQNetwork
from .replay import ReplayBuffer, Transition, TransitionBatch

__all__ = [
    "CHECKPOINT_FORMAT",
    "DQNAgent",
    "DQNConfig",
    "ReplayBuffer",
    "Transition",
    "TransitionBatch",
    "load_checkpoint",
    "save_checkpoint",
]

CHECKPOINT_FORMAT = "pickcell.push-dqn/1"
OBSERVATION_SHAPE = (NUM_CHANNELS, PATCH_CELLS, PATCH_CELLS)


@dataclass(frozen=True)
class DQNConfig:
    """Hyper-parameters of the learner (paper values where the paper gives them).

    Attributes:
        gamma: discount of future rewards (paper: 0.6).
        learning_rate_start, learning_rate_end: RMSProp learning rate, decayed linearly over
            ``learning_rate_decay_updates`` gradient steps (paper: 1e-3 to 2.5e-4).
        momentum: RMSProp momentum (paper: 0.9).
        rmsprop_alpha: RMSProp smoothing of the squared gradient (0.9, TensorFlow's default decay
            of the RMSPropOptimizer the paper used).
        epsilon_start, epsilon_end: exploration probability, decayed linearly over
            ``epsilon_decay_steps`` observed transitions (paper: 1.0 to 0.2).
        batch_size: transitions per gradient step.
        learning_starts: transitions to collect before the first gradient step (at least a batch).
        replay_capacity: transitions kept in the replay buffer.
        target_sync_every: gradient steps between copies of the online network to the target.
        huber_delta: the TD error beyond which the Huber loss turns linear.
        grad_clip_norm: maximum global L2 norm of the gradient.
        base_channels: the Q-network's width (see :class:`~.qnet.PushQNetwork`).
    """

    gamma: float = 0.6
    learning_rate_start: float = 1e-3
    learning_rate_end: float = 2.5e-4
    learning_rate_decay_updates: int = 2000
    momentum: float = 0.9
    rmsprop_alpha: float = 0.9
    epsilon_start: float = 1.0
    epsilon_end: float = 0.2
    epsilon_decay_steps: int = 2000
    batch_size: int = 16
    learning_starts: int = 32
    replay_capacity: int = 2000
    target_sync_every: int = 100
    huber_delta: float = 1.0
    grad_clip_norm: float = 10.0
    base_channels: int = 16

    def __post_init__(self) -> None:
        if not 0.0 <= self.gamma < 1.0:
            raise ValueError(f"DQNConfig.gamma must be in [0, 1), got {self.gamma}")
        for name in ("batch_size", "replay_capacity", "target_sync_every", "base_channels"):
            if getattr(self, name) < 1:
                raise ValueError(f"DQNConfig.{name} must be at least 1, got {getattr(self, name)}")
        if self.learning_starts > self.replay_capacity:
            raise ValueError(
                f"DQNConfig.learning_starts ({self.learning_starts}) exceeds replay_capacity "
                f"({self.replay_capacity}): the agent would never learn"
            )

    def epsilon_at(self, env_steps: int) -> float:
        """Exploration probability after ``env_steps`` observed transitions."""
        return _linear(self.epsilon_start, self.epsilon_end, self.epsilon_decay_steps, env_steps)

    def learning_rate_at(self, updates: int) -> float:
        """Learning rate of gradient step number ``updates`` (0-based)."""
        return _linear(self.learning_rate_start, self.learning_rate_end, self.learning_rate_decay_updates, updates)


def _linear(start: float, end: float, duration: int, step: int) -> float:
    """``start`` at step 0, ``end`` from step ``duration`` on, linear in between."""
    fraction = min(step / duration, 1.0) if duration > 0 else 1.0
    return start + (end - start) * fraction


class DQNAgent:
    """Online and target push Q-networks, their optimiser and the replay buffer.

    Args:
        config: the hyper-parameters.
        seed: seeds the exploration generator, the replay sampling and the network initialisation
            (three independent streams of one ``numpy.random.SeedSequence``).
    """

    def __init__(self, config: DQNConfig | None = None, seed: int = 0) -> None:
        self.config = config = config or DQNConfig()
        self.seed = seed
        exploration_seed, replay_seed, network_seed = np.random.SeedSequence(seed).spawn(3)
        self.rng = np.random.default_rng(exploration_seed)
        self.replay = ReplayBuffer(config.replay_capacity, OBSERVATION_SHAPE, replay_seed)
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(int(network_seed.generate_state(1)[0]))
            self.online = PushQNetwork(base_channels=config.base_channels)
        self.target = copy.deepcopy(self.online).requires_grad_(False)
        self.optimizer = torch.optim.RMSprop(
            self.online.parameters(),
            lr=config.learning_rate_start,
            alpha=config.rmsprop_alpha,
            momentum=config.momentum,
        )
        self.env_steps = 0
        self.updates = 0
        self.last_td_errors: np.ndarray | None = None

    @property
    def epsilon(self) -> float:
        """The current exploration probability."""
        return self.config.epsilon_at(self.env_steps)

    @property
    def learning_rate(self) -> float:
        """The learning rate of the next gradient step."""
        return self.config.learning_rate_at(self.updates)

    def act(
        self,
        observation: np.ndarray,
        rng: np.random.Generator | None = None,
        allowed: np.ndarray | None = None,
    ) -> int:
        """Epsilon-greedy action index for ``observation`` (C, 32, 32).

        Args:
            rng: the generator of the exploration draws; default the agent's own, which the
                checkpoint saves (pass nothing for an exact resume).
            allowed: bool (8192,) of the actions to choose among (see ``actions.action_mask``).
        """
        q_values = self.online.q_values(observation)
        return epsilon_greedy(q_values, self.epsilon, self.rng if rng is None else rng, allowed)

    def observe(self, transition: Transition) -> None:
        """Store one transition and count an environment step."""
        self.replay.add(transition)
        self.env_steps += 1

    def learn(self) -> float | None:
        """One gradient step on a replay batch; None until ``learning_starts`` transitions exist."""
        if len(self.replay) < max(self.config.batch_size, self.config.learning_starts):
            return None
        return self.train_on_batch(self.replay.sample(self.config.batch_size))

    def train_on_batch(self, batch: TransitionBatch, weights: np.ndarray | None = None) -> float:
        """One RMSProp step on the TD loss of ``batch``; syncs the target when due; returns the loss.

        ``weights`` (B,): importance weights of the samples (prioritised replay; None: all equal).
        The batch's absolute TD errors are left in ``last_td_errors`` (float32 (B,)).
        """
        for group in self.optimizer.param_groups:
            group["lr"] = self.learning_rate
        loss = self.td_loss(batch, weights)
        self.optimizer.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(self.online.parameters(), self.config.grad_clip_norm)
        self.optimizer.step()
        self.updates += 1
        if self.updates % self.config.target_sync_every == 0:
            self.target.load_state_dict(self.online.state_dict())
        return float(loss.detach())

    def td_loss(self, batch: TransitionBatch, weights: np.ndarray | None = None) -> torch.Tensor:
        """Huber loss between Q(s, a) and r + gamma * (1 - done) * max_a' Q_target(s', a'), the mean
        over the batch (weighted by ``weights`` when given).

        The maximum runs over the actions allowed in s' (``batch.next_allowed``; every action where
        it is None or allows none): the network learns only those, and the maximum of 8192 outputs
        that were never trained would be noise that only grows the target."""
        device = next(self.online.parameters()).device  # the batch goes where the networks are

        def tensor(array: np.ndarray) -> torch.Tensor:
            return torch.from_numpy(array).to(device)

        actions = tensor(batch.actions)[:, None]
        q_taken = self.online(tensor(batch.observations)).flatten(1).gather(1, actions)[:, 0]
        with torch.no_grad():
            next_q = self.target(tensor(batch.next_observations)).flatten(1)
            next_best = next_q.amax(1)
            if batch.next_allowed is not None:
                allowed = tensor(batch.next_allowed)
                masked_best = next_q.masked_fill(~allowed, float("-inf")).amax(1)
                next_best = torch.where(allowed.any(1), masked_best, next_best)
            not_done = 1.0 - tensor(batch.dones).float()
            td_target = tensor(batch.rewards) + self.config.gamma * not_done * next_best
        self.last_td_errors = (q_taken - td_target).detach().abs().cpu().numpy()
        if weights is None:
            return F.huber_loss(q_taken, td_target, delta=self.config.huber_delta)
        losses = F.huber_loss(q_taken, td_target, delta=self.config.huber_delta, reduction="none")
        return (losses * tensor(np.asarray(weights, np.float32))).mean()

    def state_dict(self) -> dict:
        """Everything an exact resume needs (tensors, numbers, strings; ``weights_only``-loadable).

        The network and optimiser entries are the live tensors: save or deep-copy before training on.
        """
        return {
            "format": CHECKPOINT_FORMAT,
            "config": dataclasses.asdict(self.config),
            "seed": self.seed,
            "env_steps": self.env_steps,
            "updates": self.updates,
            "online": self.online.state_dict(),
            "target": self.target.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "replay": self.replay.state_dict(),
            "rng": self.rng.bit_generator.state,
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore what :meth:`state_dict` returned, into an agent of the same config."""
        if state["config"] != dataclasses.asdict(self.config):
            raise ValueError(f"the state's config {state['config']} differs from the agent's {self.config}")
        self.online.load_state_dict(state["online"])
        self.target.load_state_dict(state["target"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.replay.load_state_dict(state["replay"])
        self.rng.bit_generator.state = state["rng"]
        self.seed = int(state["seed"])
        self.env_steps, self.updates = int(state["env_steps"]), int(state["updates"])


def save_checkpoint(path: str | os.PathLike, agent: DQNAgent) -> None:
    """Write ``agent``'s full state to ``path`` atomically (an interrupted save keeps the old file)."""
    state = agent.state_dict()
    save_torch(path, state)


def load_checkpoint(path: str | os.PathLike) -> DQNAgent:
    """The agent saved by :func:`save_checkpoint`, ready to continue exactly where it stopped.

    Raises:
        WeightsError: the file is missing, unreadable, not a push-DQN checkpoint, or damaged.
    """
    state = load_torch(path, "DQN checkpoint")
    if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
        found = state.get("format") if isinstance(state, dict) else type(state).__name__
        raise WeightsError(path, f"not a {CHECKPOINT_FORMAT} checkpoint (found {found!r})")
    try:
        agent = DQNAgent(DQNConfig(**state["config"]), seed=int(state["seed"]))
        agent.load_state_dict(state)
    except (KeyError, TypeError, ValueError, RuntimeError) as exc:
        raise WeightsError(path, f"damaged DQN checkpoint ({type(exc).__name__}: {exc})") from exc
    return agent
