"""Helpers shared by the benchmark scripts."""

from __future__ import annotations

import json
import os
import platform
import statistics
from pathlib import Path
from typing import Any


def machine() -> str:
    """CPU model, core count and Python version, for every results table."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as stream:
            model = next(line.split(":", 1)[1].strip() for line in stream if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}"


def spread(values: list[float]) -> dict[str, float | list[float]]:
    """Median, min, max and every value."""
    return {
        "median": statistics.median(values),
        "min": min(values),
        "max": max(values),
        "all": values,
    }


def write_results(path: str | None, **fields: Any) -> None:
    """Write a benchmark's results as JSON with the machine they were measured on (no-op without a path)."""
    if path:
        Path(path).write_text(json.dumps({"machine": machine(), **fields}, indent=2))
