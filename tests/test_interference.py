"""The interference grid's overlap of bar-only patterns, its summary and its figure."""

import json
import os

import numpy as np
import pandas as pd
import pytest

import synthetic
from stepover_suite.analysis import interference


def _patterns(trials, cells_of):
  rows = []
  for _, row in trials.iterrows():
    for i, j in cells_of(row):
      rows.append({"task": "paired_interfering", "repeat": row["repeat"],
                   "trial": row["trial"], "psl": row["psl"], "i": i, "j": j, "count": 1})
  return pd.DataFrame(rows)


def _pair_trials(a, b, repeats=3):
  t = synthetic.trials(46, repeats=repeats)
  psl = np.select([t["trial"].between(1, 10), t["trial"].between(11, 20),
                   t["trial"].between(26, 35), t["trial"] >= 36], [a, b, a, b], 0.0)
  t["psl"] = psl
  t.loc[t["trial"].between(21, 25), "obstacle_height_m"] = 0.0
  return t


def test_overlap_reads_only_the_obstacle_trials_of_blocks_a_and_b():
  t = _pair_trials(0.0, 0.3)
  # a fires cells (1, 1) and (1, 2); b fires (1, 2) and (1, 3); the walks fire
  # everything (an untrained forward model) and must not count.
  def cells(row):
    if row["obstacle_height_m"] == 0:
      return [(i, j) for i in range(1, 4) for j in range(1, 4)]
    return [(1, 1), (1, 2)] if row["trial"] <= 10 else [(1, 2), (1, 3)]
  p = _patterns(t, cells)
  np.testing.assert_allclose(interference.block_overlap(p, t), [1 / 3] * 3)
  kept = interference.bar_only_patterns(p, t)
  assert set(kept["trial"]) == set(range(1, 21))


def _write(root, run, trials, patterns):
  d = root / run
  os.makedirs(d)
  trials.to_parquet(d / "trials.parquet")
  patterns.to_parquet(d / "patterns.parquet")
  (d / "run.json").write_text(json.dumps({"flags": {}}))


def test_summary_and_rank_correlation_over_a_grid(tmp_path):
  psls = (0.0, 0.3, 0.6)
  for a in psls:
    for b in psls:
      t = _pair_trials(a, b)
      shared = int(round(10 * (1 - abs(a - b))))   # nearer pairs share more cells
      cells = lambda row, s=shared: ([(1, j) for j in range(10)] if row["trial"] <= 10
                                     else [(1, j) for j in range(10 - s, 20 - s)])
      # Re-learning in a′ grows with the overlap.
      t["delta"] = np.where(t["trial"].between(26, 25 + shared // 3), -1, 0)
      _write(tmp_path, interference.grid_dir("start_silent", a, b), t, _patterns(t, cells))
  table = interference.summary(str(tmp_path))
  assert len(table) == 9 and set(table["repeats"]) == {3}
  row = table[(table["psl_a"] == 0.0) & (table["psl_b"] == 0.6)].iloc[0]
  assert row["overlap"] == pytest.approx(4 / 16)
  assert interference.rank_correlation(table, "start_silent") > 0.9
  assert np.isnan(interference.rank_correlation(table, "start_detects"))
  pytest.importorskip("matplotlib")
  path = interference.figure(table, str(tmp_path / "grid.png"))
  assert os.path.getsize(path) > 0
  assert interference.summary(str(tmp_path / "none")).empty
