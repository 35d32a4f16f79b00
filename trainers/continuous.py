"""The continuous backbones: SAC (twin critics, automatic entropy) and DDPG (Gaussian noise)."""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import nn

from trainers.config import TrainConfig
from trainers.losses import ddpg_actor_loss, ddpg_critic_loss, sac_actor_loss, sac_alpha_loss, sac_critic_loss
from trainers.networks import Critic, DeterministicActor, SquashedGaussianActor
from trainers.replay import Batch
from trainers.setup import RunSetup


@dataclass
class ContinuousSettings:
    """Network and optimiser settings of SAC and DDPG."""

    hidden: tuple[int, ...] = (256, 256)
    lr: float = 3e-4
    tau: float = 0.005
    noise: float = 0.1  # DDPG: Gaussian exploration noise, as a fraction of the action range's half-width
    alpha_lr: float = 3e-4


class ContinuousBackbone:
    """SAC or DDPG; both keep target critics updated by Polyak averaging."""

    discrete = False

    def __init__(
        self,
        algo: str,
        obs_dim: int,
        low: np.ndarray,
        high: np.ndarray,
        settings: ContinuousSettings,
        device: torch.device,
    ) -> None:
        """Build actor, critic(s), their targets and optimisers."""
        self.algo, self.settings, self.device = algo, settings, device
        self.low, self.high = low.astype(np.float32), high.astype(np.float32)
        hidden, action_dim = list(settings.hidden), len(low)
        bounds = torch.as_tensor(self.low), torch.as_tensor(self.high)
        self.critics = nn.ModuleList(
            [Critic(obs_dim, action_dim, hidden) for _ in range(2 if algo == "sac" else 1)]
        ).to(device)
        self.critic_targets = copy.deepcopy(self.critics).requires_grad_(False)
        self.actor: nn.Module = (
            SquashedGaussianActor(obs_dim, action_dim, hidden, *bounds)
            if algo == "sac"
            else DeterministicActor(obs_dim, action_dim, hidden, *bounds)
        ).to(device)
        self.actor_target = copy.deepcopy(self.actor).requires_grad_(False)
        self.critic_optimizer = torch.optim.Adam(self.critics.parameters(), lr=settings.lr)
        self.actor_optimizer = torch.optim.Adam(self.actor.parameters(), lr=settings.lr)
        self.log_alpha = torch.zeros(1, device=device, requires_grad=True)
        self.alpha_optimizer = torch.optim.Adam([self.log_alpha], lr=settings.alpha_lr)
        self.target_entropy = -float(action_dim)
        self.updates = 0

    def policy_module(self) -> nn.Module:
        """The deterministic actor, exported into checkpoints."""
        return self.actor

    def act(self, obs: np.ndarray, explore: bool, rng: np.random.Generator, epsilon: float) -> np.ndarray:
        """Explore: uniform with probability epsilon (warm-up), else SAC's sample or DDPG's mu + noise."""
        if explore and rng.random() < epsilon:
            return rng.uniform(self.low, self.high).astype(np.float32)
        with torch.no_grad():
            tensor = torch.as_tensor(obs, dtype=torch.float32, device=self.device)[None]
            if explore and self.algo == "sac":
                action = self.actor.sample(tensor)[0][0].cpu().numpy()  # type: ignore[operator]
            else:
                action = self.actor(tensor)[0].cpu().numpy()
        if explore and self.algo == "ddpg":
            scale = (self.high - self.low) / 2
            action = action + rng.normal(0.0, self.settings.noise, action.shape) * scale
        return np.clip(action, self.low, self.high).astype(np.float32)

    def update(self, batch: Batch) -> tuple[float, np.ndarray]:
        """One critic step and one actor step (plus SAC's temperature step); Polyak targets."""
        out = self._sac(batch) if self.algo == "sac" else self._ddpg(batch)
        self._polyak(self.critics, self.critic_targets)
        self._polyak(self.actor, self.actor_target)
        self.updates += 1
        return out

    def _sac(self, batch: Batch) -> tuple[float, np.ndarray]:
        alpha = self.log_alpha.exp().detach()
        with torch.no_grad():
            next_action, next_log_prob = self.actor.sample(batch.next_obs)  # type: ignore[operator]
            next_q1, next_q2 = (target(batch.next_obs, next_action) for target in self.critic_targets)
        q1, q2 = (critic(batch.obs, batch.actions) for critic in self.critics)
        critic = sac_critic_loss(
            q1, q2, batch.rewards, batch.discounts, next_q1, next_q2, next_log_prob, alpha, batch.weights
        )
        self._step(self.critic_optimizer, critic.loss)
        action, log_prob = self.actor.sample(batch.obs)  # type: ignore[operator]
        q1_pi, q2_pi = (c(batch.obs, action) for c in self.critics)
        self._step(self.actor_optimizer, sac_actor_loss(q1_pi, q2_pi, log_prob, alpha))
        self._step(self.alpha_optimizer, sac_alpha_loss(self.log_alpha, log_prob, self.target_entropy))
        return float(critic.loss.item()), critic.td_abs.cpu().numpy()

    def _ddpg(self, batch: Batch) -> tuple[float, np.ndarray]:
        with torch.no_grad():
            next_q = self.critic_targets[0](batch.next_obs, self.actor_target(batch.next_obs))
        critic = ddpg_critic_loss(
            self.critics[0](batch.obs, batch.actions), batch.rewards, batch.discounts, next_q, batch.weights
        )
        self._step(self.critic_optimizer, critic.loss)
        self._step(self.actor_optimizer, ddpg_actor_loss(self.critics[0](batch.obs, self.actor(batch.obs))))
        return float(critic.loss.item()), critic.td_abs.cpu().numpy()

    @staticmethod
    def _step(optimizer: torch.optim.Optimizer, loss: torch.Tensor) -> None:
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()

    @torch.no_grad()
    def _polyak(self, online: nn.Module, target: nn.Module) -> None:
        for p, t in zip(online.parameters(), target.parameters(), strict=True):
            t.mul_(1 - self.settings.tau).add_(p, alpha=self.settings.tau)

    def state_dict(self) -> dict[str, Any]:
        """Networks, optimisers, temperature and counters."""
        return {
            "critics": self.critics.state_dict(),
            "critic_targets": self.critic_targets.state_dict(),
            "actor": self.actor.state_dict(),
            "actor_target": self.actor_target.state_dict(),
            "critic_optimizer": self.critic_optimizer.state_dict(),
            "actor_optimizer": self.actor_optimizer.state_dict(),
            "alpha_optimizer": self.alpha_optimizer.state_dict(),
            "log_alpha": self.log_alpha.detach().cpu(),
            "updates": self.updates,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""
        for name in (
            "critics",
            "critic_targets",
            "actor",
            "actor_target",
            "critic_optimizer",
            "actor_optimizer",
            "alpha_optimizer",
        ):
            getattr(self, name).load_state_dict(state[name])
        with torch.no_grad():
            self.log_alpha.copy_(state["log_alpha"])
        self.updates = int(state["updates"])


def build_continuous(config: TrainConfig, setup: RunSetup, device: torch.device) -> ContinuousBackbone:
    """SAC or DDPG for ``config``."""
    settings = ContinuousSettings(
        hidden=config.hidden,
        lr=config.lr or 3e-4,
        tau=config.tau,
        noise=config.noise,
        alpha_lr=config.alpha_lr,
    )
    assert setup.action_low is not None and setup.action_high is not None
    return ContinuousBackbone(
        config.algo, setup.obs_dim, setup.action_low, setup.action_high, settings, device
    )
