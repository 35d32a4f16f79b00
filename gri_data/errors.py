"""The exception hierarchy: one root, ``GriDataError``, and specific subclasses."""

from __future__ import annotations


class GriDataError(Exception):
    """Root of every error this project raises on purpose.

    Command-line tools turn it into a one-line message and exit status 2.
    """


class EpisodeError(GriDataError, ValueError):
    """An episode's arrays or metadata are inconsistent."""


class EpisodeLengthError(EpisodeError):
    """Per-step arrays of one episode have different lengths."""


class EpisodeDtypeError(EpisodeError):
    """A per-step array has the wrong dtype or rank."""


class NaNRewardError(EpisodeError):
    """A reward is NaN or infinite."""


class UnknownSourceError(EpisodeError):
    """The episode's source is neither ``expert`` nor ``exploration``."""


class ActionGridError(GriDataError, ValueError):
    """An action grid spec or an action does not fit the grid."""


class DatasetError(GriDataError):
    """A dataset on disk cannot be opened, read or written."""


class DatasetNotFoundError(DatasetError):
    """A path is missing, empty, or holds no dataset in a known format."""


class DatasetExistsError(DatasetError):
    """A write would touch an existing dataset without ``append`` or ``overwrite``."""


class FeatureMismatchError(DatasetError):
    """An episode's features do not match the dataset's feature spec."""


class CorruptEpisodeError(DatasetError):
    """An episode file is truncated or does not decode."""


class UnsafePathError(DatasetError):
    """A name read from a dataset would escape the dataset's root."""


class CorruptEpisodeWarning(UserWarning):
    """An unreadable episode file was skipped; the readable ones are kept."""
