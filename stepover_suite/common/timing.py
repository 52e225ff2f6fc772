"""The suite's default time steps, s: every layer reads them from here."""

DEFAULT_PHYSICS_TIMESTEP = 0.004   # s; 1 and 2 ms give the same gait table (benchmarks/gait.py)
DEFAULT_CONTROL_TIMESTEP = 0.008   # s; the paper's sensing period
