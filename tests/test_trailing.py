"""The trailing legs' planner: its look-ahead, its measured travels, its parameters,
and its state."""

import numpy as np
import pandas as pd
import pytest

from stepover_suite.common import constants as names
from stepover_suite.controllers import params as params_lib
from stepover_suite.controllers import trailing


def test_the_planner_prefers_a_step_that_lands_inside_the_window():
  travels = {trailing.Swing.ORDINARY: 0.072, trailing.Swing.SHORT: 0.056}
  # From 7 cm a high swing misses the 1-6.5 cm window; a short step lands at 1.4 cm,
  # an ordinary one at -0.2 cm; two steps ahead nothing better.
  assert trailing._plan_value(0.07, 0.01, 0.065, travels, 1) == pytest.approx(0.004)
  assert trailing._plan_value(0.07, 0.01, 0.065, travels, 0) == pytest.approx(-0.005)
  # From 11 cm: ordinary to 3.8 cm (the window's centre) is best.
  assert trailing._plan_value(0.11, 0.01, 0.065, travels, 1) == pytest.approx(0.027)


def test_a_long_step_reaches_a_window_that_ordinary_and_short_steps_miss():
  # The right hind leg's travels after the fore legs' step-over, measured on tuning
  # seeds (ordinary 9.5 cm, short 7.7 cm), and its window in the estimate.
  two = {trailing.Swing.ORDINARY: 0.095, trailing.Swing.SHORT: 0.077}
  three = {**two, trailing.Swing.LONG: 0.115}
  # From 18.5 cm: ordinary to 9 cm and short to 10.8 cm both miss 2.5-8.5 cm; two short
  # steps reach 3.1 cm (0.6 cm inside); a long step lands at 7 cm (1.5 cm inside).
  assert trailing._plan_value(0.185, 0.025, 0.085, two, 2) == pytest.approx(0.006)
  assert trailing._plan_value(0.185, 0.025, 0.085, three, 2) == pytest.approx(0.015)


def test_a_steps_travel_is_credited_to_the_kind_of_that_step():
  ctrl = trailing.TrailingLegs()
  rh = names.LEGS.index("RH")
  ctrl.memory.remember(1.0)   # a bar far ahead
  prm = ctrl.params
  ctrl._measure_travel(rh, 0.0)            # a stance: decides a short step next
  ctrl._swing[rh] = trailing.Swing.SHORT
  ctrl._measure_travel(rh, 0.06)           # the next stance, 6 cm on
  rate = prm.travel_rate
  assert ctrl._travel[trailing.Swing.SHORT][rh] == pytest.approx(
      prm.short_travel + rate * (0.06 - prm.short_travel))
  assert ctrl._travel[trailing.Swing.ORDINARY][rh] == prm.ordinary_travel
  ctrl._measure_travel(rh, 0.15)           # an ordinary step of 9 cm
  assert ctrl._travel[trailing.Swing.ORDINARY][rh] == pytest.approx(
      prm.ordinary_travel + rate * (0.09 - prm.ordinary_travel))


@pytest.mark.parametrize("kwargs, match", [
    ({"windows": ((0.05, 0.01),) * 4}, "windows"),
    ({"windows": ((0.01, 0.05),) * 3}, "windows"),
    ({"short_mu": 0.0}, "short_mu"),
    ({"hind_hold": 1}, "hind_hold"),
    ({"short_travel": 0.09}, "short_travel"),
    ({"long_travel": 0.08}, "long_travel"),
    ({"long_mu": -1.0}, "long_mu"),
    ({"seen_tau": 0.0}, "seen_tau"),
    ({"forget_below": 1.0}, "forget_below"),
    ({"max_knee": 2.0}, "max_knee"),
])
def test_bad_crossing_params_are_refused(kwargs, match):
  with pytest.raises(ValueError, match=match):
    params_lib.CrossingParams(**kwargs)


def test_the_state_round_trips_and_refuses_a_missing_key():
  ctrl = trailing.TrailingLegs()
  ctrl.memory.remember(0.3)
  ctrl._measure_travel(2, 0.1)   # pylint: disable=protected-access
  state = ctrl.state_dict()
  other = trailing.TrailingLegs()
  other.load_state_dict(state)
  for key, value in other.state_dict().items():
    np.testing.assert_array_equal(value, state[key])
  del state["trailing_swing"]
  with pytest.raises(ValueError, match="missing \\['trailing_swing'\\]"):
    other.load_state_dict(state)


class _CPG:
  """The part of `cpg.CPG` that `_arm_high` uses."""

  class params:   # pylint: disable=invalid-name
    mu_nominal = 100.0

  def __init__(self):
    self.armed = {}

  def arm_swing(self, leg, mu, knee, carry=0.0, rate=1.0):
    self.armed[leg] = (mu, knee)


