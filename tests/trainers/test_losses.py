"""Each loss against a batch computed by hand."""

from __future__ import annotations

import math

import pytest
import torch

from trainers.losses import dqn_loss, iqn_loss


def huber(x: float) -> float:
    return 0.5 * x * x if abs(x) <= 1 else abs(x) - 0.5


def test_double_dqn_on_a_hand_batch() -> None:
    q = torch.tensor([[1.0, 2.0], [0.5, -1.0]], requires_grad=True)
    actions = torch.tensor([1, 0])
    rewards = torch.tensor([1.0, 0.0])
    discounts = torch.tensor([0.9, 0.0])  # the second transition terminated
    next_target = torch.tensor([[3.0, 10.0], [4.0, 4.0]])
    next_online = torch.tensor([[5.0, 1.0], [0.0, 9.0]])  # double DQN picks a=0 for row 0
    weights = torch.tensor([1.0, 0.5])
    out = dqn_loss(q, actions, rewards, discounts, next_target, next_online, weights)
    # row 0: y = 1 + 0.9 * 3 = 3.7, td = 1.7; row 1: y = 0, td = -0.5
    expected = (1.0 * huber(1.7) + 0.5 * huber(0.5)) / 2
    assert out.loss.item() == pytest.approx(expected)
    assert out.td_abs.tolist() == pytest.approx([1.7, 0.5])
    out.loss.backward()
    assert q.grad is not None and q.grad[0, 0] == 0 and q.grad[1, 1] == 0  # only taken actions


def test_vanilla_dqn_takes_the_target_max() -> None:
    q = torch.tensor([[0.0, 0.0]])
    out = dqn_loss(
        q,
        torch.tensor([0]),
        torch.tensor([0.5]),
        torch.tensor([0.5]),
        torch.tensor([[3.0, 10.0]]),
        None,
        torch.ones(1),
    )
    assert out.td_abs.item() == pytest.approx(0.5 + 0.5 * 10.0)  # 5.5
    assert out.loss.item() == pytest.approx(5.5 - 0.5)


def test_iqn_quantile_huber_on_a_hand_batch() -> None:
    quantiles = torch.tensor([[0.0, 2.0]])  # Z(s, a; tau_i) for tau = 0.25, 0.75
    taus = torch.tensor([[0.25, 0.75]])
    target_quantiles = torch.tensor([[1.0, 3.0]])
    out = iqn_loss(quantiles, taus, target_quantiles, torch.tensor([0.0]), torch.tensor([1.0]), torch.ones(1))
    total = 0.0
    for z, tau in zip([0.0, 2.0], [0.25, 0.75], strict=True):
        inner = 0.0
        for target in (1.0, 3.0):
            delta = target - z
            inner += abs(tau - (1.0 if delta < 0 else 0.0)) * huber(delta)
        total += inner / 2
    assert out.loss.item() == pytest.approx(total)
    assert out.td_abs.item() == pytest.approx((1 + 3 + 1 + 1) / 4)


def test_iqn_terminal_transitions_ignore_the_target() -> None:
    out = iqn_loss(
        torch.tensor([[0.0]]),
        torch.tensor([[0.5]]),
        torch.tensor([[100.0]]),
        torch.tensor([2.0]),
        torch.tensor([0.0]),
        torch.ones(1),
    )
    assert out.loss.item() == pytest.approx(0.5 * (2.0 - 0.5))  # |0.5 - 0| * (|2| - 0.5)
    assert math.isclose(out.td_abs.item(), 2.0)
