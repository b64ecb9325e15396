"""The push Q-network: 8 parallel tiny U-Nets, one per push direction, run in one pass.

Paper, "Paralleled tiny U-Net": a U-Net trimmed to one down-sampling and one up-sampling, one per
direction O_i, all of the same structure; each scores every cell of the 32 x 32 patch.  One branch
(``c`` = ``base_channels``, 16 by default, ~26 k parameters)::

    x (C x 32 x 32) -> conv3x3 c, ReLU, conv3x3 c, ReLU ------------------ skip (c x 32 x 32)
                    -> maxpool 2 -> conv3x3 2c, ReLU, conv3x3 2c, ReLU (2c x 16 x 16)
                    -> transposed conv 2x2 stride 2 -> c x 32 x 32, concat skip -> 2c x 32 x 32
                    -> conv3x3 c, ReLU, conv3x3 c, ReLU -> conv1x1 1 -> Q (32 x 32)

The 8 branches are stacked along the channel axis and every layer after the first is a grouped
convolution with ``groups=8``, so they run as one network yet share no weight.  The first layer
is an ordinary convolution from the shared input to 8c channels, which is the same as 8 separate
first layers (each output channel belongs to one branch).  Every parameter tensor is split the
same way: branch i owns the i-th of 8 equal chunks along dimension 0.
"""

from __future__ import annotations

import os

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from skills.weights import (
    PUSH_DQN_WEIGHTS,
    PUSH_POLICY,
    WeightsError,
    expect_weights,
    load_torch,
    read_json,
    save_torch,
    sidecar_path,
    write_json,
)

from .actions import NUM_DIRECTIONS
from .patch import NUM_CHANNELS

__all__ = ["DEFAULT_WEIGHTS", "PushQNetwork", "load_weights", "save_weights"]

#: The committed weights of the cell's push DQN (with their sidecar ``.json``).
DEFAULT_WEIGHTS = PUSH_DQN_WEIGHTS


def _grouped_conv3x3(in_per_branch: int, out_per_branch: int) -> nn.Conv2d:
    b = NUM_DIRECTIONS
    return nn.Conv2d(b * in_per_branch, b * out_per_branch, 3, padding=1, groups=b)


class PushQNetwork(nn.Module):
    """Q-values of the 8 x 32 x 32 pushes of a local patch.

    Args:
        in_channels: channels of the observation (the patch's NUM_CHANNELS = 5).
        base_channels: feature channels of each branch at full resolution (2x at half).

    Input float32 B x in_channels x H x W (H, W even; 32 x 32 for the paper's patch); output
    B x 8 x H x W, the Q-value of pushing in direction i from each cell.
    """

    def __init__(self, in_channels: int = NUM_CHANNELS, base_channels: int = 16) -> None:
        super().__init__()
        b, c = NUM_DIRECTIONS, base_channels
        self.in_channels = in_channels
        self.base_channels = base_channels
        self.encode_in = nn.Conv2d(in_channels, b * c, 3, padding=1)
        self.encode = _grouped_conv3x3(c, c)
        self.bottom_in = _grouped_conv3x3(c, 2 * c)
        self.bottom = _grouped_conv3x3(2 * c, 2 * c)
        self.up = nn.ConvTranspose2d(b * 2 * c, b * c, 2, stride=2, groups=b)
        self.decode_in = _grouped_conv3x3(2 * c, c)
        self.decode = _grouped_conv3x3(c, c)
        self.head = nn.Conv2d(b * c, b, 1, groups=b)

    @property
    def architecture(self) -> dict[str, int]:
        """The constructor arguments, for sidecars and checkpoints."""
        return {"in_channels": self.in_channels, "base_channels": self.base_channels}

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        n, channels, h, w = x.shape
        if channels != self.in_channels or h % 2 or w % 2:
            raise ValueError(f"expected B x {self.in_channels} x H x W with H, W even, got {tuple(x.shape)}")
        skip = F.relu_(self.encode(F.relu_(self.encode_in(x))))  # in place: ~10 % faster, autograd-safe
        low = F.relu_(self.bottom(F.relu_(self.bottom_in(F.max_pool2d(skip, 2)))))
        up = self.up(low)
        # concatenate per branch, so that the grouped convolution below sees [up_i, skip_i] in group i
        joined = torch.cat([up.view(n, NUM_DIRECTIONS, -1, h, w), skip.view(n, NUM_DIRECTIONS, -1, h, w)], dim=2).view(
            n, -1, h, w
        )
        return self.head(F.relu_(self.decode(F.relu_(self.decode_in(joined)))))

    def q_values(self, observation: np.ndarray) -> np.ndarray:
        """float32 (8 * H * W,) Q-values of one observation (C, H, W), indexed like the actions."""
        with torch.inference_mode():
            x = torch.from_numpy(np.ascontiguousarray(observation, np.float32))[None]
            q = self(x.to(self.encode_in.weight.device))
        return q.reshape(-1).cpu().numpy()


def save_weights(path: str | os.PathLike, model: PushQNetwork, sidecar: dict) -> None:
    """Write ``model``'s state_dict to ``path`` and ``sidecar`` (how it was trained) beside it.

    The sidecar gets an ``architecture`` entry that :func:`load_weights` rebuilds the model from.
    Both files are written atomically.
    """
    save_torch(path, model.state_dict())
    write_json(sidecar_path(path), {**sidecar, "architecture": model.architecture})


def load_weights(path: str | os.PathLike | None = None) -> PushQNetwork:
    """The :class:`PushQNetwork` saved by :func:`save_weights` at ``path`` (default
    :data:`DEFAULT_WEIGHTS`), in eval mode.

    Raises:
        WeightsError: the weight file or its sidecar is missing, unreadable, or does not fit.
    """
    path = expect_weights(DEFAULT_WEIGHTS if path is None else path, PUSH_POLICY)
    sidecar_file = sidecar_path(path)
    architecture = read_json(sidecar_file, "weight sidecar").get("architecture")
    try:
        model = PushQNetwork(**architecture)
    except TypeError as exc:
        raise WeightsError(sidecar_file, f"bad 'architecture' entry {architecture!r} ({exc})") from exc
    state = load_torch(path, "Q-network weight")
    if not isinstance(state, dict):
        raise WeightsError(path, f"holds a {type(state).__name__}, not a state_dict")
    try:
        model.load_state_dict(state)
    except RuntimeError as exc:
        reason = " ".join(str(exc).split())[:400]
        raise WeightsError(path, f"does not fit PushQNetwork{architecture}: {reason}") from exc
    return model.eval()
