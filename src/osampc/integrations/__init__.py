"""Adapters that fly osampc's C core inside other simulators (optional extras).

rotorpy: OSA inside RotorPy 3.0.0 (`pip install osampc[rotorpy]`, docs/rotorpy.md).
"""
