"""The RL losses, one short pure function per backbone, written to be read against the papers.

Every function takes a batch of n-step transitions where ``discounts`` already folds in
termination: ``discount = gamma ** m`` for an m-step return that did not terminate (a truncated
episode still bootstraps) and 0 when it did. GRI needs nothing else: demo transitions arrive with
their rewards replaced by ``r_demo`` and are treated exactly like exploration ones.
"""

from __future__ import annotations

from typing import NamedTuple

import torch
import torch.nn.functional as F


class LossOut(NamedTuple):
    """A scalar loss and the per-sample absolute TD error (new priorities for PER)."""

    loss: torch.Tensor
    td_abs: torch.Tensor


def dqn_loss(
    q: torch.Tensor,
    actions: torch.Tensor,
    rewards: torch.Tensor,
    discounts: torch.Tensor,
    next_q_target: torch.Tensor,
    next_q_online: torch.Tensor | None,
    weights: torch.Tensor,
) -> LossOut:
    """(Double) DQN with n-step targets and importance weights (Mnih 2015; van Hasselt 2016).

    ``y = r + discount * Q_target(s', argmax_a Q_online(s', a))`` with double Q-learning, or
    ``max_a Q_target(s', a)`` when ``next_q_online`` is None; the loss is the IS-weighted Huber of
    ``Q(s, a) - y``.

    Args:
        q: (B, A) online values at s.
        actions: (B,) int64 actions taken.
        rewards: (B,) n-step rewards.
        discounts: (B,) gamma**m, or 0 after termination.
        next_q_target: (B, A) target-network values at s'.
        next_q_online: (B, A) online values at s' for double DQN, or None.
        weights: (B,) importance-sampling weights (ones without PER).
    """
    chosen = q.gather(1, actions[:, None]).squeeze(1)
    with torch.no_grad():
        if next_q_online is None:
            next_value = next_q_target.max(1).values
        else:
            next_value = next_q_target.gather(1, next_q_online.argmax(1, keepdim=True)).squeeze(1)
        target = rewards + discounts * next_value
    td = target - chosen
    loss = (weights * F.smooth_l1_loss(chosen, target, reduction="none")).mean()
    return LossOut(loss, td.abs().detach())


def iqn_loss(
    quantiles: torch.Tensor,
    taus: torch.Tensor,
    target_quantiles: torch.Tensor,
    rewards: torch.Tensor,
    discounts: torch.Tensor,
    weights: torch.Tensor,
    kappa: float = 1.0,
) -> LossOut:
    """The IQN quantile-Huber loss (Dabney et al. 2018, eq. 3-4).

    ``delta_ij = r + discount * Z'(s', a*; tau'_j) - Z(s, a; tau_i)``;
    ``rho_kappa(delta) = |tau - 1{delta < 0}| * Huber_kappa(delta) / kappa``; the loss sums over
    i, averages over j and over the batch (IS-weighted).

    Args:
        quantiles: (B, N) Z(s, a; tau_i) for the taken actions.
        taus: (B, N) the sampled tau_i.
        target_quantiles: (B, N') Z'(s', a*; tau'_j) from the target network.
        rewards: (B,) n-step rewards.
        discounts: (B,) gamma**m, or 0 after termination.
        weights: (B,) importance-sampling weights.
        kappa: The Huber threshold.
    """
    with torch.no_grad():
        target = rewards[:, None] + discounts[:, None] * target_quantiles  # (B, N')
    delta = target[:, None, :] - quantiles[:, :, None]  # (B, N, N')
    huber = torch.where(delta.abs() <= kappa, 0.5 * delta**2, kappa * (delta.abs() - 0.5 * kappa))
    rho = (taus[:, :, None] - (delta.detach() < 0).float()).abs() * huber / kappa
    per_sample = rho.mean(2).sum(1)
    td_abs = delta.detach().abs().mean((1, 2))
    return LossOut((weights * per_sample).mean(), td_abs)
