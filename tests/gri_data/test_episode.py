from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gri_data import Episode, EpisodeMetadata
from gri_data.errors import (
    EpisodeDtypeError,
    EpisodeError,
    EpisodeLengthError,
    GriDataError,
    NaNRewardError,
    UnknownSourceError,
)
from tests.conftest import make_episode


def test_valid_episode_properties() -> None:
    ep = make_episode(length=7, seed=2)
    assert ep.length == 7
    assert ep.episode_return == pytest.approx(float(ep.reward.astype(np.float64).sum()))
    assert ep.crashed  # even seeds terminate
    assert set(ep.columns()) == {
        "observation.state",
        "action",
        "action.expert",
        "action.discrete",
        "next.reward",
        "next.done",
        "next.truncated",
    }
    record = ep.metadata_record()
    assert record["length"] == 7 and record["source"] == "expert"


def test_mismatched_lengths_raise() -> None:
    ep = make_episode(length=5)
    with pytest.raises(EpisodeLengthError, match="next.reward"):
        dataclasses.replace(ep, action=ep.action[:4])


def test_wrong_dtype_raises() -> None:
    ep = make_episode(length=5)
    with pytest.raises(EpisodeDtypeError, match="astype"):
        dataclasses.replace(ep, reward=ep.reward.astype(np.float64))
    with pytest.raises(EpisodeDtypeError, match="camera"):
        dataclasses.replace(
            ep,
            observations={**ep.observations, "observation.images.x": np.zeros((5, 4, 4), np.uint8)},
            final_observation={
                **ep.final_observation,
                "observation.images.x": np.zeros((4, 4), np.uint8),
            },
        )


def test_nan_reward_raises() -> None:
    ep = make_episode(length=5)
    reward = ep.reward.copy()
    reward[3] = np.nan
    with pytest.raises(NaNRewardError, match="step 3"):
        dataclasses.replace(ep, reward=reward)


def test_unknown_source_raises() -> None:
    with pytest.raises(UnknownSourceError, match="exploration"):
        EpisodeMetadata(source="teacher")


def test_final_observation_must_match() -> None:
    ep = make_episode(length=5)
    with pytest.raises(EpisodeError, match="final_observation"):
        dataclasses.replace(ep, final_observation={})
    with pytest.raises(EpisodeDtypeError):
        dataclasses.replace(ep, final_observation={"observation.state": np.zeros(3, np.float32)})


def test_errors_share_one_root() -> None:
    for cls in (EpisodeLengthError, EpisodeDtypeError, NaNRewardError, UnknownSourceError):
        assert issubclass(cls, GriDataError)


def test_from_columns_round_trip() -> None:
    ep = make_episode(length=6, camera=True)
    again = Episode.from_columns(ep.columns(), ep.final_observation, ep.metadata)
    for key, value in ep.columns().items():
        assert np.array_equal(again.columns()[key], value)


def test_metadata_json_round_trip_ignores_derived_keys() -> None:
    ep = make_episode()
    assert EpisodeMetadata.from_json(ep.metadata_record()) == ep.metadata
