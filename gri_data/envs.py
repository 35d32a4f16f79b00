"""Building an env from a dataset's metadata, so recorders and trainers act in the same env."""

from __future__ import annotations

import copy
import os
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from gri_data.errors import GriDataError

# Headless MuJoCo renders only through EGL here (osmesa and glfw fail); a user's choice wins.
os.environ.setdefault("MUJOCO_GL", "egl")

CAMERA_NAME = "render"


class EnvError(GriDataError, ValueError):
    """An env id or config cannot be built."""


def is_highway_env(env_id: str) -> bool:
    """Whether ``env_id`` is registered by highway-env."""
    import highway_env  # noqa: F401  (registers its ids)

    spec = gym.registry.get(env_id)
    return spec is not None and str(spec.entry_point).startswith("highway_env")


@dataclass
class EnvSpec:
    """Everything needed to rebuild the env of a dataset.

    Attributes:
        env_id: The gymnasium id.
        env_config: For highway-env, the ``config`` overrides applied at construction (these are
            stored in every episode's metadata). Empty for other envs.
        camera: Whether frames are rendered offscreen.
        make_kwargs: Extra ``gym.make`` keyword arguments (MuJoCo render width/height).
    """

    env_id: str
    env_config: dict[str, Any] = field(default_factory=dict)
    camera: bool = False
    make_kwargs: dict[str, Any] = field(default_factory=dict)


def highway_config(policy_frequency: float | None = None, **overrides: Any) -> dict[str, Any]:
    """The config gri-data applies to highway-env tasks.

    The action becomes highway-env's ``ContinuousAction`` (acceleration, steering), normalised to
    [-1, 1], so an ``ActionGrid`` can discretise it. The policy frequency defaults to the
    simulation frequency: one decision per simulated frame, the closest match to the paper's 10 FPS
    agents (``highway-fast-v0`` otherwise holds each command for a whole second).

    Args:
        policy_frequency: Decisions per second; None means the env's simulation frequency.
        **overrides: Any other highway-env config keys.
    """
    config: dict[str, Any] = {"action": {"type": "ContinuousAction"}}
    if policy_frequency is not None:
        config["policy_frequency"] = policy_frequency
    config.update(overrides)
    return config


def make_env(spec: EnvSpec) -> gym.Env:
    """Build the env of ``spec``.

    highway-env tasks get their config, observations flattened to a 1-D float32 state, and the
    policy frequency resolved to the simulation frequency when unset. Other envs are built with
    ``gym.make``.

    Raises:
        EnvError: if the id is unknown.
    """
    highway = is_highway_env(spec.env_id)
    kwargs = dict(spec.make_kwargs)
    if spec.camera:
        kwargs["render_mode"] = "rgb_array"
    try:
        env = (
            gym.make(_continuous_safe_id(spec.env_id), config=copy.deepcopy(spec.env_config), **kwargs)
            if highway
            else gym.make(spec.env_id, **kwargs)
        )
    except gym.error.Error as exc:
        raise EnvError(f"cannot build env '{spec.env_id}': {exc}; check the id with gymnasium") from exc
    if highway and "policy_frequency" not in spec.env_config:
        config = env.unwrapped.config  # type: ignore[attr-defined]
        config["policy_frequency"] = config["simulation_frequency"]
    if isinstance(env.observation_space, gym.spaces.Box) and len(env.observation_space.shape) > 1:
        env = gym.wrappers.FlattenObservation(env)
    if isinstance(env.observation_space, gym.spaces.Box) and env.observation_space.dtype != np.float32:
        env = gym.wrappers.TransformObservation(
            env, lambda obs: np.asarray(obs, np.float32), _float32_space(env.observation_space)
        )
    return env


#: highway-env tasks whose reward tests ``action in [0, 2]`` (meta-action ids).
_META_ACTION_REWARDS = {"merge-v0", "roundabout-v0"}


def _continuous_safe_id(env_id: str) -> str:
    """The id to build: a subclass whose reward accepts continuous actions, where needed.

    highway-env's merge-v0 and roundabout-v0 score ``action in [0, 2]`` (meta-action ids) for
    their lane-change reward, which raises on a continuous action array, even inside the
    constructor. The subclass scores a continuous action as "no lane-change action" and changes
    nothing else. Metadata keeps the original id.
    """
    if env_id not in _META_ACTION_REWARDS:
        return env_id
    safe_id = f"gri_data/continuous-{env_id}"
    if safe_id not in gym.registry:
        original = gym.registry[env_id]
        base: Any = gym.envs.registration.load_env_creator(str(original.entry_point))

        def _rewards(self: Any, action: Any) -> dict[str, float]:
            return dict(base._rewards(self, action if np.isscalar(action) else -1))

        patched: Any = type(f"Continuous{base.__name__}", (base,), {"_rewards": _rewards})
        gym.register(safe_id, entry_point=patched, max_episode_steps=original.max_episode_steps)
    return safe_id


def _float32_space(space: gym.spaces.Box) -> gym.spaces.Box:
    return gym.spaces.Box(space.low.astype(np.float32), space.high.astype(np.float32), dtype=np.float32)


def env_fps(env: gym.Env) -> float:
    """Decisions per second: highway-env's policy frequency, else 1 / dt, else render_fps."""
    base = env.unwrapped
    config = getattr(base, "config", None)
    if isinstance(config, dict) and "policy_frequency" in config:
        return float(config["policy_frequency"])
    dt = getattr(base, "dt", None)
    if dt:
        return float(round(1.0 / dt, 6))
    return float(env.metadata.get("render_fps") or 30)


def max_reward(env: gym.Env) -> float | None:
    """The largest per-step reward, when the env documents it (1 for normalised highway-env)."""
    config = getattr(env.unwrapped, "config", None)
    if isinstance(config, dict) and config.get("normalize_reward"):
        return 1.0
    return None
