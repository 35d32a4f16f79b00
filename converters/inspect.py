"""``inspect-demos``' engine: a dataset summary (text and JSON), plots, and integrity checks."""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gri_data.action_grid import ActionGrid
from gri_data.dataset import open_dataset
from gri_data.episode import Episode
from gri_data.errors import GriDataError
from gri_data.stores.base import DatasetReader

BARS = " ▁▂▃▄▅▆▇█"


@dataclass
class SourceStats:
    """Return statistics of the episodes of one source (expert or exploration)."""

    episodes: int
    frames: int
    return_mean: float
    return_std: float
    return_min: float
    return_max: float
    crash_rate: float
    max_reward: float | None


@dataclass
class DatasetSummary:
    """Everything ``inspect-demos`` reports; ``to_json`` is the ``--json`` object."""

    path: str
    format: str
    episodes: int
    frames: int
    fps: float
    features: dict[str, dict[str, Any]]
    action_grid: dict[str, Any] | None
    returns: list[float]
    sources: list[str]
    lengths: list[int]
    crashed: list[bool]
    env_ids: list[str]
    per_source: dict[str, SourceStats] = field(default_factory=dict)
    action_histogram: list[int] | None = None

    @property
    def feature_names(self) -> list[str]:
        """Feature names in sorted order."""
        return sorted(self.features)

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        data = asdict(self)
        data["feature_names"] = self.feature_names
        return data


def summarise(reader: DatasetReader) -> DatasetSummary:
    """Stream every episode once and summarise the dataset."""
    info = reader.info
    grid = info.action_grid
    histogram = np.zeros(grid.n, np.int64) if grid is not None else None
    summary = DatasetSummary(
        path=str(reader.root),
        format=reader.format,
        episodes=len(reader),
        frames=0,
        fps=info.fps,
        features=info.features.to_json(),
        action_grid=grid.to_json() if grid else None,
        returns=[],
        sources=[],
        lengths=[],
        crashed=[],
        env_ids=[],
    )
    max_rewards: list[float | None] = []
    for episode in reader:
        summary.frames += episode.length
        summary.returns.append(episode.episode_return)
        summary.sources.append(episode.metadata.source)
        summary.lengths.append(episode.length)
        summary.crashed.append(episode.crashed)
        summary.env_ids.append(episode.metadata.env_id)
        max_rewards.append(float(episode.reward.max()) if episode.length else None)
        if histogram is not None and episode.action_discrete is not None:
            valid = episode.action_discrete[
                (episode.action_discrete >= 0) & (episode.action_discrete < len(histogram))
            ]
            histogram += np.bincount(valid, minlength=len(histogram))
    summary.per_source = _per_source(summary, max_rewards)
    summary.action_histogram = histogram.tolist() if histogram is not None else None
    return summary


def _per_source(summary: DatasetSummary, max_rewards: list[float | None]) -> dict[str, SourceStats]:
    groups: dict[str, list[int]] = defaultdict(list)
    for i, source in enumerate(summary.sources):
        groups[source].append(i)
    out = {}
    for source, idx in sorted(groups.items()):
        returns = np.array([summary.returns[i] for i in idx])
        peaks = [m for i in idx if (m := max_rewards[i]) is not None]
        out[source] = SourceStats(
            episodes=len(idx),
            frames=sum(summary.lengths[i] for i in idx),
            return_mean=float(returns.mean()),
            return_std=float(returns.std()),
            return_min=float(returns.min()),
            return_max=float(returns.max()),
            crash_rate=float(np.mean([summary.crashed[i] for i in idx])),
            max_reward=max(peaks) if peaks else None,
        )
    return out


def sparkline(counts: np.ndarray) -> str:
    """Counts as one line of block characters, scaled to the largest."""
    peak = counts.max() if counts.size else 0
    if peak == 0:
        return BARS[0] * len(counts)
    return "".join(BARS[min(8, math.ceil(8 * c / peak))] for c in counts)


def histogram_lines(summary: DatasetSummary) -> list[str]:
    """The action-index histogram as compact text: one sparkline per grid axis, and the top actions."""
    if summary.action_grid is None or summary.action_histogram is None:
        return []
    grid = ActionGrid.from_json(summary.action_grid)
    counts = np.asarray(summary.action_histogram).reshape(grid.shape)
    total = counts.sum() or 1
    lines = []
    for axis, name in enumerate(grid.names):
        marginal = counts.sum(axis=tuple(a for a in range(counts.ndim) if a != axis))
        values = grid.axes[axis]
        lines.append(f"{name:>12s} {values[0]:+.2f} |{sparkline(marginal)}| {values[-1]:+.2f}")
    top = np.argsort(counts.reshape(-1))[::-1][:5]
    for index in top:
        share = counts.reshape(-1)[index] / total
        if share > 0:
            point = ", ".join(f"{v:+.3f}" for v in grid.decode(int(index)))
            lines.append(f"  action {int(index):4d} ({point}): {share:6.1%}")
    used = int((counts > 0).sum())
    lines.append(f"  {used} of {grid.n} actions used")
    return lines


