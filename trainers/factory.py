"""Building the backbone a config names, behind one small protocol."""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
import torch
from torch import nn

from trainers.backbones import DiscreteBackbone, DiscreteSettings
from trainers.config import TrainConfig
from trainers.replay import Batch
from trainers.setup import RunSetup


class Backbone(Protocol):
    """What the loop needs of any off-policy learner."""

    updates: int

    def act(self, obs: np.ndarray, explore: bool, rng: np.random.Generator, epsilon: float) -> Any:
        """An action (a grid index for discrete backbones)."""

    def update(self, batch: Batch) -> tuple[float, np.ndarray]:
        """One gradient step; the loss and per-sample |TD| (for priorities)."""

    def policy_module(self) -> nn.Module:
        """The acting network exported into checkpoints."""

    def state_dict(self) -> dict[str, Any]:
        """Everything to resume."""

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""


def build_backbone(config: TrainConfig, setup: RunSetup, device: torch.device) -> Backbone:
    """The backbone of ``config.algo``."""
    if config.discrete:
        assert setup.grid is not None
        settings = DiscreteSettings(
            hidden=config.hidden,
            lr=config.lr or 5e-4,
            double=config.double,
            dueling=config.dueling,
            target_update=config.target_update,
        )
        return DiscreteBackbone(config.algo, setup.obs_dim, setup.grid.n, settings, device)
    from trainers.continuous import build_continuous

    return build_continuous(config, setup, device)
