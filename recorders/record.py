"""The recording loop: seeded episodes from W worker processes, one writer, a summary at the end."""

from __future__ import annotations

import dataclasses
import multiprocessing as mp
import queue
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gri_data import ActionGrid, Episode, EpisodeMetadata, create_writer
from gri_data.envs import EnvSpec, env_fps, highway_config, is_highway_env, make_env
from gri_data.grids import DEFAULT_HIGHWAY_SPEC, grid_for
from gri_data.rollout import rollout
from gri_data.stores.base import EpisodeWriter, WriteMode
from recorders.actor import Execute, ExpertActor
from recorders.experts import Expert
from recorders.experts.idm import ExpertError, IdmAutopilot, IdmSettings


@dataclass
class RecordConfig:
    """One recording job; validated on construction.

    Attributes:
        env_id: A gymnasium id (highway-env or MuJoCo v5 tasks).
        expert: ``idm`` or ``policy:SOURCE``.
        episodes: How many episodes.
        out: The dataset directory.
        format: ``lerobot`` or ``mcap``.
        actions: Grid spec (``27x4``), ``none``, or None for the default (27x4 on highway-env,
            none elsewhere).
        seed: Episode i uses seed ``seed + i``.
        workers: Env processes; the writer stays single and the order is fixed.
        camera: Record rendered RGB frames.
        policy_frequency: highway-env decisions per second (default: the simulation frequency).
        execute: ``quantised`` or ``expert``.
        noise: Probability of replacing an action with a random one.
        mode: ``create``, ``append`` or ``overwrite``.
        max_steps: Truncate episodes after this many steps.
        trust_pickles: Allow SB3 zips, which unpickle code.
        target_speed: The IDM autopilot's desired speed (m/s).
    """

    env_id: str
    expert: str
    episodes: int
    out: Path
    format: str = "lerobot"
    actions: str | None = None
    seed: int = 0
    workers: int = 1
    camera: bool = False
    policy_frequency: float | None = None
    execute: Execute = "quantised"
    noise: float = 0.0
    mode: WriteMode = "create"
    max_steps: int | None = None
    trust_pickles: bool = False
    target_speed: float | None = None

    def __post_init__(self) -> None:
        """Check values a user can get wrong."""
        self.out = Path(self.out)
        if self.episodes < 1:
            raise ValueError(f"--episodes must be at least 1, got {self.episodes}")
        if self.workers < 1:
            raise ValueError(f"--workers must be at least 1, got {self.workers}")
        if not 0.0 <= self.noise <= 1.0:
            raise ValueError(f"--noise is a probability in [0, 1], got {self.noise}")
        if self.format not in ("lerobot", "mcap"):
            raise ValueError(f"--format must be lerobot or mcap, got '{self.format}'")
        if self.execute not in ("quantised", "expert"):
            raise ValueError(f"--execute must be quantised or expert, got '{self.execute}'")
        if not (self.expert == "idm" or self.expert.startswith("policy:")):
            raise ValueError(f"--expert must be idm or policy:PATH, got '{self.expert}'")
        if self.policy_frequency is not None and self.policy_frequency <= 0:
            raise ValueError(f"--policy-frequency must be positive, got {self.policy_frequency}")
        if self.max_steps is not None and self.max_steps < 1:
            raise ValueError(f"--max-steps must be at least 1, got {self.max_steps}")

    def env_spec(self) -> EnvSpec:
        """The env this job records in."""
        if is_highway_env(self.env_id):
            return EnvSpec(self.env_id, highway_config(self.policy_frequency), camera=self.camera)
        if self.policy_frequency is not None:
            raise ValueError("--policy-frequency applies to highway-env tasks only")
        return EnvSpec(self.env_id, camera=self.camera, make_kwargs=_mujoco_camera(self.camera))

    def grid_spec(self) -> str | None:
        """The grid spec in force."""
        if self.actions is not None:
            return self.actions
        return DEFAULT_HIGHWAY_SPEC if is_highway_env(self.env_id) else None


