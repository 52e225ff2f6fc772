"""The lift-off rule every task judges its paws by."""

import numpy as np

from stepover_suite.common import records

from stepover_suite.tasks import paws

E = paws.PawEvent


def _paw(standing=True):
  p = np.zeros(paws.STATE_SIZE)
  paws.reset_state(p, standing, 0.0, 0.0)
  return p


def test_an_unloaded_paw_lifts_off_once_it_rises_past_the_lift_height():
  p = _paw()
  assert paws.paw_event(p, False, 0.001, 0.0, 0.2) == E.NONE   # rocked off the floor
  assert paws.paw_event(p, False, 0.002, 0.0, 0.21) == E.NONE
  assert paws.paw_event(p, False, 0.004, 0.0, 0.22) == E.LIFTOFF
  assert p[paws.AIR_T] == 0.2   # the lift-off is dated from leaving the floor
  assert paws.paw_event(p, True, 0.0, 0.0, 0.5) == E.TOUCHDOWN


def test_travel_forward_also_lifts_off_and_a_load_cancels_the_airborne_moment():
  p = _paw()
  paws.paw_event(p, False, 0.001, 0.10, 0.2)
  assert paws.paw_event(p, True, 0.0, 0.105, 0.21) == E.NONE     # loaded again
  assert p[paws.HAS_AIR] == 0.0
  paws.paw_event(p, False, 0.001, 0.20, 0.3)
  assert paws.paw_event(p, False, 0.001, 0.2 + paws.SWING_TRAVEL, 0.31) == E.LIFTOFF


def test_leaving_the_floor_soon_after_a_touchdown_is_a_bounce():
  p = _paw(standing=False)
  assert paws.paw_event(p, True, 0.0, 0.0, 1.0) == E.TOUCHDOWN
  assert paws.paw_event(p, False, 0.01, 0.0, 1.0 + paws.MIN_STANCE / 2) == E.BOUNCE
  assert paws.paw_event(p, True, 0.0, 0.0, 2.0) == E.TOUCHDOWN
  paws.paw_event(p, True, 0.0, 0.0, 2.05)   # standing on it
  assert paws.paw_event(p, False, 0.01, 0.0, 2.0 + paws.MIN_STANCE) == E.LIFTOFF


def test_heights_at_or_below_the_floor_never_lift_off():
  p = _paw()
  for t in range(10):
    assert paws.paw_event(p, False, paws.AIR_HEIGHT, 1.0 + t, float(t)) == E.NONE


def test_a_legs_outcome_at_a_bar():
  assert paws.leg_outcome(True, True) == records.Outcome.COLLISION
  assert paws.leg_outcome(False, True) == records.Outcome.CLEAN
  assert paws.leg_outcome(False, False) == records.Outcome.SHORT


def test_on_rough_ground_a_loaded_paw_stands_on_the_ground_under_it():
  from stepover_suite import suite   # pylint: disable=import-outside-toplevel
  from stepover_suite import controllers   # pylint: disable=import-outside-toplevel
  env = suite.load("stepover", "rough_random_psl_n6", task_kwargs={
      "random": 2, "terrain": {"roughness_m": 0.003}})
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  walker, arena, physics = env.task.walker, env.task.arena, env.physics
  heights, under = [], []
  for _ in range(1200):   # 12 s: the robot walks onto the rough part
    ts = env.step(ctrl.step(ts))
    for leg in range(4):
      x, y = walker.paw_xy(physics, leg)
      if walker.sole_load(physics, leg) > 0.05 and x > 0.5:
        heights.append(walker.paw_height(physics, leg))
        under.append(arena.ground_height(x, y))
  heights, under = np.array(heights), np.array(under)
  assert len(heights) > 100 and np.std(under) > 0.001   # rough where it stood
  # Its lowest corner within 2 mm of the ground under its centre (the paw tilts over
  # the ground's slope), not of the mean plane z = 0.
  assert np.percentile(np.abs(heights - under), 90) < 0.002
  assert np.percentile(np.abs(heights), 90) > 0.002
