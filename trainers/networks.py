"""Networks: MLP torsos, the (dueling) Q head, the IQN quantile network, and actor/critics."""

from __future__ import annotations

import math

import torch
from torch import nn


def mlp(sizes: list[int], last_activation: bool = False) -> nn.Sequential:
    """Linear layers with ReLU between them."""
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        layers.append(nn.Linear(a, b))
        if i < len(sizes) - 2 or last_activation:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


class QNetwork(nn.Module):
    """Q(s, .) for every discrete action, with an optional dueling head (Wang et al. 2016)."""

    def __init__(self, obs_dim: int, n_actions: int, hidden: list[int], dueling: bool) -> None:
        """Build the torso and head."""
        super().__init__()
        self.dueling = dueling
        self.torso = mlp([obs_dim, *hidden], last_activation=True)
        self.advantage = nn.Linear(hidden[-1], n_actions)
        self.value = nn.Linear(hidden[-1], 1) if dueling else None

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """(B, D) -> (B, A) action values."""
        features = self.torso(obs)
        advantage = self.advantage(features)
        if self.value is None:
            return advantage
        return self.value(features) + advantage - advantage.mean(1, keepdim=True)


class IqnNetwork(nn.Module):
    """Z(s, a; tau): the implicit quantile network (Dabney et al. 2018, eq. 5)."""

    def __init__(self, obs_dim: int, n_actions: int, hidden: list[int], embedding: int = 64) -> None:
        """psi(s) is an MLP, phi(tau) a cosine embedding, and f the head on psi * phi."""
        super().__init__()
        self.psi = mlp([obs_dim, *hidden[:-1]], last_activation=True) if len(hidden) > 1 else nn.Identity()
        width = hidden[-2] if len(hidden) > 1 else obs_dim
        self.phi = nn.Sequential(nn.Linear(embedding, width), nn.ReLU())
        self.head = nn.Sequential(nn.Linear(width, hidden[-1]), nn.ReLU(), nn.Linear(hidden[-1], n_actions))
        self.frequencies: torch.Tensor
        self.register_buffer("frequencies", torch.arange(embedding, dtype=torch.float32) * math.pi)

    def forward(self, obs: torch.Tensor, taus: torch.Tensor) -> torch.Tensor:
        """(B, D), (B, N) -> (B, N, A) quantile values."""
        state = self.psi(obs)  # (B, W)
        cosines = torch.cos(taus[:, :, None] * self.frequencies)  # (B, N, E)
        return self.head(state[:, None, :] * self.phi(cosines))


class IqnGreedy(nn.Module):
    """Q(s, .) as the mean of Z over fixed, evenly spaced taus: deterministic, traceable."""

    def __init__(self, network: IqnNetwork, quantiles: int = 32) -> None:
        """Wrap a quantile network."""
        super().__init__()
        self.network = network
        self.taus: torch.Tensor
        self.register_buffer("taus", (torch.arange(quantiles, dtype=torch.float32) + 0.5) / quantiles)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """(B, D) -> (B, A) mean quantile values."""
        taus = self.taus[None, :].expand(obs.shape[0], -1)
        return self.network(obs, taus).mean(1)


class Critic(nn.Module):
    """Q(s, a) for continuous actions."""

    def __init__(self, obs_dim: int, action_dim: int, hidden: list[int]) -> None:
        """An MLP on the concatenated state and action."""
        super().__init__()
        self.net = mlp([obs_dim + action_dim, *hidden, 1])

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """(B, D), (B, A) -> (B,)."""
        return self.net(torch.cat([obs, action], 1)).squeeze(1)


class SquashedGaussianActor(nn.Module):
    """SAC's policy: a tanh-squashed Gaussian scaled to the action bounds."""

    def __init__(
        self, obs_dim: int, action_dim: int, hidden: list[int], low: torch.Tensor, high: torch.Tensor
    ) -> None:
        """Torso, mean and log-std heads; the bounds are buffers so they travel with the module."""
        super().__init__()
        self.torso = mlp([obs_dim, *hidden], last_activation=True)
        self.mean = nn.Linear(hidden[-1], action_dim)
        self.log_std = nn.Linear(hidden[-1], action_dim)
        self.scale: torch.Tensor
        self.offset: torch.Tensor
        self.register_buffer("scale", (high - low) / 2)
        self.register_buffer("offset", (high + low) / 2)

    def sample(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """A reparameterised action and its log-probability (with the tanh correction)."""
        features = self.torso(obs)
        mean, log_std = self.mean(features), self.log_std(features).clamp(-20.0, 2.0)
        normal = torch.distributions.Normal(mean, log_std.exp())
        raw = normal.rsample()
        squashed = torch.tanh(raw)
        log_prob = normal.log_prob(raw) - torch.log(self.scale * (1 - squashed.pow(2)) + 1e-6)
        return squashed * self.scale + self.offset, log_prob.sum(1)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """The deterministic action ``tanh(mean)``, used for evaluation and export."""
        return torch.tanh(self.mean(self.torso(obs))) * self.scale + self.offset


class DeterministicActor(nn.Module):
    """DDPG's policy mu(s), tanh-scaled to the action bounds."""

    def __init__(
        self, obs_dim: int, action_dim: int, hidden: list[int], low: torch.Tensor, high: torch.Tensor
    ) -> None:
        """An MLP with a tanh output."""
        super().__init__()
        self.net = mlp([obs_dim, *hidden, action_dim])
        self.scale: torch.Tensor
        self.offset: torch.Tensor
        self.register_buffer("scale", (high - low) / 2)
        self.register_buffer("offset", (high + low) / 2)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """(B, D) -> (B, A) actions within the bounds."""
        return torch.tanh(self.net(obs)) * self.scale + self.offset
