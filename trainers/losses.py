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


def sac_critic_loss(
    q1: torch.Tensor,
    q2: torch.Tensor,
    rewards: torch.Tensor,
    discounts: torch.Tensor,
    next_q1_target: torch.Tensor,
    next_q2_target: torch.Tensor,
    next_log_prob: torch.Tensor,
    alpha: torch.Tensor,
    weights: torch.Tensor,
) -> LossOut:
    """SAC's twin soft Q targets (Haarnoja et al. 2018b, eq. 5 with clipped double Q).

    ``y = r + discount * (min(Q1', Q2')(s', a') - alpha * log pi(a'|s'))`` with ``a' ~ pi(.|s')``;
    the loss is the IS-weighted squared error of both critics.
    """
    with torch.no_grad():
        soft_value = torch.min(next_q1_target, next_q2_target) - alpha * next_log_prob
        target = rewards + discounts * soft_value
    loss = (weights * ((q1 - target) ** 2 + (q2 - target) ** 2)).mean() * 0.5
    return LossOut(loss, ((q1 - target).abs() + (q2 - target).abs()).detach() / 2)


def sac_actor_loss(
    q1_pi: torch.Tensor, q2_pi: torch.Tensor, log_prob: torch.Tensor, alpha: torch.Tensor
) -> torch.Tensor:
    """``E[alpha * log pi(a|s) - min(Q1, Q2)(s, a)]`` with ``a ~ pi(.|s)`` reparameterised."""
    return (alpha * log_prob - torch.min(q1_pi, q2_pi)).mean()


def sac_alpha_loss(log_alpha: torch.Tensor, log_prob: torch.Tensor, target_entropy: float) -> torch.Tensor:
    """Automatic entropy tuning: ``-log_alpha * (log pi + target_entropy)`` (Haarnoja 2018b, eq. 18)."""
    return -(log_alpha * (log_prob.detach() + target_entropy)).mean()


def ddpg_critic_loss(
    q: torch.Tensor,
    rewards: torch.Tensor,
    discounts: torch.Tensor,
    next_q_target: torch.Tensor,
    weights: torch.Tensor,
) -> LossOut:
    """DDPG's critic (Lillicrap et al. 2016): ``y = r + discount * Q'(s', mu'(s'))``, squared error."""
    with torch.no_grad():
        target = rewards + discounts * next_q_target
    return LossOut((weights * (q - target) ** 2).mean(), (q - target).abs().detach())


def ddpg_actor_loss(q_pi: torch.Tensor) -> torch.Tensor:
    """DDPG's deterministic policy gradient: maximise ``Q(s, mu(s))``."""
    return -q_pi.mean()
