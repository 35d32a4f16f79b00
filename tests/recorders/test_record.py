from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gri_data import open_dataset
from gri_data.errors import DatasetExistsError
from gri_data.grids import highway_grid
from recorders.experts.idm import ExpertError
from recorders.record import RecordConfig, record

HIGHWAY = "highway-fast-v0"


def config(tmp_path: Path, **kwargs: object) -> RecordConfig:
    base: dict[str, object] = {
        "env_id": HIGHWAY,
        "expert": "idm",
        "episodes": 2,
        "out": tmp_path / "ds",
        "format": "mcap",
        "max_steps": 12,
    }
    base.update(kwargs)
    return RecordConfig(**base)  # type: ignore[arg-type]


@pytest.mark.parametrize("fmt", ["mcap", "lerobot"])
def test_records_quantised_idm_episodes(tmp_path: Path, fmt: str) -> None:
    summary = record(config(tmp_path, format=fmt, seed=5))
    assert summary.episodes == 2 and summary.frames == 24
    reader = open_dataset(tmp_path / "ds")
    grid = highway_grid()
    assert reader.info.action_grid == grid and reader.info.fps == 5.0
    for i, ep in enumerate(reader):
        assert ep.metadata.seed == 5 + i and ep.metadata.source == "expert" and ep.metadata.expert == "idm"
        assert ep.metadata.env_config["policy_frequency"] == 5.0
        assert ep.metadata.env_config["action"] == {"type": "ContinuousAction"}
        assert ep.action_discrete is not None and ep.action_expert is not None
        # the env executed exactly the grid point of each stored index
        assert np.array_equal(ep.action, grid.decode(ep.action_discrete))
        assert np.array_equal(ep.action_discrete, grid.encode(ep.action_expert))
        assert ep.observations["observation.state"].shape == (12, 25)
        assert ep.truncated[-1] and not ep.terminated.any()
        assert ep.reward.mean() > 0.5
    assert summary.quantisation_mean is not None and summary.quantisation_max is not None
    assert all(m <= x for m, x in zip(summary.quantisation_mean, summary.quantisation_max, strict=True))
    assert summary.reward_per_step == pytest.approx(sum(summary.returns) / 24)


def test_same_dataset_for_any_worker_count(tmp_path: Path) -> None:
    record(config(tmp_path, out=tmp_path / "one", episodes=3, workers=1))
    record(config(tmp_path, out=tmp_path / "two", episodes=3, workers=2))
    one, two = open_dataset(tmp_path / "one"), open_dataset(tmp_path / "two")
    assert len(one) == len(two) == 3
    for a, b in zip(one, two, strict=True):
        assert a.metadata == b.metadata
        for key, value in a.columns().items():
            assert np.array_equal(value, b.columns()[key]), key


def test_execute_expert_keeps_the_raw_command(tmp_path: Path) -> None:
    record(config(tmp_path, execute="expert", episodes=1))
    ep = open_dataset(tmp_path / "ds")[0]
    assert ep.action_expert is None  # identical to action, so not stored twice
    assert ep.action_discrete is not None
    assert np.array_equal(ep.action_discrete, highway_grid().encode(ep.action))
    assert not np.array_equal(ep.action, highway_grid().decode(ep.action_discrete))
    assert ep.metadata.expert_settings["execute"] == "expert"


def test_noise_replaces_actions_and_is_recorded(tmp_path: Path) -> None:
    record(config(tmp_path, noise=0.5, episodes=1, max_steps=40))
    ep = open_dataset(tmp_path / "ds")[0]
    assert ep.metadata.expert_settings["noise"] == 0.5
    assert ep.action_expert is not None and ep.action_discrete is not None
    replaced = ep.action_discrete != highway_grid().encode(ep.action_expert)
    assert 0.2 < replaced.mean() < 0.8


def test_camera_frames_are_real_renders(tmp_path: Path) -> None:
    record(config(tmp_path, camera=True, episodes=1, max_steps=3))
    ep = open_dataset(tmp_path / "ds")[0]
    frames = ep.observations["observation.images.render"]
    assert frames.shape == (3, 150, 600, 3) and frames.dtype == np.uint8
    assert frames.std() > 10  # not an all-black frame
    assert ep.final_observation["observation.images.render"].shape == (150, 600, 3)


def test_existing_dataset_is_refused_before_recording(tmp_path: Path) -> None:
    record(config(tmp_path, episodes=1))
    with pytest.raises(DatasetExistsError):
        record(config(tmp_path, episodes=1))
    record(config(tmp_path, episodes=1, mode="append"))  # same --seed: continues at seed 0 + 1
    assert [m.seed for m in (open_dataset(tmp_path / "ds").episode_metadata(i) for i in range(2))] == [0, 1]


def test_idm_refuses_non_highway_envs(tmp_path: Path) -> None:
    with pytest.raises(ExpertError, match="highway-env"):
        record(config(tmp_path, env_id="Hopper-v5"))


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("episodes", 0, "episodes"),
        ("noise", 1.5, "noise"),
        ("format", "csv", "format"),
        ("expert", "me", "expert"),
    ],
)
def test_config_validation(tmp_path: Path, field: str, value: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        config(tmp_path, **{field: value})
