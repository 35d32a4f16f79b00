"""Experts: the highway-env autopilot and pretrained-policy loaders, behind one protocol."""

from __future__ import annotations

from typing import Any, Protocol

import gymnasium as gym
import numpy as np


class Expert(Protocol):
    """Produces continuous commands in the env's action space."""

    name: str

    def reset(self, env: gym.Env, seed: int | None = None) -> None:
        """Bind to ``env`` after its reset."""

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        """The continuous command for ``observation``."""

    def settings_json(self) -> dict[str, Any]:
        """Settings for the episode metadata."""
