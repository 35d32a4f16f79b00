from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gri_data import ActionGrid, DiscreteActionWrapper
from gri_data.errors import ActionGridError

PAPER = ActionGrid.from_spec("27x4", [-1.0, -1.0], [1.0, 1.0], names=["steering", "throttle"])


def test_paper_grid_has_108_actions() -> None:
    assert PAPER.n == 108 and PAPER.shape == (27, 4) and PAPER.spec == "27x4"
    assert PAPER.axes[0][0] == -1.0 and PAPER.axes[0][-1] == 1.0 and PAPER.axes[0][13] == 0.0


def test_encode_decode_every_index() -> None:
    idx = np.arange(PAPER.n)
    assert np.array_equal(PAPER.encode(PAPER.decode(idx)), idx)
    # last axis varies fastest (C order)
    assert np.array_equal(PAPER.decode(1), [PAPER.axes[0][0], PAPER.axes[1][1]])


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.lists(st.floats(-3, 3, allow_nan=False, width=32), min_size=2, max_size=2),
        min_size=1,
        max_size=20,
    )
)
def test_encode_picks_the_nearest_point(actions: list[list[float]]) -> None:
    batch = np.asarray(actions, np.float32)
    points = PAPER.decode(PAPER.encode(batch))
    all_points = PAPER.decode(np.arange(PAPER.n))
    for a, p in zip(batch, points, strict=True):
        best = np.min(np.linalg.norm(all_points - a, axis=1))
        assert np.linalg.norm(p - a) <= best + 1e-6


@given(st.integers(1, 9), st.integers(1, 9), st.floats(-5, 0), st.floats(0.1, 5))
def test_spec_grids_round_trip(n0: int, n1: int, low: float, width: float) -> None:
    grid = ActionGrid.from_spec(f"{n0}x{n1}", [low, low], [low + width, low + width])
    idx = np.arange(grid.n)
    assert np.array_equal(grid.encode(grid.decode(idx)), idx)
    assert ActionGrid.from_json(json.loads(json.dumps(grid.to_json()))) == grid


def test_single_action_returns_scalar_index() -> None:
    assert PAPER.encode(np.array([0.0, 1.0])).shape == ()


def test_quantisation_error() -> None:
    grid = ActionGrid.from_values([[-1.0, 0.0, 1.0]], names=["x"])
    err = grid.quantisation_error(np.array([[0.2], [0.9], [-1.0]], np.float32))
    assert err.mean[0] == pytest.approx((0.2 + 0.1 + 0.0) / 3, abs=1e-6)
    assert err.max[0] == pytest.approx(0.2, abs=1e-6)


@pytest.mark.parametrize("spec", ["27", "27x", "ax4", "0x4", "27x4x2"])
def test_bad_specs_raise(spec: str) -> None:
    with pytest.raises(ActionGridError):
        ActionGrid.from_spec(spec, [-1, -1], [1, 1])


def test_unsorted_axis_and_out_of_range_index_raise() -> None:
    with pytest.raises(ActionGridError, match="increasing"):
        ActionGrid.from_values([[0.0, -1.0]])
    with pytest.raises(ActionGridError, match="out of range"):
        PAPER.decode(108)


def test_wrapper_gives_discrete_space() -> None:
    env = DiscreteActionWrapper(gym.make("MountainCarContinuous-v0"), ActionGrid.from_spec("5", [-1], [1]))
    assert env.action_space == gym.spaces.Discrete(5)
    env.reset(seed=0)
    assert np.array_equal(env.action(4), [1.0])
    env.step(4)
    with pytest.raises(ActionGridError, match="does not fit"):
        DiscreteActionWrapper(gym.make("MountainCarContinuous-v0"), PAPER)
