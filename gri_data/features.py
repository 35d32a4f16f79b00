"""Feature names, dtypes and the per-dataset feature spec: the on-disk vocabulary in one place."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from gri_data.errors import FeatureMismatchError

OBSERVATION_PREFIX = "observation."
STATE = "observation.state"
IMAGES_PREFIX = "observation.images."
ACTION = "action"
ACTION_EXPERT = "action.expert"
ACTION_DISCRETE = "action.discrete"
REWARD = "next.reward"
DONE = "next.done"
TRUNCATED = "next.truncated"

#: Keys every episode has, besides at least one observation key.
REQUIRED_KEYS = (ACTION, REWARD, DONE, TRUNCATED)
#: The dtype each non-observation key must have.
FIXED_DTYPES: dict[str, str] = {
    ACTION: "float32",
    ACTION_EXPERT: "float32",
    ACTION_DISCRETE: "int64",
    REWARD: "float32",
    DONE: "bool",
    TRUNCATED: "bool",
}
#: dtypes a numeric (non-image) observation may have; these all round-trip bit-exactly.
NUMERIC_DTYPES = ("float32", "float64", "int32", "int64", "bool", "uint8")


def is_image_key(key: str) -> bool:
    """Whether ``key`` names a camera stream (``observation.images.<name>``)."""
    return key.startswith(IMAGES_PREFIX)


def is_observation_key(key: str) -> bool:
    """Whether ``key`` is an observation (state or camera)."""
    return key.startswith(OBSERVATION_PREFIX)


def camera_name(key: str) -> str:
    """The ``<name>`` part of ``observation.images.<name>``."""
    return key[len(IMAGES_PREFIX) :]


@dataclass(frozen=True)
class Feature:
    """One column's per-step dtype and shape (the shape excludes the time axis)."""

    dtype: str
    shape: tuple[int, ...]

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return {"dtype": self.dtype, "shape": list(self.shape)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Feature:
        """Inverse of :meth:`to_json`."""
        return cls(dtype=str(data["dtype"]), shape=tuple(int(s) for s in data["shape"]))


@dataclass(frozen=True)
class FeatureSpec:
    """The features every episode of a dataset shares, keyed by feature name."""

    features: Mapping[str, Feature]

    @classmethod
    def from_columns(cls, columns: Mapping[str, np.ndarray]) -> FeatureSpec:
        """The spec of a set of (T, ...) columns."""
        return cls({k: Feature(str(v.dtype), tuple(v.shape[1:])) for k, v in sorted(columns.items())})

    @property
    def keys(self) -> list[str]:
        """Feature names in sorted order."""
        return sorted(self.features)

    @property
    def observation_keys(self) -> list[str]:
        """Observation feature names (state and cameras)."""
        return [k for k in self.keys if is_observation_key(k)]

    @property
    def image_keys(self) -> list[str]:
        """Camera feature names."""
        return [k for k in self.keys if is_image_key(k)]

    def check(self, other: FeatureSpec, where: str) -> None:
        """Raise if ``other`` differs from this spec.

        Args:
            other: The spec of the episode being written.
            where: Names the dataset, for the message.

        Raises:
            FeatureMismatchError: naming the first differing feature.
        """
        if set(other.features) != set(self.features):
            missing = sorted(set(self.features) - set(other.features))
            extra = sorted(set(other.features) - set(self.features))
            raise FeatureMismatchError(
                f"{where}: episode features differ from the dataset's "
                f"(missing {missing}, unexpected {extra}); write it to a new dataset"
            )
        for key, feat in self.features.items():
            if other.features[key] != feat:
                got = other.features[key]
                raise FeatureMismatchError(
                    f"{where}: feature '{key}' is {got.dtype}{list(got.shape)} but the dataset "
                    f"has {feat.dtype}{list(feat.shape)}; write it to a new dataset"
                )

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return {k: self.features[k].to_json() for k in self.keys}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> FeatureSpec:
        """Inverse of :meth:`to_json`."""
        return cls({k: Feature.from_json(v) for k, v in data.items()})
