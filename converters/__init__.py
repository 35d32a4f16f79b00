"""Converters: format-to-format streaming conversion, Minari import, inspection and validation."""
