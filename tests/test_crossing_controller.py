"""The four-leg controller: observation-only, the memory committed by the fore legs'
stepping, the pause, the planner, and its state saved as .npz."""

import numpy as np
import pytest

from stepover_suite.common import constants as names
from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.controllers import crossing


def _env(**kwargs):
  return suite.load("stepover", "cross_single_ap",
                    task_kwargs=dict({"random": 11, "num_trials": 2,
                                      "base_distance": 0.4}, **kwargs))


def test_it_needs_a_four_leg_task():
  env = suite.load("stepover", "single_ap", task_kwargs={"random": 0})
  with pytest.raises(ValueError, match="pause"):
    controllers.make("crossing", env)


def test_the_memory_is_committed_when_the_reflex_swing_begins_near_the_bar():
  env = _env()
  ctrl = controllers.make("crossing", env)
  ctrl.reset_learning()
  ts = env.reset()
  ctrl.begin_trial()
  while not ts.last():
    ts = env.step(ctrl.step(ts))
  ts = env.reset()
  ctrl.begin_trial()
  error = None
  while not ts.last():
    ts = env.step(ctrl.step(ts))
    if ctrl.memory.bars and error is None:
      bar = env.task.arena.obstacle["x"]
      rf_toe = env.task.walker.toe_x(env.physics, names.RIGHT_FORE_INDEX)
      # Remembered gap from RF's toe against the simulator's, at the commit.
      error = (ctrl.memory.bars[0] - ctrl.odometry.toe_world(1)) - (bar - rf_toe)
  assert len(ctrl.memory.bars) == 1
  assert ctrl._sighted   # pylint: disable=protected-access
  assert abs(error) < 0.01


def test_the_kept_pending_answer_is_the_memorys_at_every_step():
  env = suite.load("stepover", "course", task_kwargs={"random": 5, "num_trials": 2,
                                                      "time_limit": 60.0})
  ctrl = controllers.make("crossing", env)
  ctrl.reset_learning()
  checked = changes = 0
  for _ in range(2):
    ts = env.reset()
    ctrl.begin_trial()
    was = ctrl._due   # pylint: disable=protected-access
    while not ts.last():
      ts = env.step(ctrl.step(ts))
      due = ctrl._due   # pylint: disable=protected-access
      assert due == ctrl.memory.any_pending(crossing.TRAILING)
      checked += 1
      changes += due != was
      was = due
  assert checked > 1000 and changes >= 2   # bars remembered, then crossed


def test_a_pause_holds_the_targets_and_stops_the_cpg():
  env = _env()
  ctrl = controllers.make("crossing", env)
  ts = env.reset()
  ctrl.begin_trial()
  for _ in range(100):
    action = ctrl.step(ts)
    ts = env.step(action)
  obs = dict(ts.observation)
  obs[names.OBS_PAUSE] = np.ones(1)
  paused = ts._replace(observation=obs)
  t = ctrl.cpg.time
  for _ in range(20):
    np.testing.assert_array_equal(ctrl.step(paused), action)
  assert ctrl.cpg.time == t
  assert ctrl.step(ts) is not None and ctrl.cpg.time > t


def test_the_planner_prefers_a_step_that_lands_inside_the_window():
  travels = {crossing.Swing.ORDINARY: 0.072, crossing.Swing.SHORT: 0.056}
  # From 7 cm a high swing misses the 1-6.5 cm window; a short step lands at 1.4 cm,
  # an ordinary one at -0.2 cm; two steps ahead nothing better.
  assert crossing._plan_value(0.07, 0.01, 0.065, travels, 1) == pytest.approx(0.004)
  assert crossing._plan_value(0.07, 0.01, 0.065, travels, 0) == pytest.approx(-0.005)
  # From 11 cm: ordinary to 3.8 cm (the window's centre) is best.
  assert crossing._plan_value(0.11, 0.01, 0.065, travels, 1) == pytest.approx(0.027)


def test_a_long_step_reaches_a_window_that_ordinary_and_short_steps_miss():
  # The right hind leg's travels after the fore legs' step-over, measured on tuning
  # seeds (ordinary 9.5 cm, short 7.7 cm), and its window in the estimate.
  two = {crossing.Swing.ORDINARY: 0.095, crossing.Swing.SHORT: 0.077}
  three = {**two, crossing.Swing.LONG: 0.115}
  # From 18.5 cm: ordinary to 9 cm and short to 10.8 cm both miss 2.5-8.5 cm; two short
  # steps reach 3.1 cm (0.6 cm inside); a long step lands at 7 cm (1.5 cm inside).
  assert crossing._plan_value(0.185, 0.025, 0.085, two, 2) == pytest.approx(0.006)
  assert crossing._plan_value(0.185, 0.025, 0.085, three, 2) == pytest.approx(0.015)