@pytest.mark.parametrize("height, strength, knee, mu", [
    (0.0088, 1.0, 3.0, 625.0),   # the bar the knees were chosen at (as remembered)
    (0.0080, 1.0, 3.0, 625.0),   # within the band around it: the same step
    (0.0044, 1.0, 2.0, 625.0),   # half as high: half the flexion above the ordinary
    (0.0132, 1.0, 4.0, 625.0),
    (0.05, 1.0, 5.0, 625.0),     # within max_knee
    (0.0088, 0.5, 2.0, 362.5),   # a fading memory: a lower, shorter step
])
def test_a_high_swing_scales_with_the_remembered_height_and_strength(height, strength,
                                                                     knee, mu):
  ctrl = trailing.TrailingLegs(params_lib.CrossingParams(seen_tau=1.0))
  rh = names.LEGS.index("RH")
  since = float(np.log(strength)) if strength < 1 else 0.0   # age −ln s at τ 1 s
  ctrl.memory.remember(0.3, height, time=since, stepped=strength == 1.0)
  ctrl.memory.pass_rf(1.0)
  cpg = _CPG()
  ctrl._arm_high(rh, 0.04, cpg)   # pylint: disable=protected-access
  assert cpg.armed[rh] == pytest.approx((mu, knee))


def test_a_forgotten_bar_gives_an_ordinary_step():
  ctrl = trailing.TrailingLegs(params_lib.CrossingParams(seen_tau=1.0))
  rh = names.LEGS.index("RH")
  ctrl.memory.remember(0.3, 0.01, time=-5.0, stepped=False)   # seen 5 τ ago
  ctrl.memory.pass_rf(1.0)
  cpg = _CPG()
  assert ctrl._decide(rh, 0.04, cpg) == trailing.Swing.ORDINARY   # pylint: disable=protected-access
  assert not cpg.armed and ctrl.memory.next_bar[rh] == 1


def test_with_fore_plans_seen_lf_steps_high_over_a_seen_bar_before_rfs_reflex():
  ctrl = trailing.TrailingLegs(params_lib.CrossingParams(seen_tau=1.0,
                                                         fore_plans_seen=True))
  lf, lh = names.LEGS.index("LF"), names.LEGS.index("LH")
  # Seen 5 τ ago: a bar RF had passed would be forgotten (strength 0.007).
  ctrl.memory.remember(0.3, 0.0088, time=-5.0, stepped=False)
  assert ctrl.memory.gap(lf, 0.27) == pytest.approx(0.03)
  assert ctrl.memory.gap(lh, 0.27) is None and not ctrl.crossing
  cpg = _CPG()
  assert ctrl._decide(lf, 0.03, cpg) == trailing.Swing.HIGH   # pylint: disable=protected-access
  assert cpg.armed[lf] == pytest.approx((625.0, 3.0))   # RF's approach: full strength
  ctrl.commit_bar()   # RF's reflex: a stepped bar, the crossing under way
  assert ctrl.crossing
  plain = trailing.TrailingLegs(params_lib.CrossingParams(seen_tau=1.0))
  plain.memory.remember(0.3, 0.0088, time=-5.0, stepped=False)
  assert plain.memory.gap(lf, 0.27) is None   # the default: LF waits for RF


def test_the_reflex_steps_over_the_seen_bar_near_rf_and_drops_the_others():
  ctrl = trailing.TrailingLegs()
  gap = ctrl.params.reflex_gap   # no sighting: the bar is this far ahead of RF's toe
  ctrl.memory.remember(gap + 0.01, 0.009, time=0.0, stepped=False)
  ctrl.commit_bar()
  assert ctrl.memory.stepped == [True] and ctrl.memory.heights == [0.009]
  assert ctrl.memory.bars == [pytest.approx(gap)] and ctrl.due
  other = trailing.TrailingLegs()
  other.memory.remember(0.5, 0.009, time=0.0, stepped=False)   # seen far ahead
  other.commit_bar()
  assert other.memory.bars == [pytest.approx(gap)] and other.memory.stepped == [True]


def _crossing_run(monkeypatch, compiled):
  """A fresh learner's first cross_random_psl_n6 trial: the controller's state, its leg
  rows, and how often the compiled quiet step answered."""
  from stepover_suite import controllers   # pylint: disable=import-outside-toplevel
  from stepover_suite import suite         # pylint: disable=import-outside-toplevel
  calls = {"quiet": 0, "python": 0}
  quiet = trailing._quiet_step

  def counted(*args):
    done = quiet(*args) if compiled else False
    calls["quiet" if done else "python"] += 1
    return done
  monkeypatch.setattr(trailing, "_quiet_step", counted)
  env = suite.load("stepover", "cross_random_psl_n6",
                   task_kwargs={"random": 7, "num_trials": 2})
  ctrl = controllers.make("crossing", env)
  for _ in range(2):   # the opening walk, then a learning trial
    if env.task.next_trial.reset_learner:
      ctrl.reset_learning()
    ts = env.reset()
    ctrl.begin_trial()
    while not ts.last():
      ts = env.step(ctrl.step(ts))
  return ctrl.state_dict(), ctrl.leg_records(), calls


def test_the_compiled_quiet_step_leaves_what_the_python_loop_leaves(monkeypatch):
  state, rows, calls = _crossing_run(monkeypatch, compiled=True)
  py_state, py_rows, py_calls = _crossing_run(monkeypatch, compiled=False)
  assert calls["quiet"] > 5 * calls["python"] > 0   # mostly compiled, sometimes not
  assert py_calls["quiet"] == 0
  assert len(rows) >= 3 and any(r["delta"] for r in rows)   # high swings, touches
  assert pd.DataFrame(rows).equals(pd.DataFrame(py_rows))   # NaNs where they were
  assert state.keys() == py_state.keys()
  for key, value in state.items():
    np.testing.assert_array_equal(value, py_state[key], err_msg=key)
