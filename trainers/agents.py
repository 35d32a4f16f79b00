"""GRI's two agents and the mixer that holds them (Algorithm 1 of the paper).

The mixer *holds* a demonstration agent and an exploration agent and decides, each time a new
episode is to be added, which one supplies it: the demonstration agent with probability
``p_demo``, the exploration agent otherwise. It is not a replay buffer; it feeds one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from gri_data import features as F
from gri_data.action_grid import ActionGrid
from gri_data.episode import Episode, EpisodeMetadata
from gri_data.rollout import StepChoice, rollout
from gri_data.stores.base import DatasetReader
from trainers.replay import EpisodeArrays


class DemoAgent:
    """Sends whole dataset episodes, drawn at random with replacement, every reward set to r_demo."""

    def __init__(self, reader: DatasetReader, r_demo: float, discrete: bool) -> None:
        """Serve episodes of ``reader``; the arrays the trainer needs are cached after first use."""
        if len(reader) == 0:
            raise ValueError(f"dataset {reader.root} has no episodes to demonstrate")
        self.reader, self.r_demo, self.discrete = reader, r_demo, discrete
        self._cache: dict[int, EpisodeArrays] = {}

    def episode(self, rng: np.random.Generator) -> EpisodeArrays:
        """A random demo episode with every reward replaced by ``r_demo``."""
        index = int(rng.integers(len(self.reader)))
        if index not in self._cache:
            self._cache[index] = self._arrays(self.reader[index])
        return self._cache[index]

    def _arrays(self, episode: Episode) -> EpisodeArrays:
        if self.discrete:
            if episode.action_discrete is None:
                raise ValueError(
                    f"{self.reader.root} has no action.discrete; add it with convert-demos --actions 27x4"
                )
            actions: np.ndarray = episode.action_discrete
        else:
            actions = episode.action
        return EpisodeArrays(
            obs=episode.observations[F.STATE].astype(np.float32),
            final_obs=episode.final_observation[F.STATE].astype(np.float32),
            actions=actions,
            rewards=np.full(episode.length, self.r_demo, np.float32),
            terminated=bool(episode.length and episode.terminated[-1]),
            is_demo=True,
        )


class PolicyActor:
    """The exploration agent's actor: the current policy through the dataset's action set."""

    def __init__(self, choose: Callable[[np.ndarray], Any], grid: ActionGrid | None) -> None:
        """``choose(obs)`` returns a grid index (discrete) or a continuous action."""
        self.choose, self.grid = choose, grid

    def reset(self, env: gym.Env, seed: int | None) -> None:
        """Nothing to reset: exploration state lives in the trainer."""

    def __call__(self, observation: np.ndarray) -> StepChoice:
        """The action, decoded to the grid point when the set is discrete."""
        action = self.choose(observation)
        if self.grid is not None:
            index = int(action)
            return StepChoice(executed=self.grid.decode(index), index=index)
        return StepChoice(executed=np.asarray(action, np.float32))


@dataclass
class ExplorationAgent:
    """Runs the current policy in the env with the shared rollout, one episode at a time."""

    env: gym.Env
    env_id: str
    env_config: dict[str, Any]
    grid: ActionGrid | None
    fps: float
    max_steps: int | None = None

    def run(self, actor: PolicyActor, seed: int, source: str = "exploration") -> Episode:
        """One episode from ``env.reset(seed=seed)``."""
        metadata = EpisodeMetadata(
            env_id=self.env_id,
            env_config=self.env_config,
            seed=seed,
            source=source,
            action_grid=self.grid.to_json() if self.grid else None,
            fps=self.fps,
        )
        return rollout(
            self.env,
            actor,
            metadata,
            record_expert=False,
            record_index=self.grid is not None,
            max_steps=self.max_steps,
        )


def to_arrays(episode: Episode, discrete: bool, zero_rewards: bool) -> EpisodeArrays:
    """An exploration episode as buffer input (SQIL sets its rewards to 0)."""
    actions = episode.action_discrete if discrete and episode.action_discrete is not None else episode.action
    rewards = np.zeros_like(episode.reward) if zero_rewards else episode.reward
    return EpisodeArrays(
        obs=episode.observations[F.STATE],
        final_obs=episode.final_observation[F.STATE],
        actions=actions,
        rewards=rewards,
        terminated=bool(episode.length and episode.terminated[-1]),
        is_demo=False,
    )


class GriMixer:
    """Chooses the source of each new episode: demo with probability p_demo, else exploration."""

    def __init__(self, demo: DemoAgent | None, p_demo: float) -> None:
        """Hold the demonstration agent (None for vanilla RL)."""
        if p_demo > 0 and demo is None:
            raise ValueError("--p-demo > 0 needs a --dataset of demonstrations")
        self.demo, self.p_demo = demo, p_demo

    def next_is_demo(self, rng: np.random.Generator) -> bool:
        """Algorithm 1: ``random() >= p_demo`` means exploration."""
        return self.demo is not None and rng.random() < self.p_demo
