"""Small synthetic result tables, shaped like `stepover_suite.runner.run`'s, for the tests."""

import numpy as np
import pandas as pd

RNG = np.random.default_rng(0)


def trials(n=60, repeats=2, psls=(0.0, 0.5), gaits=("default",), heights=(0.0085,),
            task="t"):
  rows = []
  for r in range(repeats):
    for k in range(n):
      rows.append({"task": task, "repeat": r, "seed": r, "trial": k,
                   "psl": psls[k * len(psls) // n],
                   "obstacle_height_m": 0.0 if k == 0 else heights[k * len(heights) // n],
                   "gait": gaits[k * len(gaits) // n],
                   "outcome": "none" if k == 0 else RNG.choice(["clean", "collision"]),
                   "contact": "none", "gap_at_reflex_m": 0.04 + 0.001 * r,
                   "approach_stride_m": 0.074, "sim_time_s": 30.0,
                   "delta": 0 if k == 0 else int(RNG.choice([-1, 0, 0, 1])),
                   "n_detections": 20, "approach_mu": 100.0, "approach_bl": 0.0,
                   "wall_time_s": 1.0})
  return pd.DataFrame(rows)


def traces(n=30):
  return pd.DataFrame({"task": "t", "repeat": 0, "trial": np.arange(n) // 10,
                       "stride": np.arange(n) % 10, "r": 0.3 + RNG.normal(0, 1e-3, n),
                       "h": 0.3, "d": RNG.normal(0, 1e-3, n),
                       "o": np.where(np.arange(n) % 10 == 8, -0.02, 0.0), "g": 1.2,
                       "x": 0.001, "w": -0.1, "bl": -1e-3, "mu": 90.0,
                       "delta": np.where(np.arange(n) >= 9, -1, 0),
                       "reflex_state": np.where(np.arange(n) % 10 == 9, 3, 0),
                       "cell_i": 9, "cell_j": 11})
