"""The four-leg tasks' compiled paw judge agrees with the rules it compiles."""

import numpy as np

from stepover_suite.common import constants as names
from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.tasks import paws
from stepover_suite.tasks import legs as legs_lib

QUICK = {"num_trials": 2, "base_distance": 0.4, "time_limit": 40.0}


def _crossing(task="cross_single_ap", random=3, controller="crossing", **kwargs):
  env = suite.load("stepover", task, task_kwargs=dict(QUICK, random=random, **kwargs))
  ctrl = controllers.make(controller, env)
  ctrl.reset_learning()
  ts = env.reset()   # the opening walk
  ctrl.begin_trial()
  while not ts.last():
    ts = env.step(ctrl.step(ts))
  return env, ctrl


def _rough_trial(task, leg):
  """A learning trial of `task` on rough ground after the opening walk, begun: (env,
  controller, first timestep, a `paws.PawTracker` of paw `leg` on its ground)."""
  env, ctrl = _crossing(task=task, terrain={"roughness_m": 0.002})
  ts = env.reset()
  ctrl.begin_trial()
  return env, ctrl, ts, paws.PawTracker(env.task.walker, leg, env.task.arena)


def test_the_judges_paws_lift_off_and_touch_down_as_paw_trackers_do():
  env, ctrl = _crossing()
  ts = env.reset()
  ctrl.begin_trial()
  judge, physics, walker = env.task._legs, env.physics, env.task.walker
  trackers, events, compared = None, 0, 0
  while not ts.last():
    ts = env.step(ctrl.step(ts))
    active = judge._flags[0] > 0
    if active and trackers is None:   # the judge started its paws afresh this step
      trackers = [paws.PawTracker(walker, leg) for leg in range(len(names.LEGS))]
      for tracker in trackers:
        tracker.reset(physics, standing=None)
    elif not active:
      trackers = None
    if trackers is None:
      continue
    for leg, tracker in enumerate(trackers):
      if compared:   # (reset and first update happen in the same step)
        events += tracker.update() in (paws.PawEvent.LIFTOFF, paws.PawEvent.TOUCHDOWN)
      assert judge.standing(leg) == tracker.standing
      if not tracker.standing and tracker.air_start is not None:
        assert judge.paws[leg, legs_lib._AIR_TOE] == tracker.air_start[1]
    compared += 1
  assert compared > 100 and events >= 8   # several strides of all four paws compared


def test_the_judge_tracks_the_stride_paw_as_its_own_paw_tracker_would():
  # A four-leg task's strides come from LF's lift-offs, which its paw judge tracks in
  # its compiled step: a separate PawTracker of LF, on rough ground (the heights from
  # the ground under the paw), gives the same events, at the same times and places;
  # and the toes the judge leaves are Quadruped.toe_x's.
  env, ctrl, ts, tracker = _rough_trial("cross_random_psl_n6", names.LEFT_FORE_INDEX)
  task, physics, walker = env.task, env.physics, env.task.walker
  tracker.reset(physics, standing=None)
  original, events = task._stride_event, []

  def stride_event():
    event = original()
    events.append((event, tracker.update()))
    assert (task._lf.standing, task._lf.air_start) == (tracker.standing,
                                                      tracker.air_start)
    assert [task._legs.toe(leg) for leg in range(4)] == [
        walker.toe_x(physics, leg) for leg in range(4)]
    return event
  task._stride_event = stride_event
  while not ts.last():
    ts = env.step(ctrl.step(ts))
  assert all(a == b for a, b in events)
  lift_offs = sum(a == paws.PawEvent.LIFTOFF for a, _ in events)
  # Each lift-off closes a stride (the first opens one, unless LF left the floor at
  # the reset).
  assert lift_offs >= 8 and len(task.stride_records()) in (lift_offs - 1, lift_offs)


def test_the_judge_tracks_the_reflex_paw_as_its_own_paw_tracker_would():
  # RF's reflex swing (its lift-off after the cue, then its touchdown) comes from the
  # judge's compiled step on the task's RF tracker's state row: a separate PawTracker
  # of RF, reset with it at each cue, gives the same events on rough ground.
  env, ctrl, ts, tracker = _rough_trial("course", names.RIGHT_FORE_INDEX)
  task = env.task
  original, reset, events = task._reflex_event, task._rf.reset, []

  def reflex_event():
    event = original()
    events.append((event, tracker.update()))
    assert tracker.state.tolist() == task._rf.state.tolist()
    return event

  def reset_both(physics, standing=True):
    reset(physics, standing)
    tracker.reset(physics, standing)
  task._reflex_event, task._rf.reset = reflex_event, reset_both
  while not ts.last():
    ts = env.step(ctrl.step(ts))
  assert all(a == b for a, b in events)
  kinds = [a for a, _ in events]
  # A reflex swing at two bars at least: each a lift-off, then a touchdown.
  assert kinds.count(paws.PawEvent.LIFTOFF) >= 2
  assert kinds.count(paws.PawEvent.TOUCHDOWN) >= 2


