"""Resolving a config against its dataset and env: the env spec, the action set, r_demo, gamma."""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from gri_data import features as F
from gri_data.action_grid import ActionGrid
from gri_data.dataset import open_dataset
from gri_data.envs import EnvSpec, env_fps, highway_config, is_highway_env, make_env, max_reward
from gri_data.errors import FeatureMismatchError
from gri_data.grids import DEFAULT_HIGHWAY_SPEC, grid_for
from gri_data.stores.base import DatasetReader
from trainers.config import TrainConfig


@dataclass
class RunSetup:
    """What a config resolves to before training starts."""

    reader: DatasetReader | None
    spec: EnvSpec
    grid: ActionGrid | None
    obs_dim: int
    action_dim: int
    gamma: float
    r_demo: float
    fps: float
    action_low: np.ndarray | None = None
    action_high: np.ndarray | None = None


def resolve(config: TrainConfig) -> RunSetup:
    """Open the dataset, rebuild its env, and check that the two agree.

    Raises:
        FeatureMismatchError: when the dataset and the env disagree (id, observation, grid).
    """
    reader = open_dataset(config.dataset) if config.dataset is not None else None
    spec = _env_spec(config, reader)
    env = make_env(spec)
    fps = env_fps(env)
    grid = _grid(config, reader, env)
    obs_space = env.observation_space
    if not isinstance(obs_space, gym.spaces.Box) or len(obs_space.shape) != 1:
        raise FeatureMismatchError(
            f"{config.env_id}: the trainer needs a 1-D Box observation, got {obs_space}"
        )
    action_space = env.action_space
    action_dim = action_space.shape[0] if isinstance(action_space, gym.spaces.Box) else 1
    if reader is not None:
        _check_dataset(config, reader, obs_space.shape[0], action_dim)
    r_demo = _r_demo(config, reader, env)
    env.close()
    # highway-fast-v0 at 5 Hz: 0.95 looks ~4 s ahead; MuJoCo's usual 0.99 elsewhere.
    gamma = config.gamma if config.gamma is not None else (0.95 if is_highway_env(config.env_id) else 0.99)
    low = np.asarray(action_space.low, np.float32) if isinstance(action_space, gym.spaces.Box) else None
    high = np.asarray(action_space.high, np.float32) if isinstance(action_space, gym.spaces.Box) else None
    return RunSetup(
        reader, spec, grid, int(obs_space.shape[0]), int(action_dim), gamma, r_demo, fps, low, high
    )


def _env_spec(config: TrainConfig, reader: DatasetReader | None) -> EnvSpec:
    if reader is not None and len(reader):
        metadata = reader.episode_metadata(0)
        if metadata.env_id not in ("unknown", config.env_id):
            raise FeatureMismatchError(
                f"the dataset was recorded on {metadata.env_id} but --env is {config.env_id}; "
                "train on the dataset's env so demos and exploration share one MDP"
            )
        if is_highway_env(config.env_id):
            return EnvSpec(config.env_id, dict(metadata.env_config))
    return EnvSpec(config.env_id, highway_config() if is_highway_env(config.env_id) else {})


def _grid(config: TrainConfig, reader: DatasetReader | None, env: gym.Env) -> ActionGrid | None:
    if not config.discrete:
        if not isinstance(env.action_space, gym.spaces.Box):
            raise FeatureMismatchError(f"--algo {config.algo} needs a continuous action space")
        return None
    if reader is not None and config.p_demo > 0:
        grid = reader.info.action_grid
        if grid is None:
            raise FeatureMismatchError(
                f"{reader.root} has no action grid, which --algo {config.algo} needs; "
                "add one with convert-demos --actions 27x4"
            )
    else:
        spec = config.actions or (DEFAULT_HIGHWAY_SPEC if is_highway_env(config.env_id) else None)
        grid = grid_for(config.env_id, env.action_space, spec) if spec else None
        if grid is None:
            raise FeatureMismatchError(f"--algo {config.algo} needs a grid: pass --actions, e.g. 5x5")
    space = env.action_space
    if not isinstance(space, gym.spaces.Box) or space.shape != (len(grid.axes),):
        raise FeatureMismatchError(
            f"the action grid {grid.spec} does not fit {config.env_id}'s actions {space}"
        )
    return grid


def _check_dataset(config: TrainConfig, reader: DatasetReader, obs_dim: int, action_dim: int) -> None:
    state = reader.info.features.features.get(F.STATE)
    if state is None or state.shape != (obs_dim,):
        got = state.shape if state is not None else "none"
        raise FeatureMismatchError(
            f"{reader.root}: observation.state has shape {got} but {config.env_id} observes ({obs_dim},)"
        )
    action = reader.info.features.features.get(F.ACTION)
    if action is None or action.shape != (action_dim,):
        got = action.shape if action is not None else "none"
        raise FeatureMismatchError(
            f"{reader.root}: action has shape {got} but {config.env_id} takes ({action_dim},) actions"
        )
    if config.discrete and config.p_demo > 0 and F.ACTION_DISCRETE not in reader.info.features.features:
        raise FeatureMismatchError(
            f"{reader.root} has no action.discrete; add it with convert-demos --actions"
        )


def _r_demo(config: TrainConfig, reader: DatasetReader | None, env: gym.Env) -> float:
    """The paper's choices: the reward's maximum, else the best per-step reward the expert reached."""
    if config.sqil:
        return 1.0
    if config.r_demo is not None:
        return config.r_demo
    top = max_reward(env)
    if top is not None:
        return top
    if reader is not None:
        peaks = [_max_reward(reader, i) for i in range(len(reader))]
        values = [p for p in peaks if p is not None]
        if values:
            return max(values)
    return 1.0


def _max_reward(reader: DatasetReader, index: int) -> float | None:
    episode = reader[index]
    return float(episode.reward.max()) if episode.length else None
