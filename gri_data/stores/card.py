"""The Hugging Face dataset card (``README.md``) of every LeRobot dataset gri-data writes."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from gri_data.action_grid import ActionGrid
from gri_data.stores.base import DatasetInfo
from gri_data.version import __version__

CARD_FILE = "README.md"


def card_text(repo_name: str, info: DatasetInfo, records: list[dict[str, Any]]) -> str:
    """The card: YAML the Hub viewer reads, then a description a person reads.

    Args:
        repo_name: The dataset's name (its folder or repo id).
        info: The dataset info.
        records: Per-episode metadata records (with ``episode_return``, ``length``, ...).
    """
    env_ids = sorted({str(r.get("env_id", "unknown")) for r in records}) or ["unknown"]
    experts = sorted({str(r.get("expert")) for r in records if r.get("expert")})
    header = {
        "task_categories": ["robotics", "reinforcement-learning"],
        "tags": ["LeRobot", "gri-data", "demonstrations", *env_ids],
        "configs": [{"config_name": "default", "data_files": "data/*/*.parquet"}],
    }
    lines = ["---", yaml.safe_dump(header, sort_keys=False).strip(), "---", "", f"# {repo_name}", ""]
    lines += [
        f"Expert demonstrations recorded with [gri-data](https://pypi.org/project/gri-data/) {__version__}, "
        "in the LeRobot v3 format, for General Reinforced Imitation (GRI).",
        "",
        f"- **Environment**: {', '.join(env_ids)} at {info.fps:g} steps per second",
        f"- **Expert**: {', '.join(experts) or 'unknown'}",
        f"- **Episodes**: {len(records)}, **frames**: {sum(int(r.get('length', 0)) for r in records)}",
        f"- **Action grid**: {_grid_line(info.action_grid)}",
        f"- **Features**: {', '.join(f'`{k}`' for k in info.features.keys)}",
        "",
        "## Returns by source",
        "",
        "| source | episodes | return mean | return std | max reward per step | crash rate |",
        "|---|---|---|---|---|---|",
        *_source_rows(records),
        "",
        "`next.reward` is the environment's true reward. For GRI, demo episodes enter the replay buffer",
        "with every reward replaced by `r_demo`, the maximum of the reward (1 for highway-env's normalised",
        "reward) or the highest per-step reward the expert reached (the table's max reward per step, as",
        "the paper did on MuJoCo).",
        "",
        "## Loading",
        "",
        "```python",
        "from lerobot.datasets.lerobot_dataset import LeRobotDataset",
        f'ds = LeRobotDataset("USER/{repo_name}")  # from the Hub, or add root="path/to/{repo_name}"',
        "",
        "from gri_data import open_dataset  # episodes with metadata and final observations",
        "reader = open_dataset(ds.root)",
        "```",
        "",
    ]
    return "\n".join(lines)


def _grid_line(grid: ActionGrid | None) -> str:
    if grid is None:
        return "none (continuous actions)"
    axes = "; ".join(
        f"{n}: {len(a)} values in [{a[0]:+.3g}, {a[-1]:+.3g}]"
        for n, a in zip(grid.names, grid.axes, strict=True)
    )
    return f"{grid.spec}, {grid.n} discrete actions (`action.discrete`); {axes}"


def _source_rows(records: list[dict[str, Any]]) -> list[str]:
    groups: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for record in records:
        groups[str(record.get("source", "expert"))].append(record)
    rows = []
    for source, group in sorted(groups.items()):
        returns = np.array([float(r.get("episode_return", 0.0)) for r in group])
        peaks = [float(r["max_reward"]) for r in group if r.get("max_reward") is not None]
        crashes = np.mean([bool(r.get("crashed", False)) for r in group])
        peak = f"{max(peaks):.4g}" if peaks else "n/a"
        stats = f"{returns.mean():.3f} | {returns.std():.3f} | {peak} | {crashes:.1%}"
        rows.append(f"| {source} | {len(group)} | {stats} |")
    return rows


def write_card(root: Path, info: DatasetInfo, records: list[dict[str, Any]]) -> None:
    """Write ``root/README.md``; a card the user edited (no gri-data marker) is left alone."""
    path = root / CARD_FILE
    if path.exists() and "gri-data" not in path.read_text():
        return
    path.write_text(card_text(root.name, info, records))


def read_card_header(root: Path) -> dict[str, Any]:
    """The YAML header of a card, parsed (for tests and the validator)."""
    text = (root / CARD_FILE).read_text()
    _, header, _ = text.split("---", 2)
    data = yaml.safe_load(header)
    return data if isinstance(data, dict) else {}
