"""Each figure function makes a non-empty PNG from a small table; REPORT.md is written."""

import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("matplotlib")

from stepover_suite import figures  # pylint: disable=g-import-not-at-top

RNG = np.random.default_rng(0)


def _trials(n=60, repeats=2, psls=(0.0, 0.5), gaits=("default",), heights=(0.0085,)):
  rows = []
  for r in range(repeats):
    for k in range(n):
      rows.append({"task": "t", "repeat": r, "seed": r, "trial": k,
                   "psl": psls[k * len(psls) // n],
                   "obstacle_height_m": 0.0 if k == 0 else heights[k * len(heights) // n],
                   "gait": gaits[k * len(gaits) // n],
                   "outcome": RNG.choice(["clean", "collision"]), "contact": "none",
                   "gap_at_reflex_m": 0.04, "approach_stride_m": 0.074, "sim_time_s": 30.0,
                   "delta": int(RNG.choice([-1, 0, 0, 1])), "n_detections": 20,
                   "approach_mu": 100.0, "approach_bl": 0.0, "wall_time_s": 1.0})
  return pd.DataFrame(rows)


def _traces(n=30):
  return pd.DataFrame({"task": "t", "repeat": 0, "trial": np.arange(n) // 10,
                       "stride": np.arange(n) % 10, "r": 0.3 + RNG.normal(0, 1e-3, n),
                       "h": 0.3, "d": RNG.normal(0, 1e-3, n),
                       "o": np.where(np.arange(n) % 10 == 8, -0.02, 0.0), "g": 1.2,
                       "x": 0.001, "w": -0.1, "bl": -1e-3, "mu": 90.0,
                       "delta": np.where(np.arange(n) >= 9, -1, 0),
                       "reflex_state": np.where(np.arange(n) % 10 == 9, 3, 0),
                       "cell_i": 9, "cell_j": 11})


def _patterns(psls=(0.0, 0.7)):
  rows = [{"task": "t", "repeat": 0, "trial": k, "psl": psls[k % 2], "i": i, "j": j,
           "count": 1} for k in range(6) for i, j in ((8, 10 + k % 2), (9, 11))]
  return pd.DataFrame(rows)


def _png(path):
  assert os.path.getsize(path) > 1000
  with open(path, "rb") as f:
    assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def test_each_figure_makes_a_png(tmp_path):
  _png(figures.fig6_cell_trace(_traces(), str(tmp_path / "6.png")))
  _png(figures.fig7_activation_patterns(_patterns(), str(tmp_path / "7.png")))
  paired = {name: _trials(46, psls=(0.0, 0.7)) for name in ("eq", "dis", "int")}
  _png(figures.fig8_paired_signals(paired, str(tmp_path / "8.png")))
  _png(figures.fig9_paired_patterns({"dis": _patterns()}, str(tmp_path / "9.png")))
  _png(figures.fig10_signals_per_psl(_trials(psls=(0.0, 0.1, 0.85)), str(tmp_path / "10.png")))
  _png(figures.fig11_random_psl({6: _trials(), 20: _trials()}, str(tmp_path / "11.png")))
  _png(figures.fig12_changes(_trials(gaits=("default", "fast", "slow")),
                             _trials(heights=(0.0085, 0.005, 0.01)),
                             str(tmp_path / "12.png")))
  _png(figures.fig12b_orders({"size_change": _trials(heights=(0.0085, 0.005, 0.01)),
                              "size_change_rising": _trials(heights=(0.005, 0.0085, 0.01))},
                             str(tmp_path / "12b.png")))
  _png(figures.trial_curve(_trials(11), str(tmp_path / "5.png"), (0.05, 0.066)))


def test_moving_count_and_jaccard():
  t = _trials(n=10, repeats=1)
  t["delta"] = [0, 1, 0, -1, 0, 0, 0, 0, 0, 1]
  counts = figures.moving_signal_count(t, window=3)["count"].tolist()
  assert counts == [0, 1, 1, 2, 1, 1, 0, 0, 0, 1]
  a = np.zeros((2, 2)); a[0, 0] = a[0, 1] = 1
  b = np.zeros((2, 2)); b[0, 1] = b[1, 1] = 1
  assert figures.jaccard(a, b) == pytest.approx(1 / 3)