def _outline_low_by_sampling(physics, geom, x0, x1, n=20001):
  """The box's x-z outline's lowest z over [x0, x1], from points along its edges."""
  xpos, xmat = physics.data.geom_xpos[geom], physics.data.geom_xmat[geom].reshape(3, 3)
  h = physics.model.geom_size[geom]
  corners = [xpos + xmat @ np.array([sx * h[0], 0.0, sz * h[2]])
             for sx, sz in ((-1, -1), (-1, 1), (1, 1), (1, -1))]
  best = np.inf
  t = np.linspace(0.0, 1.0, n)[:, None]
  for a, b in zip(corners, corners[1:] + corners[:1]):
    pts = a[[0, 2]] + t * (b[[0, 2]] - a[[0, 2]])
    inside = (pts[:, 0] >= x0) & (pts[:, 0] <= x1)
    if inside.any():
      best = min(best, pts[inside, 1].min())
  return best


def test_the_compiled_paw_outline_is_lowest_where_sampling_finds_it():
  env = suite.walk(random=0)
  env.reset()
  physics, walker = env.physics, env.task.walker
  views = walker.indices(physics)
  rng = np.random.default_rng(2)
  for _ in range(40):
    physics.data.qpos[views.hip_qpos] = rng.uniform(-0.8, 0.8, 4)
    physics.data.qpos[views.knee_qpos] = rng.uniform(-0.8, 0.8, 4)
    physics.forward()
    for leg in range(len(names.LEGS)):
      toe = walker.toe_x(physics, leg)
      x0 = toe - rng.uniform(0.0, 0.03)
      x1 = x0 + rng.uniform(0.001, 0.02)
      low = walker.paw_height_over(physics, leg, x0, x1)
      sampled = _outline_low_by_sampling(physics, views.paw_geom_list[leg], x0, x1)
      if np.isfinite(sampled):
        assert abs(low - sampled) < 1e-5
      else:
        assert low == np.inf
  far = walker.toe_x(physics, 0) + 1.0
  assert walker.paw_height_over(physics, 0, far, far + 0.1) == np.inf


def test_every_contact_of_a_limb_with_a_bar_comes_when_the_judge_says_to_look():
  # The one-leg learner walks the trailing legs into the bar: many limb contacts.
  env, ctrl = _crossing(controller="learning", random=3)
  ts = env.reset()
  ctrl.begin_trial()
  task, physics = env.task, env.physics
  judge = task._legs
  geom_bar, geom_leg = task._geom_bar, task._geom_leg
  seen, unflagged = 0, 0
  original = judge.step

  def step(*args, **kwargs):
    mask = original(*args, **kwargs)
    step.mask = mask
    return mask
  judge.step = step
  while not ts.last():
    ts = env.step(ctrl.step(ts))
    g = physics.data.contact.geom
    touching = [(a, b) for a, b in g if (geom_bar[a] >= 0 and geom_leg[b] >= 0)
                or (geom_bar[b] >= 0 and geom_leg[a] >= 0)]
    if touching:
      seen += 1
      unflagged += not step.mask & legs_lib.NEAR_BIT
  assert seen > 10
  assert unflagged == 0
  outcomes = {r["leg"]: r["outcome"] for r in task.leg_records()}
  assert "collision" in outcomes.values()


def test_bounding_spheres_reach_a_bar_only_near_it():
  # A limb centred 1 cm over a 2 cm bar with a 1.5 cm reach touches; 3 cm over, not.
  xpos = np.zeros((2, 3))
  limbs = np.array([[1.0, 0.015]])
  bar = np.array([[0.0], [0.02], [-0.15], [0.15], [0.02]])   # x, far, y lo, y hi, top
  xpos[1] = [0.01, 0.0, 0.03]
  assert legs_lib._may_touch(xpos, limbs, bar, 0)
  xpos[1] = [0.01, 0.0, 0.05]
  assert not legs_lib._may_touch(xpos, limbs, bar, 0)
  xpos[1] = [-0.03, 0.0, 0.01]   # 3 cm before its near face
  assert not legs_lib._may_touch(xpos, limbs, bar, 0)

