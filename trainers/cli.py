"""``train-from-dataset``: GRI from a demonstration dataset against online exploration."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table
from tqdm import tqdm

from gri_data.cli import quiet_third_party_logs, user_errors_exit_2
from trainers.config import TrainConfig
from trainers.run import Trainer, resume, train

app = typer.Typer(add_completion=False, rich_markup_mode=None, pretty_exceptions_enable=False)

EPILOG = """\
Examples:

  train-from-dataset --dataset demos/hw --env highway-fast-v0 --algo dqn --p-demo 0.25 \
      --steps 50000 --out runs/gri

  train-from-dataset --env highway-fast-v0 --algo dqn --p-demo 0 --steps 50000 --out runs/dqn   # vanilla RL

  train-from-dataset --dataset demos/hw --env highway-fast-v0 --algo dqn --sqil --out runs/sqil

  train-from-dataset --resume runs/gri --steps 100000                                         # continue

GRI (Chekroun et al. 2022, Algorithm 1): each time an episode is added to the replay buffer it is,
with probability p_demo, a whole dataset episode with every reward replaced by r_demo (the
demonstration agent), else an episode of the current policy in the env (the exploration agent).
Both are learned from by the same RL loss. p_demo 0 is vanilla RL; --sqil sets r_demo = 1 and
exploration rewards to 0. --steps counts env steps; updates are scheduled per transition added
from either source (--updates-per-step). RUN receives checkpoint.pt, metrics.csv, config.json and
learning_curve.png; Ctrl-C saves a checkpoint and stops.
"""


@app.command(epilog=EPILOG)
@user_errors_exit_2
def train_from_dataset(
    out: Annotated[Path | None, typer.Option(help="Run directory (checkpoint.pt, metrics.csv, ...).")] = None,
    env: Annotated[str | None, typer.Option(help="Env id; must be the dataset's env.")] = None,
    algo: Annotated[str, typer.Option(help="dqn | iqn (discrete grid) | sac | ddpg (continuous).")] = "dqn",
    dataset: Annotated[Path | None, typer.Option(help="Demonstrations (MCAP or LeRobot).")] = None,
    p_demo: Annotated[
        float, typer.Option(help="Probability the next episode is a demo (0.25: GRIAD).")
    ] = 0.25,
    r_demo: Annotated[
        float | None, typer.Option(help="Demo reward (default: the reward's max, else the dataset's best).")
    ] = None,
    steps: Annotated[int | None, typer.Option(help="Env steps of exploration (default 50000).")] = None,
    seed: Annotated[int, typer.Option(help="Seed of torch, numpy, exploration and evaluation.")] = 0,
    sqil: Annotated[
        bool, typer.Option("--sqil", help="SQIL baseline: r_demo 1, exploration rewards 0.")
    ] = False,
    updates_per_step: Annotated[float, typer.Option(help="Updates per transition added.")] = 1.0,
    min_buffer: Annotated[int, typer.Option(help="Transitions before updates start.")] = 1_000,
    batch_size: Annotated[
        int | None, typer.Option(help="Batch size (default 64 DQN/IQN, 256 SAC/DDPG).")
    ] = None,
    buffer_size: Annotated[int, typer.Option(help="Replay capacity.")] = 100_000,
    gamma: Annotated[
        float | None, typer.Option(help="Discount (default 0.95 on highway-env, else 0.99).")
    ] = None,
    n_step: Annotated[
        int | None, typer.Option(help="n-step returns (default 3 DQN/IQN, 1 SAC/DDPG).")
    ] = None,
    lr: Annotated[
        float | None, typer.Option(help="Learning rate (default 5e-4 DQN/IQN, 3e-4 SAC/DDPG).")
    ] = None,
    prioritized: Annotated[bool, typer.Option(help="Prioritized replay (DQN family).")] = True,
    double: Annotated[bool, typer.Option(help="Double Q-learning.")] = True,
    dueling: Annotated[bool, typer.Option(help="Dueling head (DQN).")] = True,
    eval_every: Annotated[int, typer.Option(help="Evaluate every N env steps.")] = 5_000,
    eval_episodes: Annotated[int, typer.Option(help="Greedy episodes per evaluation.")] = 5,
    actions: Annotated[
        str | None, typer.Option(help="Grid without a dataset (default 27x4 on highway-env).")
    ] = None,
    device: Annotated[str, typer.Option(help="auto | cpu | cuda.")] = "auto",
    resume_run: Annotated[Path | None, typer.Option("--resume", help="Continue this run directory.")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar.")] = False,
) -> None:
    """Train an agent with General Reinforced Imitation from a demonstration dataset."""
    quiet_third_party_logs()
    _one_torch_thread()
    if resume_run is not None:
        trainer = _with_progress(lambda hook: resume(resume_run, steps, hook), quiet)
    else:
        if out is None or env is None:
            raise ValueError("--out and --env are required (or --resume RUN)")
        config = TrainConfig(
            env_id=env,
            algo=algo,
            out=out,
            dataset=dataset,
            p_demo=p_demo,
            r_demo=r_demo,
            steps=steps or 50_000,
            seed=seed,
            sqil=sqil,
            updates_per_step=updates_per_step,
            min_buffer=min_buffer,
            batch_size=batch_size,
            buffer_size=buffer_size,
            gamma=gamma,
            n_step=n_step,
            lr=lr,
            prioritized=prioritized,
            double=double,
            dueling=dueling,
            eval_every=eval_every,
            eval_episodes=eval_episodes,
            actions=actions,
            device=device,
        )
        trainer = _with_progress(lambda hook: train(config, hook), quiet)
    if not quiet:
        _summary(trainer)


def _one_torch_thread() -> None:
    """Small MLPs gain nothing from a second CPU thread, which the env needs (GRI_TORCH_THREADS overrides)."""
    import os

    import torch

    torch.set_num_threads(int(os.environ.get("GRI_TORCH_THREADS", "1")))


def _with_progress(start: Callable[[Callable[[Trainer], None]], Trainer], quiet: bool) -> Trainer:
    bar: tqdm | None = None

    def hook(trainer: Trainer) -> None:
        nonlocal bar
        if bar is None:
            bar = tqdm(total=trainer.config.steps, unit="step", disable=quiet, dynamic_ncols=True)
            bar.update(trainer.counters.env_steps)
            return
        bar.update(trainer.counters.env_steps - bar.n)
        elapsed = bar.format_dict["elapsed"] or 1e-9
        last = trainer.log.rows[-1] if trainer.log.rows else {}
        bar.set_postfix(
            updates=trainer.backbone.updates,
            upd_s=f"{trainer.backbone.updates / elapsed:.0f}",
            demo=f"{trainer.buffer.demo_fraction:.2f}",
            eval=last.get("eval_return", "-"),
        )

    try:
        return start(hook)
    finally:
        if bar is not None:
            bar.close()


def _summary(trainer: Trainer) -> None:
    rows = trainer.log.rows
    table = Table(title=f"run {trainer.config.out}", show_header=False)
    table.add_row(
        "algo", f"{trainer.config.algo}, p_demo {trainer.config.p_demo}, r_demo {trainer.setup.r_demo}"
    )
    table.add_row(
        "env steps / demo transitions", f"{trainer.counters.env_steps} / {trainer.counters.demo_transitions}"
    )
    table.add_row("updates", str(trainer.backbone.updates))
    table.add_row("realised demo fraction", f"{trainer.buffer.demo_fraction:.3f}")
    if rows:
        table.add_row(
            "last eval return",
            f"{float(rows[-1]['eval_return']):.2f} +- {float(rows[-1]['eval_return_std']):.2f}",
        )
        table.add_row("best eval return", f"{max(float(r['eval_return']) for r in rows):.2f}")
        table.add_row("last eval crash rate", f"{float(rows[-1]['eval_crash_rate']):.0%}")
    if trainer.stop_requested:
        table.add_row("stopped", f"by Ctrl-C; continue with --resume {trainer.config.out}")
    Console().print(table)
