from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from gri_data import create_writer, open_dataset
from gri_data.errors import (
    CorruptEpisodeWarning,
    DatasetExistsError,
    DatasetNotFoundError,
    FeatureMismatchError,
)
from tests.conftest import make_episode

FORMATS = ["mcap", "lerobot"]


def write(root: Path, fmt: str, n: int = 2, **kwargs: object) -> None:
    with create_writer(root, fmt, **kwargs) as writer:  # type: ignore[arg-type]
        for i in range(n):
            writer.add(make_episode(seed=i))


def test_missing_empty_and_foreign_paths(tmp_path: Path) -> None:
    with pytest.raises(DatasetNotFoundError, match="does not exist"):
        open_dataset(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(DatasetNotFoundError, match="empty"):
        open_dataset(tmp_path / "empty")
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("hi")
    with pytest.raises(DatasetNotFoundError, match="not a gri-data dataset"):
        open_dataset(tmp_path / "other")


def test_truncated_mcap_keeps_the_readable_episodes(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    write(root, "mcap", n=3)
    victim = root / "episodes" / "episode_000001.mcap"
    victim.write_bytes(victim.read_bytes()[: victim.stat().st_size // 2])
    with pytest.warns(CorruptEpisodeWarning, match="episode_000001.mcap"):
        reader = open_dataset(root)
    assert len(reader) == 2
    assert [reader.episode_metadata(i).seed for i in range(2)] == [0, 2]
    assert np.array_equal(reader[1].reward, make_episode(seed=2).reward)


def test_lerobot_dataset_without_our_metadata_reads_with_defaults(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    write(root, "lerobot", n=2)
    shutil.rmtree(root / "meta" / "gri_data")
    reader = open_dataset(root)
    assert len(reader) == 2
    ep = reader[1]
    expected = make_episode(seed=1)
    assert np.array_equal(ep.reward, expected.reward)
    assert np.array_equal(ep.action_discrete, expected.action_discrete)
    assert ep.metadata.env_id == "unknown" and ep.metadata.source == "expert"
    assert np.array_equal(ep.final_observation["observation.state"], ep.observations["observation.state"][-1])
    assert reader.info.action_grid is None


@pytest.mark.parametrize("fmt", FORMATS)
def test_feature_mismatch_is_refused(tmp_path: Path, fmt: str) -> None:
    root = tmp_path / "ds"
    with create_writer(root, fmt) as writer:
        writer.add(make_episode(seed=0))
        with pytest.raises(FeatureMismatchError, match="observation.state"):
            writer.add(make_episode(seed=1, state_dim=5))
        with pytest.raises(FeatureMismatchError, match="missing"):
            writer.add(make_episode(seed=1, discrete=False))
    assert len(open_dataset(root)) == 1
    with pytest.raises(FeatureMismatchError), create_writer(root, fmt, mode="append") as writer:
        writer.add(make_episode(seed=3, state_dim=5))
    assert len(open_dataset(root)) == 1


@pytest.mark.parametrize("fmt", FORMATS)
def test_existing_dataset_is_not_touched_without_a_mode(tmp_path: Path, fmt: str) -> None:
    root = tmp_path / "ds"
    write(root, fmt, n=2)
    before = {p: p.read_bytes() for p in root.rglob("*") if p.is_file()}
    with (
        pytest.raises(DatasetExistsError, match="append or overwrite"),
        create_writer(root, fmt) as writer,
    ):
        writer.add(make_episode(seed=5))
    after = {p: p.read_bytes() for p in root.rglob("*") if p.is_file()}
    assert before == after


@pytest.mark.parametrize("fmt", FORMATS)
def test_overwrite_replaces_only_on_success(tmp_path: Path, fmt: str) -> None:
    root = tmp_path / "ds"
    write(root, fmt, n=2)
    with (
        pytest.raises(RuntimeError, match="boom"),
        create_writer(root, fmt, mode="overwrite") as writer,
    ):
        writer.add(make_episode(seed=7))
        raise RuntimeError("boom")
    assert [open_dataset(root).episode_metadata(i).seed for i in range(2)] == [0, 1]
    with create_writer(root, fmt, mode="overwrite") as writer:
        writer.add(make_episode(seed=7))
    reader = open_dataset(root)
    assert len(reader) == 1 and reader.episode_metadata(0).seed == 7
    assert not any(p.name.startswith(".ds") for p in tmp_path.iterdir())


def test_finish_is_idempotent(tmp_path: Path) -> None:
    writer = create_writer(tmp_path / "ds", "mcap")
    writer.add(make_episode())
    writer.finish()
    writer.finish()
    assert len(open_dataset(tmp_path / "ds")) == 1


def test_mcap_info_names_are_checked(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    write(root, "mcap", n=1)
    (root / "episodes" / "notes.mcap").write_text("not an episode")  # ignored: not our file pattern
    assert len(open_dataset(root)) == 1
    info = json.loads((root / "gri_dataset.json").read_text())
    assert info["format"] == "gri-data-mcap"


def test_overwrite_refuses_a_folder_that_is_not_a_dataset(tmp_path: Path) -> None:
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "thesis.tex").write_text("precious")
    with pytest.raises(DatasetExistsError, match="no gri-data dataset"):
        create_writer(tmp_path / "mine", "mcap", mode="overwrite")
    assert (tmp_path / "mine" / "thesis.tex").read_text() == "precious"


def test_mcap_episodes_sort_numerically(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    write(root, "mcap", n=2)
    (root / "episodes" / "episode_000001.mcap").rename(root / "episodes" / "episode_1000000.mcap")
    reader = open_dataset(root)
    assert [p.name for p in reader.files] == ["episode_000000.mcap", "episode_1000000.mcap"]
    assert reader.next_index == 1_000_001