def _mujoco_camera(camera: bool) -> dict[str, Any]:
    return {"width": 128, "height": 128} if camera else {}


def build_expert(config: RecordConfig) -> Expert:
    """The expert named by ``config.expert``."""
    if config.expert == "idm":
        if not is_highway_env(config.env_id):
            raise ExpertError(f"the idm expert drives highway-env tasks; {config.env_id} is not one")
        return IdmAutopilot(IdmSettings(target_speed=config.target_speed))
    from recorders.experts.policy import load_policy_expert

    return load_policy_expert(config.expert.removeprefix("policy:"), config.trust_pickles)


class _Job:
    """What one process needs to record episodes: env, actor, and the metadata template."""

    def __init__(self, config: RecordConfig) -> None:
        self.config = config
        spec = config.env_spec()
        self.env = make_env(spec)
        self.fps = env_fps(self.env)
        if spec.env_config:
            spec.env_config["policy_frequency"] = self.fps
        self.spec = spec
        self.grid: ActionGrid | None = grid_for(config.env_id, self.env.action_space, config.grid_spec())
        self.expert = build_expert(config)
        self.actor = ExpertActor(self.expert, self.grid, config.execute, config.noise)
        self.record_expert = (self.grid is not None and config.execute == "quantised") or config.noise > 0

    def episode(self, index: int) -> Episode:
        config = self.config
        metadata = EpisodeMetadata(
            env_id=config.env_id,
            env_config=self.spec.env_config,
            seed=config.seed + index,
            source="expert",
            expert=self.expert.name,
            expert_settings={
                **self.expert.settings_json(),
                "noise": config.noise,
                "execute": config.execute,
            },
            action_grid=self.grid.to_json() if self.grid else None,
            fps=self.fps,
        )
        return rollout(
            self.env,
            self.actor,
            metadata,
            record_expert=self.record_expert,
            record_index=self.grid is not None,
            camera=config.camera,
            max_steps=config.max_steps,
        )


_WORKER_JOB: _Job | None = None


def _worker_init(config: RecordConfig) -> None:
    global _WORKER_JOB
    _WORKER_JOB = _Job(config)


def _worker_episode(index: int) -> Episode:
    assert _WORKER_JOB is not None
    return _WORKER_JOB.episode(index)


def _episodes_in_order(config: RecordConfig, job: _Job | None) -> Iterator[Episode]:
    """Episodes 0..N-1 in order, from this process or from a bounded window of worker tasks."""
    if job is not None:
        for i in range(config.episodes):
            yield job.episode(i)
        return
    context = mp.get_context("spawn")
    with ProcessPoolExecutor(config.workers, context, _worker_init, (config,)) as pool:
        pending: list[Future[Episode]] = []
        next_index = 0
        while next_index < config.episodes or pending:
            while next_index < config.episodes and len(pending) < 2 * config.workers:
                pending.append(pool.submit(_worker_episode, next_index))
                next_index += 1
            yield pending.pop(0).result()


@dataclass
class RecordSummary:
    """What a recording produced."""

    out: Path
    format: str
    episodes: int = 0
    frames: int = 0
    returns: list[float] = field(default_factory=list)
    crashed: int = 0
    seconds: float = 0.0
    quantisation_mean: list[float] | None = None
    quantisation_max: list[float] | None = None
    grid: str | None = None

    @property
    def steps_per_second(self) -> float:
        """Recorded steps per wall-clock second, writing included."""
        return self.frames / self.seconds if self.seconds else 0.0

    @property
    def mean_return(self) -> float:
        """Mean episode return."""
        return float(np.mean(self.returns)) if self.returns else 0.0

    @property
    def std_return(self) -> float:
        """Standard deviation of the episode returns."""
        return float(np.std(self.returns)) if self.returns else 0.0

    @property
    def reward_per_step(self) -> float:
        """Total reward over total steps."""
        return float(np.sum(self.returns) / self.frames) if self.frames else 0.0

    @property
    def crash_rate(self) -> float:
        """Fraction of episodes that crashed (fell, on MuJoCo); see ``Episode.crashed``."""
        return self.crashed / self.episodes if self.episodes else 0.0


