from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from converters.cli import convert_app, inspect_app
from gri_data import create_writer
from gri_data.stores.card import read_card_header
from tests.conftest import GRID, make_episode

runner = CliRunner()


def write(root: Path, fmt: str = "mcap", n: int = 3) -> list:
    sources = ["expert", "expert", "exploration"]
    episodes = [make_episode(length=5 + i, seed=i, source=sources[i]) for i in range(n)]
    with create_writer(root, fmt) as writer:
        for ep in episodes:
            writer.add(ep)
    return episodes


@pytest.mark.parametrize("fmt", ["mcap", "lerobot"])
def test_json_field_by_field(tmp_path: Path, fmt: str) -> None:
    episodes = write(tmp_path / "ds", fmt)
    result = runner.invoke(inspect_app, [str(tmp_path / "ds"), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["format"] == fmt
    assert data["episodes"] == 3 and data["frames"] == 18 and data["fps"] == 5.0
    assert data["returns"] == pytest.approx([ep.episode_return for ep in episodes])
    assert data["sources"] == ["expert", "expert", "exploration"]
    assert data["lengths"] == [5, 6, 7]
    assert data["action_grid"]["spec"] == GRID.spec
    assert data["action_grid"]["names"] == ["steering", "throttle"]
    assert data["feature_names"] == sorted(episodes[0].columns())
    assert data["features"]["observation.state"] == {"dtype": "float32", "shape": [17]}
    expected = np.bincount(np.concatenate([ep.action_discrete for ep in episodes]), minlength=GRID.n)
    assert data["action_histogram"] == expected.tolist()
    assert data["per_source"]["exploration"]["episodes"] == 1
    assert data["per_source"]["expert"]["return_mean"] == pytest.approx(np.mean(data["returns"][:2]))


def test_text_summary_and_plot(tmp_path: Path) -> None:
    write(tmp_path / "ds")
    result = runner.invoke(inspect_app, [str(tmp_path / "ds"), "--plot", str(tmp_path / "p.png")])
    assert result.exit_code == 0, result.output
    for text in ("3 episodes", "18 frames", "observation.state", "exploration", "steering", "actions used"):
        assert text in result.output
    png = (tmp_path / "p.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_validate_finds_problems(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    good = make_episode(seed=0)
    good.metadata.expert_settings["execute"] = "quantised"
    off_grid = dataclasses.replace(good, action=good.action + np.float32(0.01))
    nan_obs = make_episode(seed=2)
    nan_obs.observations["observation.state"][1, 3] = np.nan
    with create_writer(root, "mcap") as writer:
        for ep in (good, off_grid, nan_obs):
            writer.add(ep)
    result = runner.invoke(inspect_app, [str(root), "--validate"])
    assert result.exit_code == 1, result.output
    assert "episode 1: 12 executed actions are not the grid points" in result.output
    assert "episode 2: 'observation.state' holds NaN" in result.output
    assert "episode 0" not in result.output
    ok = runner.invoke(inspect_app, [str(tmp_path / "ds"), "--validate", "--json"])
    assert len(json.loads(ok.output)["problems"]) == 2


def test_card_yaml_and_push_dry_run(tmp_path: Path) -> None:
    write(tmp_path / "ds", "lerobot")
    header = read_card_header(tmp_path / "ds")
    assert header["configs"] == [{"config_name": "default", "data_files": "data/*/*.parquet"}]
    assert "LeRobot" in header["tags"] and "robotics" in header["task_categories"]
    card = (tmp_path / "ds" / "README.md").read_text()
    assert "highway-fast-v0" in card and "| exploration | 1 |" in card and "r_demo" in card
    result = runner.invoke(convert_app, [str(tmp_path / "ds"), "--push", "me/hw", "--dry-run"])
    assert result.exit_code == 0, result.output
    assert "meta/info.json" in result.output and "README.md" in result.output
    assert "meta/gri_data/episodes.jsonl" in result.output
    assert "tag v3.0" in result.output and "nothing uploaded" in result.output


def test_push_refuses_mcap(tmp_path: Path) -> None:
    write(tmp_path / "ds")
    result = runner.invoke(convert_app, [str(tmp_path / "ds"), "--push", "me/hw", "--dry-run"])
    assert result.exit_code == 2 and "not a LeRobot dataset" in result.output


def test_convert_cli(tmp_path: Path) -> None:
    write(tmp_path / "ds")
    result = runner.invoke(convert_app, [str(tmp_path / "ds"), str(tmp_path / "lr"), "--quiet"])
    assert result.exit_code == 0, result.output
    assert "converted 3 episodes (18 frames) from mcap to lerobot" in result.output
    again = runner.invoke(convert_app, [str(tmp_path / "ds"), str(tmp_path / "lr"), "--quiet"])
    assert again.exit_code == 2 and again.output.startswith("error: ")
    assert runner.invoke(inspect_app, [str(tmp_path / "nothing")]).exit_code == 2


def test_camera_dataset_works_with_lerobot_dataset_viz(tmp_path: Path) -> None:
    """The HF visualizer needs a video feature and 1-D float32 features; lerobot's own viewer runs."""
    import os
    import subprocess
    import sys

    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root = tmp_path / "ds"
    with create_writer(root, "lerobot") as writer:
        writer.add(make_episode(length=6, camera=True))
    meta = LeRobotDataset("local/ds", root=root).meta
    assert meta.video_keys == ["observation.images.front"]
    for key in ("observation.state", "action", "next.reward"):
        assert meta.features[key]["dtype"] == "float32" and len(meta.features[key]["shape"]) == 1
    viz = Path(sys.executable).with_name("lerobot-dataset-viz")
    out = tmp_path / "viz"
    subprocess.run(
        [
            str(viz),
            "--repo-id",
            "local/ds",
            "--root",
            str(root),
            "--episode-index",
            "0",
            "--save",
            "1",
            "--output-dir",
            str(out),
        ],
        check=True,
        capture_output=True,
        timeout=300,
        env={**os.environ, "HF_HUB_OFFLINE": "1"},
    )
    saved = list(out.glob("*.rrd"))
    assert len(saved) == 1 and saved[0].stat().st_size > 1000
