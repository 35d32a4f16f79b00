"""SAC and DDPG losses against hand-computed batches."""

from __future__ import annotations

import pytest
import torch

from trainers.losses import ddpg_actor_loss, ddpg_critic_loss, sac_actor_loss, sac_alpha_loss, sac_critic_loss


def test_sac_critic_uses_the_min_of_twin_targets_and_the_entropy_bonus() -> None:
    q1, q2 = torch.tensor([1.0, 0.0]), torch.tensor([2.0, 0.0])
    rewards, discounts = torch.tensor([1.0, 0.5]), torch.tensor([0.5, 0.0])  # row 1 terminated
    next_q1, next_q2 = torch.tensor([4.0, 9.0]), torch.tensor([3.0, 9.0])
    next_log_prob, alpha = torch.tensor([-1.0, -1.0]), torch.tensor(0.2)
    out = sac_critic_loss(q1, q2, rewards, discounts, next_q1, next_q2, next_log_prob, alpha, torch.ones(2))
    y0 = 1.0 + 0.5 * (3.0 + 0.2)  # min(4, 3) - 0.2 * (-1) = 3.2 -> 2.6
    y1 = 0.5
    expected = 0.5 * (((1 - y0) ** 2 + (2 - y0) ** 2) + ((0 - y1) ** 2 + (0 - y1) ** 2)) / 2
    assert out.loss.item() == pytest.approx(expected)
    assert out.td_abs.tolist() == pytest.approx([(abs(1 - y0) + abs(2 - y0)) / 2, 0.5])


def test_sac_actor_and_temperature() -> None:
    actor = sac_actor_loss(
        torch.tensor([1.0, 3.0]), torch.tensor([2.0, 1.0]), torch.tensor([-0.5, 0.5]), torch.tensor(0.1)
    )
    assert actor.item() == pytest.approx(((0.1 * -0.5 - 1.0) + (0.1 * 0.5 - 1.0)) / 2)
    log_alpha = torch.tensor([0.3], requires_grad=True)
    loss = sac_alpha_loss(log_alpha, torch.tensor([-2.0, 0.0]), target_entropy=-1.0)
    assert loss.item() == pytest.approx(-(0.3 * (-3.0) + 0.3 * (-1.0)) / 2)
    loss.backward()
    assert log_alpha.grad is not None and log_alpha.grad.item() == pytest.approx(
        2.0
    )  # entropy too high: alpha falls


def test_ddpg_losses() -> None:
    out = ddpg_critic_loss(
        torch.tensor([1.0, 2.0]),
        torch.tensor([0.0, 1.0]),
        torch.tensor([0.9, 0.0]),
        torch.tensor([2.0, 5.0]),
        torch.tensor([1.0, 2.0]),
    )
    assert out.loss.item() == pytest.approx((1.0 * (1.0 - 1.8) ** 2 + 2.0 * (2.0 - 1.0) ** 2) / 2)
    assert ddpg_actor_loss(torch.tensor([1.0, 3.0])).item() == pytest.approx(-2.0)