def test_a_high_swings_touch_moves_its_window_edge_past_the_gap():
  env = _env()
  prm = crossing.CrossingParams(window_step=0.003, window_relax=0.5, min_window=0.02)
  ctrl = controllers.make("crossing", env, crossing_params=prm)
  rh = names.LEGS.index("RH")
  low, high = prm.windows[rh]   # 2.5-10 cm
  ctrl._learn_window(rh, +1, 0.08)    # too far from 8 cm: the high edge to 7.7 cm
  assert tuple(ctrl.window[rh]) == pytest.approx((low, 0.077))
  ctrl._learn_window(rh, +1, 0.095)   # from beyond the edge (a forced swing): kept
  assert ctrl.window[rh, 1] == pytest.approx(0.077)
  ctrl._learn_window(rh, -1, 0.06)    # too close from 6 cm: kept 2 cm wide
  assert tuple(ctrl.window[rh]) == pytest.approx((0.057, 0.077))
  ctrl._relax_window(rh)              # half way back to the given window
  assert tuple(ctrl.window[rh]) == pytest.approx(((0.057 + low) / 2, (0.077 + high) / 2))
  other = names.LEGS.index("LH")
  assert tuple(ctrl.window[other]) == pytest.approx(prm.windows[other])
  ctrl.reset_learning()
  np.testing.assert_allclose(ctrl.window, np.array(prm.windows))


def test_a_steps_travel_is_credited_to_the_kind_of_that_step():
  env = _env()
  ctrl = controllers.make("crossing", env)
  ctrl.begin_trial()
  rh = names.LEGS.index("RH")
  ctrl.memory.remember(1.0)   # a bar far ahead
  prm = ctrl.crossing_params
  ctrl._measure_travel(rh, 0.0)            # a stance: decides a short step next
  ctrl._swing[rh] = crossing.Swing.SHORT
  ctrl._measure_travel(rh, 0.06)           # the next stance, 6 cm on
  rate = prm.travel_rate
  assert ctrl._travel[crossing.Swing.SHORT][rh] == pytest.approx(
      prm.short_travel + rate * (0.06 - prm.short_travel))
  assert ctrl._travel[crossing.Swing.ORDINARY][rh] == prm.ordinary_travel
  ctrl._measure_travel(rh, 0.15)           # an ordinary step of 9 cm
  assert ctrl._travel[crossing.Swing.ORDINARY][rh] == pytest.approx(
      prm.ordinary_travel + rate * (0.09 - prm.ordinary_travel))


def test_state_round_trip_gives_identical_actions(tmp_path):
  env = _env()
  ctrl = controllers.make("crossing", env)
  steps = []
  ts = env.reset()
  ctrl.begin_trial()
  while not ts.last() and len(steps) < 1200:
    steps.append(ts)
    ts = env.step(ctrl.step(ts))
  path = str(tmp_path / "crossing.npz")
  ctrl.save(path)
  later = []
  for _ in range(200):
    steps.append(ts)
    action = ctrl.step(ts)
    later.append(action)
    ts = env.step(action)
  other = controllers.make("crossing", env)
  other.load(path)
  for ts_k, action in zip(steps[-200:], later):
    np.testing.assert_array_equal(other.step(ts_k), action)
  with np.load(path, allow_pickle=False) as data:
    assert "memory_bias" in data.files and "odometry" in data.files


def test_a_state_saved_with_other_crossing_params_is_refused(tmp_path):
  env = _env()
  ctrl = controllers.make("crossing", env)
  path = str(tmp_path / "crossing.npz")
  ctrl.save(path)
  other = controllers.make("crossing", env,
                           crossing_params=crossing.CrossingParams(bias_step=0.005))
  with pytest.raises(ValueError, match="other CrossingParams: \\[.bias_step.\\]"):
    other.load(path)


@pytest.mark.parametrize("kwargs, match", [
    ({"windows": ((0.05, 0.01),) * 4}, "windows"),
    ({"windows": ((0.01, 0.05),) * 3}, "windows"),
    ({"short_mu": 0.0}, "short_mu"),
    ({"hind_hold": 1}, "hind_hold"),
    ({"short_travel": 0.09}, "short_travel"),
    ({"long_travel": 0.08}, "long_travel"),
    ({"long_mu": -1.0}, "long_mu"),
    ({"window_relax": 1.5}, "window_relax"),
    ({"min_window": 0.05}, "narrower than min_window"),
])
def test_bad_crossing_params_are_refused(kwargs, match):
  with pytest.raises(ValueError, match=match):
    crossing.CrossingParams(**kwargs)
