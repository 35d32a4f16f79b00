from __future__ import annotations

import numpy as np
import pytest
import torch

from trainers.replay import EpisodeArrays, ReplayBuffer, SumTree, n_step_targets


def test_n_step_targets_by_hand() -> None:
    rewards = np.array([1.0, 2.0, 3.0, 4.0], np.float32)
    returns, nxt, disc = n_step_targets(rewards, terminated=True, gamma=0.5, n=2)
    assert returns.tolist() == pytest.approx([1 + 0.5 * 2, 2 + 0.5 * 3, 3 + 0.5 * 4, 4])
    assert nxt.tolist() == [2, 3, 4, 4]  # 4 = the final observation
    assert disc.tolist() == pytest.approx([0.25, 0.25, 0.0, 0.0])  # terminated: no bootstrap at the end
    _, _, truncated = n_step_targets(rewards, terminated=False, gamma=0.5, n=2)
    assert truncated.tolist() == pytest.approx([0.25, 0.25, 0.25, 0.5])  # truncation bootstraps


def episode(length: int, value: float, demo: bool, dim: int = 3) -> EpisodeArrays:
    obs = np.full((length, dim), value, np.float32) + np.arange(length, dtype=np.float32)[:, None]
    return EpisodeArrays(
        obs,
        np.full(dim, -1.0, np.float32),
        np.arange(length) % 4,
        np.ones(length, np.float32),
        terminated=False,
        is_demo=demo,
    )


def test_buffer_stores_next_states_and_sources() -> None:
    buffer = ReplayBuffer(10, 3, (), np.int64, gamma=0.9, n_step=1)
    buffer.add_episode(episode(3, 0.0, demo=True))
    buffer.add_episode(episode(4, 10.0, demo=False))
    assert buffer.size == 7 and buffer.demo_fraction == pytest.approx(3 / 7)
    assert buffer.next_obs[2].tolist() == [-1.0, -1.0, -1.0]  # the final observation
    assert buffer.next_obs[3].tolist() == [11.0] * 3
    buffer.add_episode(episode(5, 20.0, demo=False))  # wraps around the ring
    assert buffer.size == 10 and buffer.cursor == 2
    batch = buffer.sample(8, np.random.default_rng(0), torch.device("cpu"))
    assert batch.obs.shape == (8, 3) and batch.weights.tolist() == [1.0] * 8


def test_sum_tree_samples_in_proportion() -> None:
    tree = SumTree(4)
    tree.update(np.arange(4), np.array([1.0, 0.0, 3.0, 0.0]))
    assert tree.total == 4.0
    draws = tree.find(np.random.default_rng(0).uniform(0, 4, 20_000))
    assert set(np.unique(draws)) == {0, 2}
    assert np.mean(draws == 2) == pytest.approx(0.75, abs=0.02)


def test_prioritized_weights_and_state_round_trip() -> None:
    buffer = ReplayBuffer(16, 3, (), np.int64, gamma=0.9, n_step=2, prioritized=True)
    buffer.add_episode(episode(6, 0.0, demo=False))
    buffer.update_priorities(np.array([0, 1]), np.array([10.0, 0.0]))
    batch = buffer.sample(64, np.random.default_rng(1), torch.device("cpu"))
    # priorities 10**0.6 ~ 3.98 for index 0, ~0 for index 1, 1 for the other four: P(0) ~ 0.5
    assert np.mean(batch.indices == 0) == pytest.approx(3.98 / 7.98, abs=0.02) and 1 not in batch.indices
    assert batch.weights.max().item() == pytest.approx(1.0)
    again = ReplayBuffer(16, 3, (), np.int64, gamma=0.9, n_step=2, prioritized=True)
    again.load_state_dict(buffer.state_dict())
    assert (
        np.array_equal(again.obs[:6], buffer.obs[:6]) and again.tree is not None and buffer.tree is not None
    )
    assert np.array_equal(again.tree.get(np.arange(6)), buffer.tree.get(np.arange(6)))
