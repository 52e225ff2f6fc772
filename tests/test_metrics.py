"""The learning metrics shared by the report, the tuning objective, the demo and the
benchmarks."""

import numpy as np
import pytest

from stepover_suite.common import metrics

_SEQ = ["collision", "short", "clean", "collision", "clean", "clean"]


def test_first_clean_and_failures_before_it():
  assert metrics.first_clean(_SEQ) == 2
  assert metrics.failed_before_clean(_SEQ) == 2
  assert metrics.first_clean(["collision"] * 3) is None
  assert np.isnan(metrics.failed_before_clean(["collision"] * 3))
  assert metrics.failed_before_clean(["collision"] * 3, if_none=3) == 3


def test_shares():
  assert metrics.clean_after_first(_SEQ) == pytest.approx(2 / 3)
  assert np.isnan(metrics.clean_after_first(["fall", "short"]))
  assert np.isnan(metrics.clean_after_first(["fall", "clean"]))   # nothing after it
  assert metrics.clean_share(_SEQ) == pytest.approx(0.5)
  assert metrics.clean_last(_SEQ, 2) == 1.0
  assert np.isnan(metrics.clean_share([]))


def test_moving_signal_count():
  counts = metrics.moving_signal_count([0, 1, 0, -1, 0, 0, 0, 0, 0, 1], window=3)
  assert counts.tolist() == [0, 1, 1, 2, 1, 1, 0, 0, 0, 1]


def test_the_moving_clean_share_and_the_trials_to_reach_a_rate():
  outcomes = ["collision"] * 3 + ["clean"] * 7 + ["short"] + ["clean"] * 9
  share = metrics.moving_clean(outcomes, 10)
  assert share[0] == 0.0 and share[3] == 0.25        # partial windows at the start
  assert share[9] == 0.7 and share[19] == 0.9
  assert metrics.trials_to_rate(outcomes, 0.9, 10) == 13   # trials 4-13: 9 of 10 clean
  assert metrics.trials_to_rate(outcomes, 1.0, 10) is None
  assert metrics.trials_to_rate(outcomes[:5], 0.1, 10) is None   # no full window
