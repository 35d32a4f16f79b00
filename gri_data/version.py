"""The package version, read by metadata writers."""

__version__ = "0.1.0"
