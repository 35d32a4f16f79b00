"""Fixtures for converter tests: a real Minari dataset made with DataCollector."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest


@pytest.fixture
def minari_dataset(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> str:
    """A 3-episode HalfCheetah-v5 Minari dataset under a private MINARI_DATASETS_PATH."""
    import minari

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    env = minari.DataCollector(gym.make("HalfCheetah-v5", max_episode_steps=20))
    for seed in range(3):
        env.reset(seed=seed)
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            done = terminated or truncated
    env.create_dataset("gri/halfcheetah-random-v0", algorithm_name="random", author="tests")
    return "gri/halfcheetah-random-v0"
