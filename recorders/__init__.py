"""Recorders: experts drive envs, and their episodes are written to a dataset."""
