"""Trial schedules: the varied bars' draws and a trial's bar overrides."""

import numpy as np
import pytest

from stepover_suite.tasks import schedules


def test_varied_bars_draw_heights_depths_and_poles_in_their_ranges():
  sched = schedules.varied_bars(np.random.default_rng(0), 400)
  assert sched[0].reset_learner and sched[0].obstacle_height == 0
  bars = sched[1:]
  heights = np.array([t.obstacle_height for t in bars])
  depths = np.array([t.obstacle_depth for t in bars])
  assert heights.min() >= 0.003 and heights.max() <= 0.015
  assert depths.min() >= 0.002 and depths.max() <= 0.03
  poles = np.mean([t.shape == "pole" for t in bars])
  assert poles == pytest.approx(schedules.POLE_FRACTION, abs=0.06)
  assert sched == schedules.varied_bars(np.random.default_rng(0), 400)   # seeded


def test_a_trial_passes_its_bar_to_the_arena():
  assert schedules.Trial(0.5, 0.01).bar() == {"height": 0.01}
  t = schedules.Trial(0.5, 0.01, obstacle_depth=0.02, shape="pole")
  assert t.bar() == {"height": 0.01, "depth": 0.02, "shape": "pole"}
  with pytest.raises(ValueError, match="bar shape must be one of"):
    schedules.Trial(0.5, 0.01, shape="cone")