class _Quantisation:
    """Running per-axis |command - nearest grid point|, over every recorded step."""

    def __init__(self, grid: ActionGrid | None) -> None:
        self.grid = grid
        self.total: np.ndarray | None = None
        self.max: np.ndarray | None = None
        self.count = 0

    def add(self, episode: Episode) -> None:
        if self.grid is None or not episode.length:
            return
        command = episode.action if episode.action_expert is None else episode.action_expert
        err = np.abs(self.grid.quantise(command).astype(np.float64) - command)
        self.total = err.sum(0) if self.total is None else self.total + err.sum(0)
        self.max = err.max(0) if self.max is None else np.maximum(self.max, err.max(0))
        self.count += len(err)


def record(
    config: RecordConfig,
    on_episode: Callable[[Episode], None] | None = None,
    on_start: Callable[[], None] | None = None,
) -> RecordSummary:
    """Record ``config.episodes`` episodes into ``config.out``.

    Episodes are produced in this process (``workers == 1``) or in worker processes, and written
    by a writer thread so that writing overlaps stepping.

    Args:
        config: The job.
        on_episode: Called with each episode once it is queued for writing (progress bars).
        on_start: Called once the inputs are checked and recording begins.

    Returns:
        A summary of what was recorded.

    Raises:
        GriDataError: for bad input (unknown env, unsupported expert, existing dataset, ...).
    """
    summary = RecordSummary(out=config.out, format=config.format)
    writer = create_writer(config.out, config.format, config.mode)
    writer.start()  # refuse an existing dataset before any env is built
    # Episode i of the dataset uses seed S + i, so appending with the same --seed adds new episodes.
    config = dataclasses.replace(config, seed=config.seed + writer.existing_episodes)
    job = _Job(config) if config.workers == 1 else None
    summary.grid = config.grid_spec()
    quantisation: _Quantisation | None = None
    if on_start is not None:
        on_start()
    start = time.perf_counter()
    with _WriterThread(writer) as sink:
        for episode in _episodes_in_order(config, job):
            sink.put(episode)
            summary.episodes += 1
            summary.frames += episode.length
            summary.returns.append(episode.episode_return)
            summary.crashed += int(episode.crashed)
            if quantisation is None:
                grid = episode.metadata.action_grid
                quantisation = _Quantisation(ActionGrid.from_json(grid) if grid else None)
            quantisation.add(episode)
            if on_episode is not None:
                on_episode(episode)
    summary.seconds = time.perf_counter() - start
    if (
        quantisation
        and quantisation.count
        and quantisation.total is not None
        and quantisation.max is not None
    ):
        summary.quantisation_mean = (quantisation.total / quantisation.count).tolist()
        summary.quantisation_max = quantisation.max.tolist()
    return summary


class _WriterThread:
    """A single writer fed through a small queue, so stepping and writing overlap."""

    def __init__(self, writer: EpisodeWriter, depth: int = 4) -> None:
        self.writer = writer
        self.queue: queue.Queue[Episode | None] = queue.Queue(maxsize=depth)
        self.error: BaseException | None = None
        self.thread = threading.Thread(target=self._run, name="gri-writer", daemon=True)

    def _run(self) -> None:
        while (episode := self.queue.get()) is not None:
            if self.error is None:
                try:
                    self.writer.add(episode)
                except BaseException as exc:  # noqa: BLE001 - re-raised in the main thread
                    self.error = exc

    def put(self, episode: Episode) -> None:
        if self.error is not None:
            raise self.error
        self.queue.put(episode)

    def __enter__(self) -> _WriterThread:
        self.thread.start()
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        self.queue.put(None)
        self.thread.join()
        if exc_type is None and self.error is None:
            self.writer.finish()
            return
        self.writer.abort() if self.writer.mode == "overwrite" else self.writer.finish()
        if self.error is not None and exc_type is None:
            raise self.error
