"""One replay buffer of n-step transitions, uniform or prioritized, fed whole episodes.

Episodes arrive whole (GRI adds an episode at a time, Algorithm 1), so n-step returns are computed
exactly on insertion: ``R = sum_k gamma^k r_{t+k}`` over at most n steps, ``s' = s_{t+m}`` (the
final observation when the episode ends inside the window), and ``discount = gamma^m``, or 0 when
the episode terminated inside the window. A truncated episode keeps ``gamma^m`` and bootstraps from
its final observation. The source of each transition is kept for statistics only; sampling never
looks at it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import torch


class Batch(NamedTuple):
    """A sampled batch, as torch tensors."""

    obs: torch.Tensor
    actions: torch.Tensor
    rewards: torch.Tensor
    next_obs: torch.Tensor
    discounts: torch.Tensor
    weights: torch.Tensor
    indices: np.ndarray


@dataclass
class EpisodeArrays:
    """What the buffer needs of one episode."""

    obs: np.ndarray  # (T, D) float32
    final_obs: np.ndarray  # (D,) float32
    actions: np.ndarray  # (T,) int64 or (T, A) float32
    rewards: np.ndarray  # (T,) float32, r_demo already applied for demos
    terminated: bool  # whether the last step terminated
    is_demo: bool


def n_step_targets(
    rewards: np.ndarray, terminated: bool, gamma: float, n: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """n-step returns, next-state offsets and discounts for one episode.

    Returns:
        (returns, next_index, discounts): ``next_index[t] = t + m`` where ``m = min(n, T - t)``;
        an index of T means the final observation.
    """
    length = len(rewards)
    returns = np.zeros(length, np.float64)
    steps = np.minimum(n, length - np.arange(length))
    for k in range(n):
        valid = k < steps
        idx = np.arange(length)[valid] + k
        returns[valid] += gamma**k * rewards[idx]
    next_index = np.arange(length) + steps
    discounts = gamma ** steps.astype(np.float64)
    if terminated:
        discounts[next_index == length] = 0.0
    return returns.astype(np.float32), next_index, discounts.astype(np.float32)


class SumTree:
    """Priorities in a flat binary tree; sampling descends all batch members at once."""

    def __init__(self, capacity: int) -> None:
        """An all-zero tree over ``capacity`` leaves (rounded up to a power of two)."""
        self.leaves = 1 << max(0, (capacity - 1).bit_length())
        self.tree = np.zeros(2 * self.leaves, np.float64)

    def update(self, indices: np.ndarray, priorities: np.ndarray) -> None:
        """Set leaf priorities and refresh their ancestors."""
        nodes: np.ndarray = np.asarray(indices) + self.leaves
        self.tree[nodes] = priorities
        nodes = np.unique(nodes // 2)
        while nodes[0] >= 1:
            self.tree[nodes] = self.tree[2 * nodes] + self.tree[2 * nodes + 1]
            if nodes[0] == 1:
                break
            nodes = np.unique(nodes // 2)

    @property
    def total(self) -> float:
        """Sum of all priorities."""
        return float(self.tree[1])

    def find(self, values: np.ndarray) -> np.ndarray:
        """Leaf indices whose prefix-sum intervals contain ``values``."""
        nodes: np.ndarray = np.ones(len(values), np.int64)
        values = values.copy()
        while nodes[0] < self.leaves:
            left = 2 * nodes
            go_right = values > self.tree[left]
            values = np.where(go_right, values - self.tree[left], values)
            nodes = np.where(go_right, left + 1, left)
        return nodes - self.leaves

    def get(self, indices: np.ndarray) -> np.ndarray:
        """Leaf priorities."""
        return self.tree[np.asarray(indices) + self.leaves]


class ReplayBuffer:
    """A ring buffer of n-step transitions with optional proportional prioritization (PER)."""

    def __init__(
        self,
        capacity: int,
        obs_dim: int,
        action_shape: tuple[int, ...],
        action_dtype: type,
        gamma: float,
        n_step: int = 1,
        prioritized: bool = False,
        alpha: float = 0.6,
        beta: float = 0.4,
    ) -> None:
        """Allocate the buffer.

        Args:
            capacity: Transitions kept; the oldest are overwritten.
            obs_dim: Observation size.
            action_shape: () for discrete indices, (A,) for continuous actions.
            action_dtype: np.int64 or np.float32.
            gamma: Discount.
            n_step: Steps per return.
            prioritized: Proportional PER (Schaul et al. 2016).
            alpha: Priority exponent.
            beta: Importance-sampling exponent (set by the trainer as it anneals).
        """
        self.capacity, self.gamma, self.n_step = capacity, gamma, n_step
        self.obs = np.zeros((capacity, obs_dim), np.float32)
        self.next_obs = np.zeros((capacity, obs_dim), np.float32)
        self.actions: np.ndarray = np.zeros((capacity, *action_shape), action_dtype)
        self.rewards = np.zeros(capacity, np.float32)
        self.discounts = np.zeros(capacity, np.float32)
        self.is_demo = np.zeros(capacity, bool)
        self.size = 0
        self.cursor = 0
        self.added = 0
        self.demo_added = 0
        self.prioritized, self.alpha, self.beta = prioritized, alpha, beta
        self.tree = SumTree(capacity) if prioritized else None
        self.max_priority = 1.0

    def add_episode(self, episode: EpisodeArrays) -> np.ndarray:
        """Insert every transition of an episode; returns their buffer indices."""
        if len(episode.rewards) == 0:
            return np.zeros(0, np.int64)
        returns, next_index, discounts = n_step_targets(
            episode.rewards, episode.terminated, self.gamma, self.n_step
        )
        states = np.concatenate([episode.obs, episode.final_obs[None]], axis=0)
        length = len(returns)
        slots = (self.cursor + np.arange(length)) % self.capacity
        self.obs[slots] = episode.obs
        self.next_obs[slots] = states[next_index]
        self.actions[slots] = episode.actions
        self.rewards[slots] = returns
        self.discounts[slots] = discounts
        self.is_demo[slots] = episode.is_demo
        if self.tree is not None:
            self.tree.update(slots, np.full(length, self.max_priority**self.alpha))
        self.cursor = int((self.cursor + length) % self.capacity)
        self.size = min(self.capacity, self.size + length)
        self.added += length
        self.demo_added += length if episode.is_demo else 0
        return slots

    def sample(self, batch_size: int, rng: np.random.Generator, device: torch.device) -> Batch:
        """A batch, uniform or by priority with normalised IS weights."""
        if self.tree is None:
            indices = rng.integers(0, self.size, batch_size)
            weights = np.ones(batch_size, np.float32)
        else:
            total = self.tree.total
            bounds = np.linspace(0.0, total, batch_size + 1)
            values = rng.uniform(bounds[:-1], bounds[1:])
            indices = np.minimum(self.tree.find(values), self.size - 1)
            probs = self.tree.get(indices) / total
            raw = (self.size * probs) ** (-self.beta)
            weights = (raw / raw.max()).astype(np.float32)

        def tensor(x: np.ndarray) -> torch.Tensor:
            return torch.as_tensor(x, device=device)

        return Batch(
            tensor(self.obs[indices]),
            tensor(self.actions[indices]),
            tensor(self.rewards[indices]),
            tensor(self.next_obs[indices]),
            tensor(self.discounts[indices]),
            tensor(weights),
            indices,
        )

    def update_priorities(self, indices: np.ndarray, td_abs: np.ndarray) -> None:
        """New priorities ``(|td| + eps) ** alpha`` for a sampled batch."""
        if self.tree is None:
            return
        priorities = np.abs(td_abs) + 1e-6
        self.max_priority = max(self.max_priority, float(priorities.max()))
        self.tree.update(indices, priorities**self.alpha)

    @property
    def demo_fraction(self) -> float:
        """Share of all transitions ever added that came from the demonstration agent."""
        return self.demo_added / self.added if self.added else 0.0

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to resume, as tensors and numbers (``weights_only``-safe)."""
        used = slice(0, self.size)
        state: dict[str, Any] = {
            name: torch.from_numpy(np.ascontiguousarray(getattr(self, name)[used]))
            for name in ("obs", "next_obs", "actions", "rewards", "discounts", "is_demo")
        }
        state.update(
            size=self.size,
            cursor=self.cursor,
            added=self.added,
            demo_added=self.demo_added,
            max_priority=self.max_priority,
            beta=self.beta,
        )
        if self.tree is not None:
            state["priorities"] = torch.from_numpy(self.tree.get(np.arange(self.size)))
        return state

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""
        self.size, self.cursor = int(state["size"]), int(state["cursor"])
        self.added, self.demo_added = int(state["added"]), int(state["demo_added"])
        self.max_priority, self.beta = float(state["max_priority"]), float(state["beta"])
        for name in ("obs", "next_obs", "actions", "rewards", "discounts", "is_demo"):
            getattr(self, name)[: self.size] = state[name].numpy()
        if self.tree is not None and "priorities" in state:
            self.tree.update(np.arange(self.size), state["priorities"].numpy())
