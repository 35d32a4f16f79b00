"""Trainers: the GRI replay mixer, backbones and the training loop (checkpoint format first)."""
