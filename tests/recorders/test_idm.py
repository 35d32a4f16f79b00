from __future__ import annotations

import numpy as np
import pytest

from gri_data.envs import EnvSpec, highway_config, make_env
from gri_data.grids import highway_grid
from recorders.experts.idm import ExpertError, IdmAutopilot


def drive(env_id: str, seeds: range, steps: int, quantise: bool) -> tuple[float, int]:
    env = make_env(EnvSpec(env_id, highway_config()))
    grid = highway_grid()
    expert = IdmAutopilot()
    total, count, crashes = 0.0, 0, 0
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        expert.reset(env, seed)
        for _ in range(steps):
            command = expert(obs)
            assert command.shape == (2,) and np.all(np.abs(command) <= 1)
            obs, reward, terminated, truncated, _ = env.step(grid.quantise(command) if quantise else command)
            total, count = total + reward, count + 1
            if terminated or truncated:
                crashes += int(terminated)
                break
    return total / count, crashes


def test_quantised_autopilot_drives_well_on_highway_fast() -> None:
    """Short runs; the 20-episode figure is in BENCHMARKS.md. Random actions score ~0.23."""
    per_step, crashes = drive("highway-fast-v0", range(2), 40, quantise=True)
    assert crashes == 0
    assert per_step > 0.6


@pytest.mark.parametrize("env_id", ["merge-v0", "roundabout-v0"])
def test_autopilot_runs_on_other_tasks(env_id: str) -> None:
    per_step, crashes = drive(env_id, range(1), 15, quantise=True)
    assert crashes == 0 and per_step > 0.3


def test_autopilot_refuses_parking() -> None:
    env = make_env(EnvSpec("parking-v0", highway_config()))
    env.reset(seed=0)
    with pytest.raises(ExpertError, match="parking"):
        IdmAutopilot().reset(env, 0)
