"""The training loop: GRI's mixer feeds one replay buffer; evaluate, log, checkpoint, resume."""

from __future__ import annotations

import json
import signal
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from gri_data.envs import make_env
from trainers.agents import DemoAgent, ExplorationAgent, GriMixer, PolicyActor, to_arrays
from trainers.checkpoint import export_policy, load_checkpoint, save_checkpoint
from trainers.config import TrainConfig
from trainers.factory import Backbone, build_backbone
from trainers.replay import ReplayBuffer
from trainers.report import MetricsLog, plot_learning_curve
from trainers.setup import RunSetup, resolve

#: Streams of episode seeds; see :func:`episode_seed`.
EXPLORE, EVALUATE = 1, 2


def episode_seed(run_seed: int, stream: int, index: int) -> int:
    """A reset seed for episode ``index`` of a stream (exploration or evaluation) of a run.

    Derived through ``numpy.random.SeedSequence`` so streams and runs do not share seeds, and
    evaluation uses the same seeds at every evaluation of a run.
    """
    return int(np.random.SeedSequence([run_seed, stream, index]).generate_state(1)[0])


@dataclass
class Counters:
    """Loop state that a checkpoint must restore for a resumed run to match an unbroken one."""

    env_steps: int = 0
    demo_transitions: int = 0
    explore_episodes: int = 0
    demo_episodes: int = 0
    next_eval: int = 0
    pending_updates: float = 0.0
    losses: list[float] = field(default_factory=list)


