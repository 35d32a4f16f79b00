"""Shared fixtures: small episodes made in memory."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from gri_data import ActionGrid, Episode, EpisodeMetadata

GRID = ActionGrid.from_spec("5x3", [-1.0, -1.0], [1.0, 1.0], names=["steering", "throttle"])


def make_episode(
    length: int = 12,
    seed: int = 0,
    camera: bool = False,
    state_dim: int = 17,
    source: str = "expert",
    discrete: bool = True,
) -> Episode:
    """A random but valid episode with a 2-D action on GRID."""
    rng = np.random.default_rng(seed)
    expert = rng.uniform(-1, 1, size=(length, 2)).astype(np.float32)
    index = GRID.encode(expert) if discrete else None
    action = GRID.decode(index) if index is not None else expert
    observations = {"observation.state": rng.normal(size=(length, state_dim)).astype(np.float32)}
    final = {"observation.state": rng.normal(size=state_dim).astype(np.float32)}
    if camera:
        observations["observation.images.front"] = rng.integers(0, 256, (length, 32, 48, 3), dtype=np.uint8)
        final["observation.images.front"] = rng.integers(0, 256, (32, 48, 3), dtype=np.uint8)
    terminated = np.zeros(length, bool)
    truncated = np.zeros(length, bool)
    if length:
        terminated[-1] = seed % 2 == 0
        truncated[-1] = seed % 2 == 1
    return Episode(
        observations=observations,
        final_observation=final,
        action=action,
        reward=rng.normal(size=length).astype(np.float32),
        terminated=terminated,
        truncated=truncated,
        metadata=EpisodeMetadata(
            env_id="highway-fast-v0",
            env_config={"lanes_count": 3},
            seed=seed,
            source=source,
            expert="idm",
            expert_settings={"noise": 0.0},
            action_grid=GRID.to_json() if discrete else None,
            fps=5.0,
        ),
        action_expert=expert if discrete else None,
        action_discrete=index,
    )


@pytest.fixture
def episode_factory() -> Callable[..., Episode]:
    """Build small valid episodes."""
    return make_episode
