"""The discrete backbones: DQN (double, dueling, n-step, PER) and IQN, on one shared interface."""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import nn

from trainers.losses import LossOut, dqn_loss, iqn_loss
from trainers.networks import IqnGreedy, IqnNetwork, QNetwork
from trainers.replay import Batch


@dataclass
class DiscreteSettings:
    """Network and optimiser settings shared by DQN and IQN."""

    hidden: tuple[int, ...] = (256, 256)
    lr: float = 5e-4
    double: bool = True
    dueling: bool = True
    target_update: int = 500
    grad_clip: float = 10.0
    quantiles: int = 8  # IQN: N = N' = 8 samples per update, as Dabney et al. found enough
    kappa: float = 1.0


class DiscreteBackbone:
    """A value-based learner over a discrete action set; the loss is its only difference."""

    discrete = True

    def __init__(
        self, algo: str, obs_dim: int, n_actions: int, settings: DiscreteSettings, device: torch.device
    ) -> None:
        """Build online and target networks and the optimiser."""
        self.algo, self.settings, self.device, self.n_actions = algo, settings, device, n_actions
        hidden = list(settings.hidden)
        self.online: nn.Module = (
            QNetwork(obs_dim, n_actions, hidden, settings.dueling)
            if algo == "dqn"
            else IqnNetwork(obs_dim, n_actions, hidden)
        ).to(device)
        self.target = copy.deepcopy(self.online).requires_grad_(False)
        # built once and moved with the network: its fixed taus must live on the same device
        self._greedy = self.online if algo == "dqn" else IqnGreedy(self.online).to(device)  # type: ignore[arg-type]
        self.optimizer = torch.optim.Adam(self.online.parameters(), lr=settings.lr)
        self.updates = 0

    def policy_module(self) -> nn.Module:
        """The module exported into checkpoints: observations to action values."""
        return self._greedy

    def act(self, obs: np.ndarray, explore: bool, rng: np.random.Generator, epsilon: float) -> int:
        """Epsilon-greedy while exploring, greedy otherwise."""
        if explore and rng.random() < epsilon:
            return int(rng.integers(self.n_actions))
        return self.greedy(obs)

    @torch.no_grad()
    def greedy(self, obs: np.ndarray) -> int:
        """The greedy action for one observation."""
        values = self.policy_module()(torch.as_tensor(obs, dtype=torch.float32, device=self.device)[None])
        return int(values.argmax(1).item())

    def _loss(self, batch: Batch) -> LossOut:
        actions = batch.actions.long()
        if self.algo == "dqn":
            q = self.online(batch.obs)
            with torch.no_grad():
                next_target = self.target(batch.next_obs)
                next_online = self.online(batch.next_obs) if self.settings.double else None
            return dqn_loss(
                q, actions, batch.rewards, batch.discounts, next_target, next_online, batch.weights
            )
        size, n = batch.obs.shape[0], self.settings.quantiles
        taus = torch.rand(size, n, device=self.device)
        quantiles = self.online(batch.obs, taus)  # (B, N, A)
        chosen = quantiles.gather(2, actions[:, None, None].expand(-1, n, 1)).squeeze(2)
        with torch.no_grad():
            next_taus = torch.rand(size, n, device=self.device)
            selector = self.online if self.settings.double else self.target
            # a* = argmax of the mean over N quantiles (K = N here; acting uses 32 fixed taus)
            best = IqnGreedy(selector, n).to(self.device)(batch.next_obs).argmax(1)  # type: ignore[arg-type]
            next_quantiles = self.target(batch.next_obs, next_taus)
            target = next_quantiles.gather(2, best[:, None, None].expand(-1, n, 1)).squeeze(2)
        return iqn_loss(
            chosen, taus, target, batch.rewards, batch.discounts, batch.weights, self.settings.kappa
        )

    def update(self, batch: Batch) -> tuple[float, np.ndarray]:
        """One gradient step; returns the loss and |TD| for new priorities."""
        out = self._loss(batch)
        self.optimizer.zero_grad(set_to_none=True)
        out.loss.backward()
        nn.utils.clip_grad_norm_(self.online.parameters(), self.settings.grad_clip)
        self.optimizer.step()
        self.updates += 1
        if self.updates % self.settings.target_update == 0:
            self.target.load_state_dict(self.online.state_dict())
        return float(out.loss.item()), out.td_abs.cpu().numpy()

    def state_dict(self) -> dict[str, Any]:
        """Networks, optimiser and counters."""
        return {
            "online": self.online.state_dict(),
            "target": self.target.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "updates": self.updates,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""
        self.online.load_state_dict(state["online"])
        self.target.load_state_dict(state["target"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.updates = int(state["updates"])
