"""The training config: one dataclass, validated on construction, saved as ``config.json``."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

DISCRETE_ALGOS = ("dqn", "iqn")
CONTINUOUS_ALGOS = ("sac", "ddpg")
ALGOS = DISCRETE_ALGOS + CONTINUOUS_ALGOS


@dataclass
class TrainConfig:
    """Everything a run needs; defaults follow the paper where it says, common practice elsewhere.

    Attributes:
        env_id: The env to explore in; it must be the dataset's env.
        algo: ``dqn`` or ``iqn`` (discrete, over the dataset's grid); ``sac`` or ``ddpg``.
        out: The run directory.
        dataset: Demonstrations; None trains vanilla RL (``p_demo`` must then be 0).
        p_demo: Probability that the next episode added comes from the demo agent (0.25: GRIAD).
        r_demo: The demo reward; None means the env's maximum reward (1 on highway-env), or on
            other envs the highest per-step reward in the dataset (the paper's MuJoCo choice).
        steps: Env steps of exploration (demo transitions do not count).
        seed: Seeds torch, numpy, exploration and evaluation.
        sqil: The SQIL baseline: r_demo = 1 and exploration rewards set to 0.
        updates_per_step: Gradient updates per transition added, from either source.
        min_buffer: Updates start once the buffer holds this many transitions.
        batch_size: 64 for DQN/IQN, 256 for SAC/DDPG by default.
        n_step: 3 for DQN/IQN (as in Rainbow), 1 for SAC/DDPG by default.
        buffer_size, gamma, lr, hidden: The usual.
        prioritized: Proportional prioritized replay (DQN family).
        double, dueling: DQN switches.
        target_update: Hard target update period, in updates (DQN family).
        eps_start, eps_end, eps_fraction: Linear epsilon-greedy schedule over that share of steps.
        eval_every: Evaluate every this many env steps.
        eval_episodes: Greedy episodes per evaluation, on fixed seeds apart from training's.
        max_episode_steps: Truncate exploration and evaluation episodes.
        actions: Grid spec when there is no dataset (default 27x4 on highway-env).
        device: ``auto`` (GPU if there is one), ``cpu`` or ``cuda``.
        tau, noise, alpha_lr: SAC/DDPG settings (Polyak factor, DDPG exploration noise std).
    """

    env_id: str
    algo: str
    out: Path
    dataset: Path | None = None
    p_demo: float = 0.25
    r_demo: float | None = None
    steps: int = 50_000
    seed: int = 0
    sqil: bool = False
    updates_per_step: float = 1.0
    min_buffer: int = 1_000
    batch_size: int | None = None
    buffer_size: int = 100_000
    gamma: float | None = None
    n_step: int | None = None
    lr: float | None = None
    hidden: tuple[int, ...] = (256, 256)
    prioritized: bool = True
    double: bool = True
    dueling: bool = True
    target_update: int = 500
    eps_start: float = 1.0
    eps_end: float = 0.05
    eps_fraction: float = 0.3
    eval_every: int = 5_000
    eval_episodes: int = 5
    max_episode_steps: int | None = None
    actions: str | None = None
    device: str = "auto"
    tau: float = 0.005
    noise: float = 0.1
    alpha_lr: float = 3e-4

    def __post_init__(self) -> None:
        """Validate, with messages a user can act on."""
        self.out = Path(self.out)
        self.dataset = Path(self.dataset) if self.dataset is not None else None
        self.hidden = tuple(int(h) for h in self.hidden)
        if self.algo not in ALGOS:
            raise ValueError(f"--algo must be one of {', '.join(ALGOS)}, got '{self.algo}'")
        self.batch_size = self.batch_size or (64 if self.discrete else 256)
        self.n_step = self.n_step or (3 if self.discrete else 1)
        if not 0.0 <= self.p_demo <= 1.0:
            raise ValueError(f"--p-demo is a probability in [0, 1], got {self.p_demo}")
        if self.p_demo == 1.0:
            raise ValueError("--p-demo 1 would never explore, so env steps never advance; use < 1")
        if self.p_demo > 0 and self.dataset is None:
            raise ValueError("--p-demo > 0 needs --dataset; pass --p-demo 0 for vanilla RL")
        if self.sqil and self.dataset is None:
            raise ValueError("--sqil needs --dataset")
        positive = {
            "steps": self.steps,
            "batch_size": self.batch,
            "buffer_size": self.buffer_size,
            "n_step": self.n,
            "eval_every": self.eval_every,
            "target_update": self.target_update,
        }
        for name, value in positive.items():
            if value < 1:
                raise ValueError(f"--{name.replace('_', '-')} must be at least 1, got {value}")
        if self.updates_per_step < 0:
            raise ValueError(f"--updates-per-step must be >= 0, got {self.updates_per_step}")
        if self.gamma is not None and not 0.0 < self.gamma <= 1.0:
            raise ValueError(f"--gamma must be in (0, 1], got {self.gamma}")
        if self.device not in ("auto", "cpu", "cuda"):
            raise ValueError(f"--device must be auto, cpu or cuda, got '{self.device}'")

    @property
    def batch(self) -> int:
        """The batch size in force."""
        return self.batch_size or (64 if self.discrete else 256)

    @property
    def n(self) -> int:
        """The n of n-step returns in force."""
        return self.n_step or (3 if self.discrete else 1)

    @property
    def discrete(self) -> bool:
        """Whether the backbone acts over a discrete set."""
        return self.algo in DISCRETE_ALGOS

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        data = dataclasses.asdict(self)
        data["out"] = str(self.out)
        data["dataset"] = str(self.dataset) if self.dataset is not None else None
        data["hidden"] = list(self.hidden)
        return data

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> TrainConfig:
        """Inverse of :meth:`to_json`, ignoring unknown keys."""
        names = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in names})
