"""metrics.csv, the learning-curve plot, and TensorBoard when it is installed."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

#: Columns every metrics.csv has, in order (DESIGN.md promises the first four).
COLUMNS = [
    "env_steps",
    "demo_transitions",
    "updates",
    "eval_return",
    "eval_return_std",
    "eval_crash_rate",
    "eval_length",
    "demo_fraction",
    "explore_episodes",
    "demo_episodes",
    "epsilon",
    "loss",
    "wall_s",
]


class MetricsLog:
    """Rows of ``metrics.csv``, rewritten whole on every append so the file is always complete."""

    def __init__(self, path: Path) -> None:
        """Load existing rows, if any (a resumed run)."""
        self.path = path
        self.rows: list[dict[str, Any]] = []
        if path.is_file():
            with open(path, newline="") as stream:
                self.rows = list(csv.DictReader(stream))
        self._tensorboard: Any = None

    def append(self, row: dict[str, Any]) -> None:
        """Add a row and rewrite the file atomically."""
        self.rows.append(row)
        self._write()
        self._log_tensorboard(row)

    def truncate_after(self, env_steps: int) -> None:
        """Drop rows logged after ``env_steps`` (they belong to a run that was not checkpointed)."""
        self.rows = [r for r in self.rows if float(r["env_steps"]) <= env_steps]
        self._write()

    def _write(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(f".{self.path.name}.tmp")
        with open(tmp, "w", newline="") as stream:
            writer = csv.DictWriter(stream, fieldnames=COLUMNS, extrasaction="ignore")
            writer.writeheader()
            writer.writerows(self.rows)
        tmp.replace(self.path)

    def _log_tensorboard(self, row: dict[str, Any]) -> None:
        if self._tensorboard is None:
            try:
                from torch.utils.tensorboard import SummaryWriter
            except ImportError:
                self._tensorboard = False
                return
            self._tensorboard = SummaryWriter(str(self.path.parent / "tensorboard"))
        if self._tensorboard is False:
            return
        step = int(row["env_steps"])
        for key, value in row.items():
            if key != "env_steps" and isinstance(value, int | float):
                self._tensorboard.add_scalar(key, value, step)
        self._tensorboard.flush()


def plot_learning_curve(rows: list[dict[str, Any]], path: Path) -> None:
    """Eval return (with its spread) and crash rate against env steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    if not rows:
        return
    steps = np.array([float(r["env_steps"]) for r in rows])
    mean = np.array([float(r["eval_return"]) for r in rows])
    std = np.array([float(r["eval_return_std"]) for r in rows])
    crash = np.array([float(r["eval_crash_rate"]) for r in rows])
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4))
    left.plot(steps, mean, marker="o")
    left.fill_between(steps, mean - std, mean + std, alpha=0.2)
    left.set(title="evaluation return", xlabel="env steps", ylabel="return")
    right.plot(steps, crash, marker="o", color="tab:red")
    right.set(title="evaluation crash rate", xlabel="env steps", ylim=(-0.05, 1.05))
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
