"""``convert-demos`` and ``inspect-demos``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table
from tqdm import tqdm

from converters.convert import ConvertConfig, convert, open_source
from converters.inspect import DatasetSummary, histogram_lines, plot, summarise, validate
from converters.push import plan_push, push
from gri_data.cli import quiet_third_party_logs, user_errors_exit_2
from gri_data.dataset import open_dataset
from gri_data.episode import Episode

convert_app = typer.Typer(add_completion=False, rich_markup_mode=None, pretty_exceptions_enable=False)
inspect_app = typer.Typer(add_completion=False, rich_markup_mode=None, pretty_exceptions_enable=False)

CONVERT_EPILOG = """\
Examples:

  convert-demos demos/hw-mcap demos/hw-lerobot             # MCAP -> LeRobot (format detected)

  convert-demos demos/hw-lerobot demos/hw-mcap --to mcap

  convert-demos D4RL/door/expert-v2 demos/door              # a local Minari dataset id (or path)

  convert-demos demos/hw-cont demos/hw-27x4 --actions 27x4  # add action.discrete by quantising

  convert-demos demos/hw-lerobot --push USER/NAME --dry-run # list what would be uploaded

Conversion streams one episode at a time and writes beside DST, which appears only when complete.
LeRobot cameras are video by default (what the Hugging Face visualizer shows; lossy); use
--camera-storage image for a bit-exact round trip.
"""


@convert_app.command(epilog=CONVERT_EPILOG)
@user_errors_exit_2
def convert_demos(
    src: Annotated[str, typer.Argument(help="Dataset folder (MCAP or LeRobot), Minari path, or Minari id.")],
    dst: Annotated[Path | None, typer.Argument(help="Output folder (not needed with --push).")] = None,
    to: Annotated[str | None, typer.Option(help="lerobot or mcap (default: the other format).")] = None,
    actions: Annotated[str | None, typer.Option(help="Quantise onto this grid, e.g. 27x4.")] = None,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace DST once complete.")] = False,
    camera_storage: Annotated[
        str, typer.Option(help="LeRobot cameras: video or image (lossless).")
    ] = "video",
    push_to: Annotated[
        str | None, typer.Option("--push", help="Upload a LeRobot dataset (SRC) to this Hub repo id.")
    ] = None,
    dry_run: Annotated[
        bool, typer.Option("--dry-run", help="With --push: list files, upload nothing.")
    ] = False,
    private: Annotated[bool, typer.Option("--private", help="With --push: create a private repo.")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar.")] = False,
) -> None:
    """Convert demonstrations between MCAP and LeRobot v3, import Minari, or push to the Hub."""
    quiet_third_party_logs()
    if push_to is not None:
        _push(Path(src), push_to, dry_run, private)
        return
    if dst is None:
        raise ValueError("DST is missing; give an output folder, or --push REPO_ID")
    config = ConvertConfig(src, dst, to, actions, overwrite, camera_storage)
    _, _, total = open_source(src)
    with tqdm(total=total, unit="ep", disable=quiet, dynamic_ncols=True) as bar:

        def progress(episode: Episode) -> None:
            bar.update()

        summary = convert(config, on_episode=progress)
    for note in summary.notes:
        print(f"note: {note}")
    print(
        f"converted {summary.episodes} episodes ({summary.frames} frames) from {summary.source_format} "
        f"to {summary.target_format}: {dst}"
    )


def _push(root: Path, repo_id: str, dry_run: bool, private: bool) -> None:
    plan = plan_push(root, repo_id)
    for name, size in plan.files:
        print(f"{size:>12,d}  {name}")
    print(f"{len(plan.files)} files, {plan.total_bytes / 1e6:.1f} MB -> {repo_id} (tag {plan.tag})")
    if dry_run:
        print("dry run: nothing uploaded")
        return
    print(f"uploaded: {push(root, plan, private)}")


INSPECT_EPILOG = """\
Examples:

  inspect-demos demos/hw                      # summary table, returns by source, action histogram

  inspect-demos demos/hw --json | jq .returns

  inspect-demos demos/hw --plot hw.png        # returns, action distribution, a reward trace

  inspect-demos demos/hw --validate           # exit 1 with a list of problems, if any
"""


@inspect_app.command(epilog=INSPECT_EPILOG)
@user_errors_exit_2
def inspect_demos(
    path: Annotated[Path, typer.Argument(help="Dataset folder (MCAP or LeRobot).")],
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object instead of text.")] = False,
    plot_to: Annotated[Path | None, typer.Option("--plot", help="Save a PNG figure here.")] = None,
    check: Annotated[bool, typer.Option("--validate", help="Check integrity; exit 1 on problems.")] = False,
) -> None:
    """Summarise a demonstration dataset, plot it, or validate it."""
    quiet_third_party_logs()
    reader = open_dataset(path)
    summary = summarise(reader)
    problems = validate(reader) if check else None
    if as_json:
        data = summary.to_json()
        if problems is not None:
            data["problems"] = problems
        print(json.dumps(data))
    else:
        print_summary(summary)
    if plot_to is not None:
        plot(summary, reader, plot_to)
        if not as_json:
            print(f"plot: {plot_to}")
    if problems:
        if not as_json:
            print(f"{len(problems)} problems:")
            for problem in problems:
                print(f"  - {problem}")
        raise typer.Exit(1)
    if problems is not None and not as_json:
        print("valid: no problems found")


def print_summary(summary: DatasetSummary) -> None:
    """The human-readable summary."""
    console = Console(width=None if Console().is_terminal else 120)
    console.print(
        f"[bold]{summary.path}[/bold]  format {summary.format}, {summary.episodes} episodes, "
        f"{summary.frames} frames, {summary.fps:g} fps, envs {', '.join(sorted(set(summary.env_ids))) or '-'}"
    )
    features = Table(title="features")
    for column in ("name", "dtype", "shape"):
        features.add_column(column)
    for name in summary.feature_names:
        feature = summary.features[name]
        features.add_row(name, feature["dtype"], str(tuple(feature["shape"])))
    console.print(features)
    sources = Table(title="returns by source")
    for column in ("source", "episodes", "frames", "mean", "std", "min", "max", "crash rate", "max reward"):
        sources.add_column(column)
    for source, s in summary.per_source.items():
        peak = f"{s.max_reward:.3f}" if s.max_reward is not None else "-"
        sources.add_row(
            source,
            str(s.episodes),
            str(s.frames),
            f"{s.return_mean:.2f}",
            f"{s.return_std:.2f}",
            f"{s.return_min:.2f}",
            f"{s.return_max:.2f}",
            f"{s.crash_rate:.1%}",
            peak,
        )
    console.print(sources)
    lines = histogram_lines(summary)
    if lines:
        grid = summary.action_grid or {}
        console.print(
            f"action grid {grid.get('spec')} ({', '.join(grid.get('names', []))}), index histogram:"
        )
        for line in lines:
            console.print(line, highlight=False)
    else:
        console.print("action grid: none (continuous actions)")