class Trainer:
    """One GRI run; :meth:`run` trains until ``config.steps`` env steps."""

    def __init__(self, config: TrainConfig, setup: RunSetup | None = None) -> None:
        """Resolve the config and build everything; nothing is written yet."""
        self.config = config
        self.setup = setup or resolve(config)
        self.device = _device(config.device)
        torch.manual_seed(config.seed)
        self.rng = np.random.default_rng(config.seed)
        self.backbone: Backbone = build_backbone(config, self.setup, self.device)
        action_shape = () if config.discrete else (self.setup.action_dim,)
        action_dtype = np.int64 if config.discrete else np.float32
        self.buffer = ReplayBuffer(
            config.buffer_size,
            self.setup.obs_dim,
            action_shape,
            action_dtype,
            self.setup.gamma,
            config.n,
            prioritized=config.prioritized and config.discrete,
        )
        reader = self.setup.reader
        demo = (
            DemoAgent(reader, self.setup.r_demo, config.discrete)
            if reader is not None and config.p_demo > 0
            else None
        )
        self.mixer = GriMixer(demo, config.p_demo)
        self.explorer = self._agent()
        self.evaluator = self._agent()
        self.counters = Counters(next_eval=config.eval_every)
        self.log = MetricsLog(config.out / "metrics.csv")
        self.stop_requested = False
        self._started = time.perf_counter()

    def _agent(self) -> ExplorationAgent:
        spec = self.setup.spec
        return ExplorationAgent(
            make_env(spec),
            spec.env_id,
            spec.env_config,
            self.setup.grid,
            self.setup.fps,
            self.config.max_episode_steps,
        )

    def epsilon(self) -> float:
        """Linear epsilon decay over ``eps_fraction`` of the run's env steps."""
        c = self.config
        progress = min(1.0, self.counters.env_steps / max(1.0, c.eps_fraction * c.steps))
        return c.eps_start + progress * (c.eps_end - c.eps_start)

    def _add_episode(self) -> None:
        """Algorithm 1: one new episode into the buffer, from the demo agent with probability p_demo."""
        c, n = self.config, self.counters
        if self.mixer.next_is_demo(self.rng):
            assert self.mixer.demo is not None
            arrays = self.mixer.demo.episode(self.rng)
            n.demo_transitions += len(arrays.rewards)
            n.demo_episodes += 1
        else:
            # Continuous backbones act uniformly at random until updates start (SB3's learning_starts).
            epsilon = self.epsilon() if c.discrete else float(self.buffer.size < c.min_buffer)
            actor = PolicyActor(lambda obs: self.backbone.act(obs, True, self.rng, epsilon), self.setup.grid)
            episode = self.explorer.run(actor, episode_seed(c.seed, EXPLORE, n.explore_episodes))
            arrays = to_arrays(episode, c.discrete, zero_rewards=c.sqil)
            n.env_steps += episode.length
            n.explore_episodes += 1
        self.buffer.add_episode(arrays)
        self._update(len(arrays.rewards))

    def _update(self, added: int) -> None:
        """Updates are scheduled per transition added, from either source, once min_buffer is reached."""
        c, n = self.config, self.counters
        if self.buffer.size < c.min_buffer:
            return
        n.pending_updates += added * c.updates_per_step
        self.buffer.beta = 0.4 + 0.6 * min(1.0, n.env_steps / c.steps)
        while n.pending_updates >= 1.0:
            batch = self.buffer.sample(c.batch, self.rng, self.device)
            loss, td_abs = self.backbone.update(batch)
            self.buffer.update_priorities(batch.indices, td_abs)
            n.losses.append(loss)
            n.pending_updates -= 1.0

    def evaluate(self) -> dict[str, float]:
        """Greedy episodes on fixed seeds; the same seeds at every evaluation."""
        actor = PolicyActor(lambda obs: self.backbone.act(obs, False, self.rng, 0.0), self.setup.grid)
        episodes = [
            self.evaluator.run(actor, episode_seed(self.config.seed, EVALUATE, k))
            for k in range(self.config.eval_episodes)
        ]
        returns = np.array([ep.episode_return for ep in episodes])
        return {
            "eval_return": float(returns.mean()),
            "eval_return_std": float(returns.std()),
            "eval_crash_rate": float(np.mean([ep.crashed for ep in episodes])),
            "eval_length": float(np.mean([ep.length for ep in episodes])),
        }

    def _row(self) -> dict[str, Any]:
        n, elapsed = self.counters, time.perf_counter() - self._started
        row: dict[str, Any] = {
            "env_steps": n.env_steps,
            "demo_transitions": n.demo_transitions,
            "updates": self.backbone.updates,
            "explore_episodes": n.explore_episodes,
            "demo_episodes": n.demo_episodes,
            "demo_fraction": round(self.buffer.demo_fraction, 6),
            "epsilon": round(self.epsilon(), 6) if self.config.discrete else "",
            "loss": round(float(np.mean(n.losses)), 6) if n.losses else "",
        }
        row.update({k: round(v, 6) for k, v in self.evaluate().items()})
        row["wall_s"] = round(elapsed, 2)
        n.losses = []
        return row

    def run(self, on_episode: Callable[[Trainer], None] | None = None) -> list[dict[str, Any]]:
        """Train to ``config.steps`` env steps, evaluating and checkpointing along the way.

        Ctrl-C finishes the current episode, saves a checkpoint and returns.
        """
        self.config.out.mkdir(parents=True, exist_ok=True)
        (self.config.out / "config.json").write_text(json.dumps(self.config.to_json(), indent=2))
        previous = signal.signal(signal.SIGINT, self._request_stop)
        try:
            while self.counters.env_steps < self.config.steps and not self.stop_requested:
                self._add_episode()
                if (
                    self.counters.env_steps >= self.counters.next_eval
                    or self.counters.env_steps >= self.config.steps
                ):
                    self.log.append(self._row())
                    self.counters.next_eval += self.config.eval_every * (
                        1 + (self.counters.env_steps - self.counters.next_eval) // self.config.eval_every
                    )
                    plot_learning_curve(self.log.rows, self.config.out / "learning_curve.png")
                    self.save()
                if on_episode is not None:
                    on_episode(self)
            if self.stop_requested:
                self.save()
        finally:
            signal.signal(signal.SIGINT, previous)
        return self.log.rows

    def _request_stop(self, signum: int, frame: Any) -> None:
        if self.stop_requested:
            raise KeyboardInterrupt
        self.stop_requested = True

    def save(self) -> None:
        """Write ``checkpoint.pt`` atomically: networks, optimiser, buffer, RNGs, counters, policy."""
        example = torch.zeros(1, self.setup.obs_dim)
        kind = "discrete" if self.config.discrete else "continuous"
        state = {
            "config": json.dumps(self.config.to_json()),
            "backbone": self.backbone.state_dict(),
            "buffer": self.buffer.state_dict(),
            "numpy_rng": json.dumps(self.rng.bit_generator.state),
            "torch_rng": torch.get_rng_state(),
            "cuda_rng": torch.cuda.get_rng_state_all() if self.device.type == "cuda" else [],
            "counters": json.dumps(self.counters.__dict__),
            "policy": export_policy(self.backbone.policy_module().cpu(), kind, example, self.setup.grid),
        }
        self.backbone.policy_module().to(self.device)
        save_checkpoint(self.config.out / "checkpoint.pt", state)

    def restore(self, state: dict[str, Any]) -> None:
        """Continue from a checkpoint written by :meth:`save`."""
        self.backbone.load_state_dict(state["backbone"])
        self.buffer.load_state_dict(state["buffer"])
        self.rng.bit_generator.state = json.loads(state["numpy_rng"])
        torch.set_rng_state(state["torch_rng"])
        if self.device.type == "cuda" and state.get("cuda_rng"):
            torch.cuda.set_rng_state_all(state["cuda_rng"])
        self.counters = Counters(**json.loads(state["counters"]))
        self.log.truncate_after(self.counters.env_steps)


def _device(name: str) -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise ValueError("--device cuda was asked for, but torch sees no GPU; use --device auto")
    return torch.device(name)


def train(config: TrainConfig, on_episode: Callable[[Trainer], None] | None = None) -> Trainer:
    """Run a fresh training run (refusing a run directory that already has a checkpoint)."""
    if (config.out / "checkpoint.pt").exists():
        raise FileExistsError(
            f"{config.out} already holds a run; pass --resume {config.out} or another --out"
        )
    trainer = Trainer(config)
    trainer.run(on_episode)
    return trainer


def resume(
    run: Path, steps: int | None = None, on_episode: Callable[[Trainer], None] | None = None
) -> Trainer:
    """Continue ``run`` to ``steps`` env steps (default: its configured total)."""
    state = load_checkpoint(run / "checkpoint.pt")
    data = json.loads(state["config"])
    data["out"] = str(run)
    if steps is not None:
        data["steps"] = steps
    trainer = Trainer(TrainConfig.from_json(data))
    trainer.restore(state)
    trainer.run(on_episode)
    return trainer
