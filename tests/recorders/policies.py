"""Importable policies for the module:function expert tests."""

from __future__ import annotations

import numpy as np


def half_throttle(observation: np.ndarray) -> np.ndarray:
    """A fixed action for any MuJoCo task with 6 actuators."""
    return np.full(6, 0.5, np.float32)
