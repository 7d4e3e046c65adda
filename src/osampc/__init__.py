"""osampc: one-step-ahead predictive control of a quadrotor delivering a payload.

C core (controller, embeddable) and C simulator, driven from Python: scenarios
in TOML (osampc.scenario), runs (osampc.simulate), metrics (osampc.metrics),
feasibility check (osampc.feasibility), command line `osampc` (osampc.cli).
Importing the package does not load the C extension; osampc._native does.
"""

__version__ = "0.1.0"
