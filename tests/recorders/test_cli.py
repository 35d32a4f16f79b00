from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from gri_data import open_dataset
from recorders.cli import app

runner = CliRunner()


def test_record_demos_writes_the_dataset_and_a_summary(tmp_path: Path) -> None:
    out = tmp_path / "hw"
    result = runner.invoke(
        app,
        [
            "--env",
            "highway-fast-v0",
            "--expert",
            "idm",
            "--episodes",
            "2",
            "--format",
            "lerobot",
            "--out",
            str(out),
            "--actions",
            "27x4",
            "--seed",
            "3",
            "--max-steps",
            "10",
        ],
    )
    assert result.exit_code == 0, result.output
    assert "episodes" in result.output and "27x4" in result.output and "quantisation" in result.output
    reader = open_dataset(out)
    assert reader.format == "lerobot" and len(reader) == 2 and reader.num_frames == 20
    assert [reader.episode_metadata(i).seed for i in range(2)] == [3, 4]
    assert reader.info.action_grid is not None and reader.info.action_grid.n == 108
    ep = reader[1]
    assert ep.action_discrete is not None and np.all((ep.action_discrete >= 0) & (ep.action_discrete < 108))


def test_bad_input_is_one_line_and_exit_2(tmp_path: Path) -> None:
    cases = [
        ["--env", "nope-v0", "--out", str(tmp_path / "a")],
        ["--env", "highway-fast-v0", "--out", str(tmp_path / "b"), "--noise", "2"],
        ["--env", "Hopper-v5", "--out", str(tmp_path / "c"), "--expert", "idm"],
        ["--env", "highway-fast-v0", "--out", str(tmp_path / "d"), "--actions", "27by4"],
    ]
    for args in cases:
        result = runner.invoke(app, [*args, "--quiet"])
        assert result.exit_code == 2, (args, result.output)
        lines = [line for line in result.output.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith("error: "), result.output
        assert "Traceback" not in result.output


def test_existing_output_is_untouched(tmp_path: Path) -> None:
    out = tmp_path / "ds"
    args = [
        "--env",
        "highway-fast-v0",
        "--episodes",
        "1",
        "--format",
        "mcap",
        "--out",
        str(out),
        "--max-steps",
        "3",
        "--quiet",
    ]
    assert runner.invoke(app, args).exit_code == 0
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    result = runner.invoke(app, args)
    assert result.exit_code == 2 and "--append" in result.output
    assert before == {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}


def test_installed_entry_point_help_teaches() -> None:
    exe = Path(sys.executable).with_name("record-demos")
    result = subprocess.run([str(exe), "--help"], capture_output=True, text=True, check=True)
    for word in ("--expert", "--trust-pickles", "27x4", "policy:"):
        assert word in result.stdout
