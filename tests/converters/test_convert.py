from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from converters.convert import ConvertConfig, convert
from gri_data import create_writer, open_dataset
from gri_data.errors import DatasetExistsError, DatasetNotFoundError
from gri_data.grids import highway_grid
from tests.conftest import make_episode
from tests.gri_data.stores.test_round_trip import assert_same


def write(root: Path, fmt: str, camera: bool, **options: str) -> list:
    episodes = [make_episode(length=6 + i, seed=i, camera=camera) for i in range(3)]
    with create_writer(root, fmt, **options) as writer:
        for ep in episodes:
            writer.add(ep)
    return episodes


@pytest.mark.parametrize("camera", [False, True], ids=["state", "camera"])
@pytest.mark.parametrize("start", ["mcap", "lerobot"])
def test_round_trip_a_b_a_is_bit_exact(tmp_path: Path, start: str, camera: bool) -> None:
    other = "lerobot" if start == "mcap" else "mcap"
    options = {"camera_storage": "image"} if start == "lerobot" else {}
    episodes = write(tmp_path / "a", start, camera, **options)
    first = convert(ConvertConfig(str(tmp_path / "a"), tmp_path / "b", camera_storage="image"))
    assert (first.source_format, first.target_format, first.episodes, first.frames) == (start, other, 3, 21)
    convert(ConvertConfig(str(tmp_path / "b"), tmp_path / "c", camera_storage="image"))
    back = open_dataset(tmp_path / "c")
    assert back.format == start
    for original, again in zip(episodes, back, strict=True):
        assert_same(original, again)
    assert back.info.action_grid == open_dataset(tmp_path / "a").info.action_grid


def test_refuses_to_overwrite_and_leaves_nothing_on_failure(tmp_path: Path) -> None:
    write(tmp_path / "a", "mcap", False)
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "keep.txt").write_text("mine")
    with pytest.raises(DatasetExistsError):
        convert(ConvertConfig(str(tmp_path / "a"), tmp_path / "b"))
    assert [p.name for p in (tmp_path / "b").iterdir()] == ["keep.txt"]
    with pytest.raises(DatasetNotFoundError):
        convert(ConvertConfig(str(tmp_path / "missing"), tmp_path / "c"))
    assert not (tmp_path / "c").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "b"]  # no staging left behind


def test_quantising_a_continuous_highway_dataset(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    ep = make_episode(length=8, discrete=False, state_dim=25)
    ep.action[:] = rng.uniform(-1, 1, ep.action.shape).astype(np.float32)
    with create_writer(tmp_path / "a", "mcap") as writer:
        writer.add(ep)
    summary = convert(ConvertConfig(str(tmp_path / "a"), tmp_path / "b", to="mcap", actions="27x4"))
    assert summary.quantised == "27x4" and "added action.discrete" in summary.notes[0]
    out = open_dataset(tmp_path / "b")[0]
    grid = highway_grid()
    assert open_dataset(tmp_path / "b").info.action_grid == grid
    assert np.array_equal(out.action_discrete, grid.encode(ep.action))
    assert np.array_equal(out.action, ep.action)  # what was executed is untouched

    again = convert(ConvertConfig(str(tmp_path / "b"), tmp_path / "c", to="mcap", actions="9x3"))
    assert "re-quantised from 27x4 to 9x3" in again.notes[0]
    assert open_dataset(tmp_path / "c")[0].action_discrete.max() < 27


def test_minari_import(tmp_path: Path, minari_dataset: str) -> None:
    import minari

    source = minari.load_dataset(minari_dataset)
    summary = convert(ConvertConfig(minari_dataset, tmp_path / "out"))
    assert summary.source_format == "minari" and summary.target_format == "lerobot"
    reader = open_dataset(tmp_path / "out")
    assert len(reader) == 3 == source.total_episodes
    for theirs, ours in zip(source.iterate_episodes(), reader, strict=True):
        assert ours.length == len(theirs.actions)
        assert np.array_equal(ours.observations["observation.state"], theirs.observations[:-1])
        assert np.array_equal(ours.final_observation["observation.state"], theirs.observations[-1])
        assert np.array_equal(ours.action, theirs.actions.astype(np.float32))
        assert np.array_equal(ours.reward, theirs.rewards.astype(np.float32))
        assert np.array_equal(ours.terminated, theirs.terminations)
        assert np.array_equal(ours.truncated, theirs.truncations)
        assert ours.metadata.env_id == "HalfCheetah-v5" and ours.metadata.fps == 20.0
        assert ours.metadata.extra["minari_dataset_id"] == minari_dataset
    # by path as well as by id, and into MCAP
    path = Path(minari.storage.get_dataset_path(minari_dataset))
    convert(ConvertConfig(str(path), tmp_path / "mcap", to="mcap"))
    assert len(open_dataset(tmp_path / "mcap")) == 3


def test_destination_inside_the_source_is_refused(tmp_path: Path) -> None:
    write(tmp_path / "a", "mcap", False)
    with pytest.raises(ValueError, match="overlap"):
        ConvertConfig(str(tmp_path / "a"), tmp_path / "a" / "inner")
    with pytest.raises(ValueError, match="overlap"):
        ConvertConfig(str(tmp_path / "a"), tmp_path, overwrite=True)
