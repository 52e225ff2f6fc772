"""Per-repeat statistics of result tables: what the report's numbers are made of."""

import numpy as np
import pandas as pd
import pytest

from stepover_suite.analysis import tables


def _table(outcomes_by_repeat, deltas_by_repeat=None, heights=None, key=None):
  rows = []
  for r, outcomes in enumerate(outcomes_by_repeat):
    deltas = (deltas_by_repeat or [[0] * len(outcomes)] * len(outcomes_by_repeat))[r]
    rows.append({"repeat": r, "trial": 0, "obstacle_height_m": 0.0, "outcome": "none",
                 "delta": 0, "n_detections": 900, "gait": "default"})
    for k, (o, d) in enumerate(zip(outcomes, deltas)):
      rows.append({"repeat": r, "trial": k + 1,
                   "obstacle_height_m": heights[k] if heights else 0.0085,
                   "outcome": o, "delta": d, "n_detections": 10,
                   "gait": key[k] if key else "default"})
  return pd.DataFrame(rows)


def test_bootstrap_interval_contains_the_mean_and_is_seeded():
  m, lo, hi = tables.bootstrap_ci([1.0, 2.0, 3.0, 4.0, 10.0])
  assert lo < m < hi and m == pytest.approx(4.0)
  assert tables.bootstrap_ci([1.0, 2.0, 3.0, 4.0, 10.0]) == (m, lo, hi)
  assert tables.bootstrap_ci([2.0, np.nan]) == (2.0, 2.0, 2.0)
  assert np.isnan(tables.bootstrap_ci([])[0]) and tables.ci([]) == "n/a"
  assert tables.ci([0.5, 0.5]) == "0.50"


def test_failed_before_clean_and_clean_after_per_repeat():
  t = _table([["collision", "collision", "clean", "clean", "collision"],
              ["collision", "collision", "collision", "collision", "collision"]],
             [[-1, -1, 0, 0, -1], [-1, -1, -1, -1, -1]])
  assert tables.failed_before_clean(t)[0] == 2 and np.isnan(tables.failed_before_clean(t)[1])
  assert tables.clean_after_first(t)[0] == pytest.approx(0.5)
  assert tables.clean_share(t) == [pytest.approx(0.4), 0.0]
  assert len(set(tables.delta_sequences(t))) == 2


def test_block_signals_split_a_paired_schedule():
  # n = 2 per block: a a b b w w w w w a a b b
  outcomes = ["collision", "clean", "collision", "clean"] + ["none"] * 5 + ["clean"] * 4
  deltas = [-1, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0]
  t = _table([outcomes], [deltas])
  np.testing.assert_array_equal(tables.block_signals(t), [[1, 1, 0, 1, 0]])
  np.testing.assert_allclose(tables.block_clean(t), [[0.5, 0.5, 1.0, 1.0]])


def test_change_blocks_and_their_first_and_last_trials():
  heights = [0.0085] * 60 + [0.005] * 120
  deltas = [1] * 20 + [0] * 40 + [1] * 10 + [0] * 110
  t = _table([["clean"] * 180], [deltas], heights=heights)
  blocks = tables.change_blocks(t, "obstacle_height_m")
  assert [v for v, _ in blocks] == [0.0085, 0.005]
  assert [len(b) for _, b in blocks] == [60, 120]
  r = tables.block_rates(blocks[1][1])
  assert r["signals_first"] == [pytest.approx(10 / 50)] and r["signals_last"] == [0.0]


def test_moving_signal_count_per_repeat():
  t = pd.DataFrame({"repeat": [0] * 10 + [1] * 3, "trial": list(range(10)) + [0, 1, 2],
                    "delta": [0, 1, 0, -1, 0, 0, 0, 0, 0, 1] + [1, 1, 0]})
  counts = tables.moving_signal_count(t, window=3)
  assert counts[counts["repeat"] == 0]["count"].tolist() == [0, 1, 1, 2, 1, 1, 0, 0, 0, 1]
  assert counts[counts["repeat"] == 1]["count"].tolist() == [1, 2, 2]


def test_a_signal_after_the_last_complete_stride_is_marked_where_the_weight_steps():
  traces = pd.DataFrame({"trial": [1, 1, 1, 2, 2, 3, 3],
                         "delta": [0, 0, 0, 0, 0, 0, -1]})
  trials = pd.DataFrame({"trial": [1, 2, 3], "delta": [-1, 0, -1]})
  # Trial 1's δ came after its third stride row; trial 3's in its second row.
  assert tables.signal_positions(traces, trials) == [2.5, 6.0]
  assert tables.signal_positions(traces) == [6.0]


def test_fewer_than_five_repeats_get_their_range_labelled_as_one():
  assert tables.bootstrap_ci([0.2, 0.5, 0.9]) == pytest.approx((0.5333, 0.2, 0.9), abs=1e-4)
  assert tables.interval_kind([0.2, 0.5, 0.9]) == "range"
  assert tables.ci([0.2, 0.5, 0.9], ".0%") == "53% (range 20%–90%)"
  assert tables.interval_kind(range(5)) == "bootstrap 95%"
  assert "[" in tables.ci([1.0, 2.0, 3.0, 4.0, 10.0]) and "range" not in tables.ci(range(5))
