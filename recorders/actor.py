"""Turning an expert's continuous command into the step that is executed and recorded."""

from __future__ import annotations

from typing import Literal

import gymnasium as gym
import numpy as np

from gri_data.action_grid import ActionGrid
from gri_data.rollout import StepChoice
from recorders.experts import Expert

Execute = Literal["quantised", "expert"]


class ExpertActor:
    """Quantises (or not), adds noise, and reports what was executed.

    * ``execute="quantised"`` (default): the env runs the grid point, so every stored transition
      is exactly what happened; ``action.expert`` keeps the raw command.
    * ``execute="expert"``: the env runs the raw command; ``action.discrete`` is its nearest index.
    * ``noise``: with this probability a step's action is replaced by a random one (a random grid
      index, or a uniform sample of the action space without a grid), as the paper's autopilot
      made about 10% poor demonstrations. ``action.expert`` still records what the expert wanted.
    """

    def __init__(
        self,
        expert: Expert,
        grid: ActionGrid | None,
        execute: Execute = "quantised",
        noise: float = 0.0,
    ) -> None:
        """Create an actor around ``expert``."""
        self.expert = expert
        self.grid = grid
        self.execute = execute
        self.noise = noise
        self._rng = np.random.default_rng(0)
        self._space: gym.spaces.Box | None = None

    def reset(self, env: gym.Env, seed: int | None) -> None:
        """Reset the expert and seed the noise from the episode seed."""
        self.expert.reset(env, seed)
        self._rng = np.random.default_rng(None if seed is None else [seed, 7])
        self._space = env.action_space if isinstance(env.action_space, gym.spaces.Box) else None

    def __call__(self, observation: np.ndarray) -> StepChoice:
        """One step's choice."""
        command = np.asarray(self.expert(observation), np.float32)
        if self.noise and self._rng.random() < self.noise:
            return self._random(command)
        if self.grid is None:
            return StepChoice(executed=command, expert=command)
        index = int(self.grid.encode(command))
        executed = self.grid.decode(index) if self.execute == "quantised" else command
        return StepChoice(executed=executed, expert=command, index=index)

    def _random(self, command: np.ndarray) -> StepChoice:
        if self.grid is not None:
            index = int(self._rng.integers(self.grid.n))
            return StepChoice(executed=self.grid.decode(index), expert=command, index=index)
        assert self._space is not None
        low, high = (
            np.asarray(self._space.low, np.float64),
            np.asarray(self._space.high, np.float64),
        )
        executed = self._rng.uniform(low, high).astype(np.float32)
        return StepChoice(executed=executed, expert=command)
