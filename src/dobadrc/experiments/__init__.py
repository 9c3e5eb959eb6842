"""Experiments built on the engine: the paper's crane reproduction and studies."""
