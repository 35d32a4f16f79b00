"""gri-data: episodes, action grids and the MCAP and LeRobot stores."""

from gri_data.action_grid import ActionGrid, DiscreteActionWrapper, QuantisationError
from gri_data.dataset import FORMATS, create_writer, detect_format, open_dataset
from gri_data.episode import Episode, EpisodeMetadata
from gri_data.errors import GriDataError
from gri_data.features import Feature, FeatureSpec
from gri_data.stores.base import DatasetInfo, DatasetReader, EpisodeWriter
from gri_data.version import __version__

__all__ = [
    "FORMATS",
    "ActionGrid",
    "DatasetInfo",
    "DatasetReader",
    "DiscreteActionWrapper",
    "Episode",
    "EpisodeMetadata",
    "EpisodeWriter",
    "Feature",
    "FeatureSpec",
    "GriDataError",
    "QuantisationError",
    "__version__",
    "create_writer",
    "detect_format",
    "open_dataset",
]
