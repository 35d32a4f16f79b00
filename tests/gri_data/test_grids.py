from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from gri_data.errors import ActionGridError
from gri_data.grids import grid_for, highway_grid


def test_paper_grid_on_highway_axes() -> None:
    grid = highway_grid("27x4")
    assert grid.n == 108
    assert grid.names == ("acceleration", "steering")  # highway-env's action order
    assert grid.shape == (4, 27)
    assert np.allclose(grid.axes[0], [-1.0, -0.5, 0.0, 0.5])
    steering = grid.axes[1]
    assert steering[13] == 0.0 and steering[0] == -1.0 and steering[-1] == 1.0
    assert np.all(np.diff(np.diff(steering)[13:]) > 0)  # steps grow away from straight ahead


@pytest.mark.parametrize("spec", ["27", "27x4x2", "x4", "0x4"])
def test_bad_highway_specs(spec: str) -> None:
    with pytest.raises(ActionGridError):
        highway_grid(spec)


def test_grid_for_other_envs_is_uniform_or_none() -> None:
    space = gym.spaces.Box(-2.0, 2.0, shape=(3,), dtype=np.float32)
    assert grid_for("Hopper-v5", space, None) is None
    assert grid_for("Hopper-v5", space, "none") is None
    grid = grid_for("Hopper-v5", space, "3x3x5")
    assert grid is not None and grid.n == 45 and np.allclose(grid.axes[2], np.linspace(-2, 2, 5))
    with pytest.raises(ActionGridError, match="Box"):
        grid_for("CartPole-v1", gym.spaces.Discrete(2), "3")
