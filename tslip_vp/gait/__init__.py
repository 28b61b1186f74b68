"""Gaits: fixed points of the apex return map, their stability, tuning and sweeps."""
