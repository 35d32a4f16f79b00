"""BENCHMARKS.md is generated from benchmarks/results, and its tables judge targets from the numbers."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"


@pytest.fixture(scope="module")
def tables() -> Any:
    sys.path.insert(0, str(BENCH))
    try:
        import tables as module

        yield module
    finally:
        sys.path.remove(str(BENCH))


def test_benchmarks_md_matches_the_committed_results() -> None:
    done = subprocess.run(
        [sys.executable, str(BENCH / "run.py"), "--check"], capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stderr


def _spread(value: float) -> dict[str, float]:
    return {"median": value, "min": value, "max": value}


def test_recording_table_flags_a_ratio_below_target(tables: Any) -> None:
    rows = [
        {"workload": "w", "camera": False, "store": store, "bare_steps_per_s": _spread(100.0),
         "record_steps_per_s": _spread(100.0 * ratio), "ratio": _spread(ratio)}
        for store, ratio in (("mcap", 0.95), ("lerobot", 0.42))
    ]  # fmt: skip
    table = tables.recording({"results": rows})
    mcap, lerobot = table.splitlines()[2:]
    assert mcap.endswith("| meets |")
    assert "**misses** (0.42)" in lerobot


def test_stores_table_compares_each_store_with_parquet(tables: Any) -> None:
    def row(store: str, write_us: float) -> dict[str, Any]:
        return {"workload": "state", "store": store, "write_us_per_step": _spread(write_us),
                "read_steps_per_s": _spread(1000.0), "bytes_per_step": _spread(100.0)}  # fmt: skip

    table = tables.stores({"results": [row("mcap", 3.0), row("lerobot", 300.0), row("parquet", 2.0)]})
    mcap, lerobot, _ = table.splitlines()[2:]
    assert "| 1.50x |" in mcap and mcap.endswith("| meets |")
    assert "**misses** (150.0x)" in lerobot


def test_rewrite_only_touches_marked_blocks(tables: Any) -> None:
    markdown = "prose 1\n<!-- BEGIN replay -->\nstale\n<!-- END replay -->\nprose 2\n"
    out = tables.rewrite(markdown)
    assert out.startswith("prose 1\n<!-- BEGIN replay -->\n| operation |")
    assert out.endswith("<!-- END replay -->\nprose 2\n")
    assert "stale" not in out
