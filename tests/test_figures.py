"""Each figure function makes a non-empty PNG from a small table; REPORT.md is written."""

import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("matplotlib")

from stepover_suite import figures  # pylint: disable=g-import-not-at-top
from stepover_suite import reproduce  # pylint: disable=g-import-not-at-top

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


def test_moving_count_and_jaccard():
  t = _trials(n=10, repeats=1)
  t["delta"] = [0, 1, 0, -1, 0, 0, 0, 0, 0, 1]
  counts = figures.moving_signal_count(t, window=3)["count"].tolist()
  assert counts == [0, 1, 1, 2, 1, 1, 0, 0, 0, 1]
  a = np.zeros((2, 2)); a[0, 0] = a[0, 1] = 1
  b = np.zeros((2, 2)); b[0, 1] = b[1, 1] = 1
  assert figures.jaccard(a, b) == pytest.approx(1 / 3)


def test_report_and_figures_from_a_run_directory(tmp_path):
  for task, table in (("single_ap", _trials(11)), ("psl_sweep", _trials(psls=(0.1, 0.85))),
                      ("random_psl_n6", _trials()),
                      ("paired_disjoint", _trials(46, psls=(0.0, 0.7)))):
    os.makedirs(tmp_path / task)
    table.to_parquet(tmp_path / task / "trials.parquet")
  _traces().to_parquet(tmp_path / "single_ap" / "traces.parquet")
  made = reproduce.make_figures(str(tmp_path))
  # Fig. 8 needs all three pairs: with one of them it is skipped, not drawn half.
  assert sorted(os.path.basename(p) for p in made) == [
      "fig10_signals_per_psl.png", "fig11_random_psl.png", "fig6_cell_trace.png"]
  assert all(os.path.getsize(p) > 1000 for p in made)
  report = open(reproduce.write_report(str(tmp_path))).read()
  assert "| Fig. 5 |" in report and "| Fig. 10 |" in report and "N = 6" in report
  # The header is the tables': their repeats and obstacle trials per repeat.
  repeats = _trials(11)["repeat"].nunique()
  assert f"Repeats per task: {repeats}." in report and "single_ap 10" in report


def test_a_single_run_directory_gets_its_own_figures(tmp_path):
  _trials(11).assign(task="single_ap").to_parquet(tmp_path / "trials.parquet")
  (tmp_path / "run.json").write_text('{"flags": {}}')
  _traces().to_parquet(tmp_path / "traces.parquet")
  made = reproduce.make_figures(str(tmp_path))
  assert sorted(os.path.basename(p) for p in made) == ["cell_trace.png", "trials.png"]
  assert all(os.path.getsize(p) > 1000 for p in made)


def test_make_figures_says_what_it_needs(tmp_path):
  with pytest.raises(FileNotFoundError, match="not a directory"):
    reproduce.make_figures(str(tmp_path / "missing"))
  with pytest.raises(ValueError, match="expected a run directory"):
    reproduce.make_figures(str(tmp_path))
  script = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                        "analysis", "make_figures.py")
  if os.path.exists(script):   # the checkout's script (CI tests the installed package)
    result = subprocess.run([sys.executable, script, str(tmp_path)], capture_output=True,
                            text=True)
    assert result.returncode != 0
    assert result.stderr.strip().splitlines()[-1].startswith("make_figures: ")
    assert "Traceback" not in result.stderr
