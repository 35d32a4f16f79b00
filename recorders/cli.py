"""``record-demos``: record expert episodes into an MCAP or LeRobot dataset."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table
from tqdm import tqdm

from gri_data.cli import quiet_third_party_logs, user_errors_exit_2
from gri_data.episode import Episode
from recorders.record import RecordConfig, RecordSummary, record

app = typer.Typer(add_completion=False, rich_markup_mode=None, pretty_exceptions_enable=False)

EPILOG = """\
Examples:

  record-demos --env highway-fast-v0 --expert idm --episodes 20 --format lerobot --out demos/hw

  record-demos --env Hopper-v5 --expert policy:runs/hopper-sac --episodes 200 \
      --format mcap --out demos/hopper

Experts: 'idm' is highway-env's IDM (speed) + MOBIL (lane changes) autopilot, driving from
privileged simulator state. 'policy:SOURCE' runs a pretrained policy: a gri-data run directory or
checkpoint.pt (safe, no pickles), a TorchScript file, a Stable-Baselines3 .zip (needs
--trust-pickles, because SB3 zips unpickle code), or package.module:function. TorchScript and
module:function are code you chose to run.

Actions: on highway-env the default grid is the paper's 27x4 (27 steering x 4 throttle/brake values,
108 actions). The env executes the grid point (--execute quantised), so every stored transition is
what happened; the raw command is kept as action.expert. Use --actions none for continuous only.
"""


@app.command(epilog=EPILOG)
@user_errors_exit_2
def record_demos(
    env: Annotated[str, typer.Option(help="Gymnasium env id, e.g. highway-fast-v0 or Hopper-v5.")],
    out: Annotated[Path, typer.Option(help="Dataset directory to write.")],
    expert: Annotated[str, typer.Option(help="'idm' or 'policy:SOURCE' (see below).")] = "idm",
    episodes: Annotated[int, typer.Option(help="Number of episodes; episode i uses seed S+i.")] = 10,
    format: Annotated[str, typer.Option("--format", help="lerobot or mcap.")] = "lerobot",
    actions: Annotated[
        str | None,
        typer.Option(
            help="Grid: STEERINGxTHROTTLE on highway-env (default 27x4), counts per axis "
            "elsewhere (default none), or 'none'."
        ),
    ] = None,
    seed: Annotated[int, typer.Option(help="Seed of the first episode.")] = 0,
    workers: Annotated[int, typer.Option(help="Env processes; output is identical for any count.")] = 1,
    camera: Annotated[
        bool,
        typer.Option("--camera", help="Record rendered RGB frames (observation.images.render)."),
    ] = False,
    policy_frequency: Annotated[
        float | None,
        typer.Option(
            help="highway-env decisions per second (default: the simulation frequency, "
            "5 Hz on highway-fast-v0)."
        ),
    ] = None,
    execute: Annotated[
        str, typer.Option(help="'quantised' (the grid point) or 'expert' (the raw command).")
    ] = "quantised",
    noise: Annotated[
        float,
        typer.Option(help="Probability of replacing an action with a random one; kept in the metadata."),
    ] = 0.0,
    append: Annotated[bool, typer.Option("--append", help="Add episodes to an existing dataset.")] = False,
    overwrite: Annotated[
        bool,
        typer.Option("--overwrite", help="Replace an existing dataset once the new one is complete."),
    ] = False,
    max_steps: Annotated[int | None, typer.Option(help="Truncate episodes after this many steps.")] = None,
    trust_pickles: Annotated[
        bool, typer.Option("--trust-pickles", help="Allow SB3 .zip experts (they unpickle code).")
    ] = False,
    target_speed: Annotated[
        float | None,
        typer.Option(help="IDM desired speed in m/s (default: the top of the reward speed range)."),
    ] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar or summary.")] = False,
) -> None:
    """Record expert demonstrations into a LeRobot v3 or MCAP dataset."""
    if append and overwrite:
        raise ValueError("--append and --overwrite exclude each other; pick one")
    config = RecordConfig(
        env_id=env,
        expert=expert,
        episodes=episodes,
        out=out,
        format=format,
        actions=actions,
        seed=seed,
        workers=workers,
        camera=camera,
        policy_frequency=policy_frequency,
        execute=execute,  # type: ignore[arg-type]
        noise=noise,
        mode="append" if append else "overwrite" if overwrite else "create",
        max_steps=max_steps,
        trust_pickles=trust_pickles,
        target_speed=target_speed,
    )
    quiet_third_party_logs()
    bar = tqdm(total=episodes, unit="ep", disable=True)
    frames = 0

    def start() -> None:
        nonlocal bar
        bar = tqdm(total=episodes, unit="ep", disable=quiet, dynamic_ncols=True)

    def progress(episode: Episode) -> None:
        nonlocal frames
        frames += episode.length
        elapsed = bar.format_dict["elapsed"] or 1e-9
        bar.set_postfix(steps=frames, steps_s=f"{frames / elapsed:.0f}", ret=f"{episode.episode_return:.1f}")
        bar.update()

    try:
        summary = record(config, on_episode=progress, on_start=start)
    finally:
        bar.close()
    if not quiet:
        print_summary(summary)


def print_summary(summary: RecordSummary) -> None:
    """A table of what was recorded."""
    table = Table(title=f"Recorded {summary.out} ({summary.format})", show_header=False)
    table.add_row("episodes", str(summary.episodes))
    table.add_row("frames", str(summary.frames))
    table.add_row("return (mean +- std)", f"{summary.mean_return:.2f} +- {summary.std_return:.2f}")
    table.add_row("reward per step", f"{summary.reward_per_step:.3f}")
    table.add_row("crash (or fall) rate", f"{summary.crash_rate:.1%}")
    if summary.grid:
        table.add_row("action grid", summary.grid)
    if summary.quantisation_mean is not None and summary.quantisation_max is not None:
        mean = ", ".join(f"{v:.4f}" for v in summary.quantisation_mean)
        peak = ", ".join(f"{v:.4f}" for v in summary.quantisation_max)
        table.add_row("quantisation error mean / max", f"[{mean}] / [{peak}]")
    table.add_row("throughput", f"{summary.steps_per_second:.0f} steps/s ({summary.seconds:.1f} s)")
    Console().print(table)
