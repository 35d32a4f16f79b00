"""The rollout that turns (env, actor) into an ``Episode``, shared by recorders and trainers."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Protocol

import gymnasium as gym
import numpy as np

from gri_data import features as F
from gri_data.envs import CAMERA_NAME
from gri_data.episode import Episode, EpisodeMetadata

CAMERA_KEY = F.IMAGES_PREFIX + CAMERA_NAME


@dataclass
class StepChoice:
    """What an actor decided for one step.

    Attributes:
        executed: The continuous action the env runs (float32).
        expert: What the expert asked for before quantisation or noise, if recorded.
        index: The action's index in the dataset's grid, if there is one.
    """

    executed: np.ndarray
    expert: np.ndarray | None = None
    index: int | None = None


class Actor(Protocol):
    """Chooses actions; :meth:`reset` is called after every env reset."""

    def reset(self, env: gym.Env, seed: int | None) -> None:
        """Prepare for a new episode of ``env``."""

    def __call__(self, observation: np.ndarray) -> StepChoice:
        """The action for ``observation``."""


def rollout(
    env: gym.Env,
    actor: Actor,
    metadata: EpisodeMetadata,
    *,
    record_expert: bool,
    record_index: bool,
    camera: bool = False,
    max_steps: int | None = None,
) -> Episode:
    """Run one episode from ``env.reset(seed=metadata.seed)`` until it ends.

    Args:
        env: The env, with a 1-D float32 observation.
        actor: The policy; receives the observation, returns a :class:`StepChoice`.
        metadata: The episode's metadata; its seed seeds the reset.
        record_expert: Store ``action.expert`` (the dataset decides, so all episodes agree).
        record_index: Store ``action.discrete``.
        camera: Store ``env.render()`` frames as ``observation.images.render``.
        max_steps: Truncate after this many steps.

    Returns:
        The episode, with the observation after the last step as its final observation.
    """
    obs, _ = env.reset(seed=metadata.seed)
    actor.reset(env, metadata.seed)
    states, frames, actions, experts, indices = [], [], [], [], []
    rewards, terminated, truncated = [], [], []
    while True:
        states.append(np.asarray(obs, np.float32))
        if camera:
            frames.append(_frame(env))
        choice = actor(obs)
        actions.append(np.asarray(choice.executed, np.float32))
        experts.append(choice.executed if choice.expert is None else choice.expert)
        indices.append(-1 if choice.index is None else choice.index)
        obs, reward, term, trunc, info = env.step(choice.executed)
        trunc = trunc or (max_steps is not None and len(actions) >= max_steps)
        rewards.append(float(reward))
        terminated.append(bool(term))
        truncated.append(bool(trunc and not term))
        if term or trunc:
            break
    if "crashed" in info:  # highway-env tells a crash from other endings (merge-v0's success)
        metadata = dataclasses.replace(metadata, extra={**metadata.extra, "crashed": bool(info["crashed"])})
    observations = {F.STATE: np.stack(states)}
    final = {F.STATE: np.asarray(obs, np.float32)}
    if camera:
        observations[CAMERA_KEY] = np.stack(frames)
        final[CAMERA_KEY] = _frame(env)
    return Episode(
        observations=observations,
        final_observation=final,
        action=np.stack(actions),
        reward=np.asarray(rewards, np.float32),
        terminated=np.asarray(terminated),
        truncated=np.asarray(truncated),
        metadata=metadata,
        action_expert=np.stack(experts).astype(np.float32) if record_expert else None,
        action_discrete=np.asarray(indices, np.int64) if record_index else None,
    )


def _frame(env: gym.Env) -> np.ndarray:
    frame = env.render()
    if not isinstance(frame, np.ndarray) or frame.ndim != 3:
        raise ValueError(f"env.render() returned {type(frame).__name__}; build the env with camera=True")
    return np.ascontiguousarray(frame[..., :3], dtype=np.uint8)
