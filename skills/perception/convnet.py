"""The Affordance ConvNet: RGB-D frame in, suction affordance map out (architecture and weight files).

A compact fully convolutional encoder-decoder (a three-level U-Net) that runs at a reduced
resolution, by default 160x120 (a quarter of the camera's 640x480 per side), and upsamples its
output to the camera's resolution.  Input channels: R, G, B in [0, 1] and the height above the table
divided by ``ConvNetConfig.height_scale`` and clipped to [0, 1] (0 where depth is missing).

Weights are a ``state_dict`` saved with :func:`torch.save` next to a JSON sidecar of the same name
(``.json``) that holds the network's :class:`ConvNetConfig` and how it was trained; training itself
lives with the simulator.  Files are written atomically and read with ``weights_only=True``
(:mod:`skills.weights`); every failure is a :class:`skills.weights.WeightsError`.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import cv2
import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from robots.interface import RGBDFrame
from skills.perception.geometry import height_above_table
from skills.weights import (
    AFFORDANCE_CONVNET,
    AFFORDANCE_CONVNET_WEIGHTS,
    WeightsError,
    expect_weights,
    load_torch,
    save_torch,
    sidecar_path,
    write_json,
)

#: The committed weights of the cell's Affordance ConvNet (with their sidecar ``.json``).
DEFAULT_WEIGHTS = AFFORDANCE_CONVNET_WEIGHTS


@dataclass(frozen=True)
class ConvNetConfig:
    """Architecture and pre-processing of an :class:`AffordanceConvNet`.

    Attributes:
        input_rows, input_cols: resolution the network runs at, pixels.
        width: channels of the first level (doubled at each of the two lower levels).
        height_scale: height above the table mapped to 1 in the depth channel, metres.
        table_height: world z of the table top, metres.
    """

    input_rows: int = 120
    input_cols: int = 160
    width: int = 16
    height_scale: float = 0.30
    table_height: float = 0.0

    def __post_init__(self) -> None:
        for name in ("input_rows", "input_cols"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value > 0 and value % 4 == 0):
                raise ValueError(f"ConvNetConfig.{name} must be a positive multiple of 4, got {value!r}")
        if not (isinstance(self.width, int) and self.width > 0):
            raise ValueError(f"ConvNetConfig.width must be a positive integer, got {self.width!r}")
        if not self.height_scale > 0:
            raise ValueError(f"ConvNetConfig.height_scale must be positive, got {self.height_scale!r}")


def _conv_block(in_channels: int, out_channels: int) -> nn.Sequential:
    """Two 3x3 convolutions, each with batch norm and ReLU."""
    return nn.Sequential(
        nn.Conv2d(in_channels, out_channels, 3, padding=1, bias=False),
        nn.BatchNorm2d(out_channels),
        nn.ReLU(inplace=True),
        nn.Conv2d(out_channels, out_channels, 3, padding=1, bias=False),
        nn.BatchNorm2d(out_channels),
        nn.ReLU(inplace=True),
    )


class AffordanceConvNet(nn.Module):
    """Three-level U-Net: (N, 4, rows, cols) RGB-D -> (N, 1, rows, cols) affordance logits.

    ``forward`` returns logits (train with ``BCEWithLogitsLoss``); :meth:`predict` applies the sigmoid
    and returns the map at the camera's resolution.  Rows and columns must be multiples of 4.
    """

    def __init__(self, config: ConvNetConfig | None = None) -> None:
        super().__init__()
        self.config = ConvNetConfig() if config is None else config
        w = self.config.width
        self.encode1 = _conv_block(4, w)
        self.encode2 = _conv_block(w, 2 * w)
        self.bottom = _conv_block(2 * w, 4 * w)
        self.decode2 = _conv_block(4 * w + 2 * w, 2 * w)
        self.decode1 = _conv_block(2 * w + w, w)
        self.head = nn.Conv2d(w, 1, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        level1 = self.encode1(x)
        level2 = self.encode2(F.max_pool2d(level1, 2))
        bottom = self.bottom(F.max_pool2d(level2, 2))
        up2 = self.decode2(torch.cat([F.interpolate(bottom, scale_factor=2.0), level2], dim=1))
        up1 = self.decode1(torch.cat([F.interpolate(up2, scale_factor=2.0), level1], dim=1))
        return self.head(up1)

    def predict(self, frame: RGBDFrame) -> np.ndarray:
        """Affordance of ``frame``, float32 HxW in [0, 1] at the frame's resolution.

        Runs in eval mode without gradients; the module's training mode is restored afterwards.
        """
        was_training = self.training
        self.eval()
        try:
            with torch.inference_mode():
                logits = self(preprocess(frame, self.config))
                full = F.interpolate(logits, size=frame.shape, mode="bilinear", align_corners=False)
                return torch.sigmoid(full)[0, 0].numpy().astype(np.float32, copy=False)
        finally:
            self.train(was_training)


def preprocess(frame: RGBDFrame, config: ConvNetConfig | None = None) -> torch.Tensor:
    """The network's input for ``frame``: (1, 4, input_rows, input_cols) float32 tensor of R, G, B in
    [0, 1] and height above the table / height_scale in [0, 1] (0 where depth is missing)."""
    config = ConvNetConfig() if config is None else config
    size = (config.input_cols, config.input_rows)  # cv2 takes (width, height)
    rgb = cv2.resize(np.asarray(frame.rgb), size, interpolation=cv2.INTER_AREA).astype(np.float32) / 255
    height = height_above_table(frame, config.table_height) / np.float32(config.height_scale)
    height = np.clip(np.nan_to_num(height, nan=0.0), 0.0, 1.0)
    height = cv2.resize(height, size, interpolation=cv2.INTER_AREA)
    channels = np.concatenate([rgb, height[..., None]], axis=-1)
    return torch.from_numpy(np.ascontiguousarray(channels.transpose(2, 0, 1)))[None]


def save_weights(path: str | Path, model: AffordanceConvNet, sidecar: dict) -> Path:
    """Write ``model``'s state_dict to ``path`` and its sidecar (``config`` plus ``sidecar``, e.g. how
    it was trained, under ``training``) next to it, each atomically; returns ``path``."""
    path = Path(path)
    save_torch(path, model.state_dict())
    meta = {"network": type(model).__name__, "config": asdict(model.config), "training": sidecar}
    write_json(sidecar_path(path), meta)
    return path


def load_weights(path: str | Path | None = None) -> AffordanceConvNet:
    """The network saved at ``path`` by :func:`save_weights` (default :data:`DEFAULT_WEIGHTS`), in eval mode.

    Raises:
        WeightsError: the weight file or its sidecar is missing or unreadable, is not weights (a Git
            LFS pointer, an HTML page, a truncated file...), or the weights do not fit the
            architecture the sidecar describes; the message names the file and the reason.
    """
    path = expect_weights(DEFAULT_WEIGHTS if path is None else path, AFFORDANCE_CONVNET)
    meta_path = sidecar_path(path)
    try:
        config = ConvNetConfig(**json.loads(meta_path.read_text())["config"])
    except (ValueError, KeyError, TypeError) as exc:
        raise WeightsError(meta_path, f"not a valid AffordanceConvNet sidecar ({exc!r})") from exc
    state = load_torch(path, "PyTorch weight")
    model = AffordanceConvNet(config)
    try:
        model.load_state_dict(state)
    except (RuntimeError, TypeError, AttributeError) as exc:
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else repr(exc)
        raise WeightsError(path, f"weights do not fit AffordanceConvNet{config} ({reason})") from exc
    return model.eval()
