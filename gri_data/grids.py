"""Default action grids: the paper's steering x throttle set for highway-env, uniform elsewhere."""

from __future__ import annotations

import re

import gymnasium as gym
import numpy as np

from gri_data.action_grid import ActionGrid
from gri_data.envs import is_highway_env
from gri_data.errors import ActionGridError

DEFAULT_HIGHWAY_SPEC = "27x4"


def highway_grid(spec: str = DEFAULT_HIGHWAY_SPEC) -> ActionGrid:
    """The paper's action set on highway-env's ``ContinuousAction``: ``STEERINGxTHROTTLE``.

    The spec reads as in the paper, steering values first, but the grid's axes follow
    highway-env's action vector, (acceleration, steering), both normalised to [-1, 1]:

    * steering: ``u * |u|`` for ``u`` evenly spaced in [-1, 1], so values are dense near straight
      ahead, where lane keeping needs fine control, and still reach full lock (pi/4 rad).
      An odd count includes 0.
    * throttle/brake: evenly spaced in [-1, 0.5], i.e. -5 to +2.5 m/s^2 with the default ranges:
      full braking for emergencies, and at most comfortable acceleration (IDM's is 3 m/s^2).
      For 4 values: -5, -2.5, 0, +2.5 m/s^2.

    Args:
        spec: ``"27x4"``-style counts, steering first.

    Raises:
        ActionGridError: if the spec does not have two counts.
    """
    match = re.fullmatch(r"(\d+)x(\d+)", spec.strip())
    if not match:
        raise ActionGridError(f"highway-env action grid '{spec}' must be STEERINGxTHROTTLE, like 27x4")
    n_steer, n_throttle = int(match.group(1)), int(match.group(2))
    if n_steer < 1 or n_throttle < 1:
        raise ActionGridError(f"action grid '{spec}' needs at least one value per axis")
    u = np.linspace(-1.0, 1.0, n_steer) if n_steer > 1 else np.zeros(1)
    throttle = np.linspace(-1.0, 0.5, n_throttle) if n_throttle > 1 else np.zeros(1)
    steering = u * np.abs(u)
    label = f"{n_steer}x{n_throttle}"
    return ActionGrid.from_values([throttle, steering], ["acceleration", "steering"], label)


def grid_for(env_id: str, space: gym.Space, spec: str | None) -> ActionGrid | None:
    """The grid a recording uses: none, the highway grid, or a uniform grid over a Box.

    Args:
        env_id: The env id.
        space: The env's action space.
        spec: ``"27x4"``-style counts, or None for no grid (``"none"`` too).
    """
    if spec is None or spec.lower() == "none":
        return None
    if is_highway_env(env_id):
        return highway_grid(spec)
    if not isinstance(space, gym.spaces.Box):
        raise ActionGridError(f"--actions needs a continuous (Box) action space; {env_id} has {space}")
    names = [f"a{i}" for i in range(space.shape[0])]
    return ActionGrid.from_spec(spec, space.low, space.high, names=names)
