"""Baseline controllers of the benchmark (issue 5).

C controllers, run in the simulator's C loop:
  pid.PidControl()          cascaded PID with anti-windup (baselines/src/pid.c)
  se3.Se3Control()          geometric SE(3), Lee et al. 2010 (baselines/src/se3.c)
  se3.Se3Control("se3_integral")  the same with an altitude integral
Gains: tuning.py (the procedure) -> baselines/gains/*.toml.
Python-side baselines (LQR, NMPC) live in their own modules of this package.
"""