def validate(reader: DatasetReader) -> list[str]:
    """Integrity problems, one line each: schema, lengths, NaNs, grid, metadata. Empty if none."""
    problems: list[str] = []
    info = reader.info
    lengths = reader.episode_lengths()
    for i in range(len(reader)):
        try:
            episode = reader[i]
        except GriDataError as exc:  # the Episode refuses NaN rewards, bad dtypes, ...
            problems.append(f"episode {i}: {exc}")
            continue
        where = f"episode {i}"
        try:
            info.check(episode, where)
        except GriDataError as exc:
            problems.append(str(exc))
        if episode.length != lengths[i]:
            problems.append(f"{where}: {episode.length} steps but the index says {lengths[i]}")
        problems.extend(_check_values(episode, where))
        problems.extend(_check_grid(episode, info.action_grid, where))
    return problems


def _check_values(episode: Episode, where: str) -> list[str]:
    out = []
    for key, value in episode.columns().items():
        if value.dtype.kind == "f" and not np.all(np.isfinite(value)):
            out.append(f"{where}: '{key}' holds NaN or infinite values")
    if episode.length and (episode.terminated[:-1].any() or episode.truncated[:-1].any()):
        out.append(f"{where}: next.done or next.truncated is set before the last step")
    if episode.length and episode.terminated[-1] and episode.truncated[-1]:
        out.append(f"{where}: the last step is both terminated and truncated")
    return out


def _check_grid(episode: Episode, grid: ActionGrid | None, where: str) -> list[str]:
    if episode.action_discrete is None or grid is None:
        return []
    index = episode.action_discrete
    if np.any((index < 0) | (index >= grid.n)):
        return [f"{where}: action.discrete has indices outside [0, {grid.n})"]
    # Only recordings that executed the grid point promise action == decode(index); a dataset
    # quantised after recording (convert-demos --actions) keeps the raw executed action.
    executed_grid = episode.metadata.expert_settings.get("execute") == "quantised"
    if (
        executed_grid
        and "quantised_after_recording" not in episode.metadata.extra
        and not np.array_equal(grid.decode(index), episode.action)
    ):
        off = int(np.sum(np.any(grid.decode(index) != episode.action, axis=1)))
        return [f"{where}: {off} executed actions are not the grid points of their indices"]
    return []


def plot(summary: DatasetSummary, reader: DatasetReader, path: str | Path, episode: int = 0) -> None:
    """Save a figure: return histogram by source, action distribution, and one reward trace."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    for source in sorted(set(summary.sources)):
        values = [r for r, s in zip(summary.returns, summary.sources, strict=True) if s == source]
        axes[0].hist(values, bins=min(30, max(5, len(values))), alpha=0.7, label=source)
    axes[0].set(title="episode returns", xlabel="return", ylabel="episodes")
    axes[0].legend()
    _plot_actions(axes[1], summary, reader)
    if len(reader):
        trace = reader[episode]
        axes[2].plot(np.arange(trace.length) / summary.fps, trace.reward)
        axes[2].set(
            title=f"episode {episode} reward (return {trace.episode_return:.1f})",
            xlabel="time [s]",
            ylabel="reward",
        )
    fig.suptitle(f"{summary.path} ({summary.format}, {summary.episodes} episodes, {summary.frames} frames)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_actions(ax: Any, summary: DatasetSummary, reader: DatasetReader) -> None:
    if summary.action_grid is not None and summary.action_histogram is not None:
        grid = ActionGrid.from_json(summary.action_grid)
        counts = np.asarray(summary.action_histogram).reshape(grid.shape)
        if counts.ndim == 2:
            from matplotlib.colors import LogNorm

            masked = np.ma.masked_equal(counts, 0)
            image = ax.imshow(masked, aspect="auto", origin="lower", cmap="viridis", norm=LogNorm())
            ax.set(title="action.discrete counts (log)", ylabel=grid.names[0], xlabel=grid.names[1])
            for values, set_ticks in ((grid.axes[0], ax.set_yticks), (grid.axes[1], ax.set_xticks)):
                ticks = np.linspace(0, len(values) - 1, min(len(values), 7)).round().astype(int)
                set_ticks(ticks, [f"{values[t]:+.2f}" for t in ticks])
            ax.figure.colorbar(image, ax=ax)
            return
        ax.bar(np.arange(grid.n), summary.action_histogram)
        ax.set(title="action.discrete counts", xlabel="index")
        return
    if len(reader):
        actions = reader[0].action
        for dim in range(actions.shape[1]):
            ax.hist(actions[:, dim], bins=30, alpha=0.5, label=f"a{dim}")
        ax.set(title="episode 0 action values", xlabel="value")
        ax.legend()


def inspect_path(path: str | Path) -> tuple[DatasetReader, DatasetSummary]:
    """Open and summarise a dataset."""
    reader = open_dataset(path)
    return reader, summarise(reader)
