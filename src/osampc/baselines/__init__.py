"""Baseline controllers of the benchmark (issue 5).

C controllers, run in the simulator's C loop:
  pid.PidControl()          cascaded PID with anti-windup (baselines/src/pid.c)
  se3.Se3Control()          geometric SE(3), Lee et al. 2010 (baselines/src/se3.c)
  se3.Se3Control("se3_integral")  the same with an altitude integral
  lqr_c.LqrControl()        LQR state feedback about hover with altitude integral
                            (baselines/src/lqr.c; design and Python reference law: lqr.py)
Gains: tuning.py (the procedure) -> baselines/gains/pid.toml, se3.toml;
lqr.py -> baselines/gains/lqr.toml.
The Python-side baseline (NMPC) lives in nmpc.py.
"""
