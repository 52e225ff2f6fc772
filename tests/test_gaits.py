"""Gaits: the paper's frequencies, lags and the `gait` observation."""

import numpy as np
import pytest

from stepover_suite.common import gaits


def test_paper_gait_durations():
  fast, slow = gaits.GAITS["fast"], gaits.GAITS["slow"]
  assert fast.swing_duration == pytest.approx(0.28, abs=1e-3)
  assert fast.stance_duration == pytest.approx(0.84, abs=1e-3)
  assert slow.swing_duration == pytest.approx(0.32, abs=1e-3)
  assert slow.stance_duration == pytest.approx(0.96, abs=2e-3)
  # The paper's stated duty factor of its slow gait, with the slow gait's swing.
  d08 = gaits.GAITS["slow_d08"]
  assert d08.duty_factor == pytest.approx(0.8)
  assert d08.swing_duration == slow.swing_duration


def test_lags_follow_the_phase_relation():
  np.testing.assert_allclose(gaits.GAITS["default"].lags, [0.0, 0.5, 0.75, 0.25])


def test_observation_round_trip_and_errors():
  g = gaits.GAITS["slow"]
  assert gaits.Gait.from_observation(g.as_observation()).omega_swing == g.omega_swing
  with pytest.raises(ValueError, match="3 finite numbers"):
    gaits.Gait.from_observation([1.0, 2.0])
  with pytest.raises(ValueError, match="negative"):
    gaits.Gait("x", 10.0, -3.0)
  with pytest.raises(ValueError, match="Unknown gait"):
    gaits.get_gait("gallop")
