"""The four-leg controller: observation-only, the memory committed by the fore legs'
stepping, the pause, the planner, and its state saved as .npz."""

import glob
import json
import os

import numpy as np
import pytest

from stepover_suite.common import constants as names
from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.controllers import cpg as cpg_lib
from stepover_suite.controllers import heading as heading_lib
from stepover_suite.controllers import params as params_lib
from stepover_suite.controllers import trailing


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
  assert ctrl.trailing._sighted   # pylint: disable=protected-access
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
    was = ctrl.trailing._due   # pylint: disable=protected-access
    while not ts.last():
      ts = env.step(ctrl.step(ts))
      due = ctrl.trailing._due   # pylint: disable=protected-access
      assert due == ctrl.memory.any_pending(trailing.TRAILING)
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
    assert {"memory_bars", "odometry", "w", "trailing_swing"} <= set(data.files)


def test_a_state_saved_with_other_crossing_params_is_refused(tmp_path):
  env = _env()
  ctrl = controllers.make("crossing", env)
  path = str(tmp_path / "crossing.npz")
  ctrl.save(path)
  other = controllers.make("crossing", env,
                           crossing_params=params_lib.CrossingParams(fore_mu=600.0))
  with pytest.raises(ValueError, match="other CrossingParams: \\[.fore_mu.\\]"):
    other.load(path)
  # A batch's `initial_state` takes the learned arrays and keeps its own params.
  ctrl.lead.w[:] = 0.25
  other.load_state_dict(ctrl.state_dict(), path, check_crossing_params=False)
  np.testing.assert_array_equal(other.lead.w, ctrl.lead.w)
  assert other.trailing.params.fore_mu == 600.0


def test_a_state_saved_before_a_crossing_param_existed_loads_with_its_default(
    tmp_path):
  env = _env()
  ctrl = controllers.make("crossing", env)
  state = ctrl.state_dict()
  saved = json.loads(str(state["trailing_params_json"]))
  del saved["rearm_alpha"]   # as saved before the option was added
  state["trailing_params_json"] = np.array(json.dumps(saved, sort_keys=True))
  path = str(tmp_path / "old.npz")
  np.savez(path, **state)
  controllers.make("crossing", env).load(path)
  # With the option set otherwise than its default, the old state is refused.
  other = controllers.make("crossing", env, crossing_params=params_lib.CrossingParams(
      rearm_alpha=0.5))
  with pytest.raises(ValueError, match="other CrossingParams: \\[.rearm_alpha.\\]"):
    other.load(path)


def test_the_committed_four_leg_reports_learners_load():
  root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
  paths = sorted(glob.glob(os.path.join(root, "docs", "results", "four_legs",
                                        "cross_random_psl_n*", "states", "*.npz")))
  assert len(paths) == 6
  env = _env()
  for path in paths:
    ctrl = controllers.make("crossing", env)
    ctrl.load(path)
    assert np.any(ctrl.lead.w != 0.0)   # a trained W


def test_rearm_weights_keeps_one_w_per_approach_context():
  env = suite.load("stepover", "course", task_kwargs={"random": 5, "num_trials": 4,
                                                      "time_limit": 60.0})
  ctrl = controllers.make("crossing", env, crossing_params=params_lib.CrossingParams(
      rearm_weights=True))
  ctrl.reset_learning()
  first = later = None   # each context's W as it was last set aside
  swaps = 0
  for _ in range(4):
    ts = env.reset()
    ctrl.begin_trial()
    if first is not None:   # the first bar's W is back, the re-armed one set aside
      np.testing.assert_array_equal(ctrl.lead.w, first)
    if later is not None:
      held = ctrl._w_other   # pylint: disable=protected-access
      np.testing.assert_array_equal(held, later)
    while not ts.last():
      was = ctrl._rearmed   # pylint: disable=protected-access
      ts = env.step(ctrl.step(ts))
      if ctrl._rearmed and not was:   # pylint: disable=protected-access
        swaps += 1
        if later is not None:   # the re-armed approaches' W is back
          np.testing.assert_array_equal(ctrl.lead.w, later)
        first = ctrl._w_other.copy()   # pylint: disable=protected-access
    if ctrl._rearmed:   # pylint: disable=protected-access
      later = ctrl.lead.w.copy()
    else:
      first = ctrl.lead.w.copy()
  assert swaps >= 2
  assert later is not None and np.any(first != later)   # the contexts learned apart


def test_rearm_alpha_scales_the_step_of_the_approaches_after_a_rearm_only():
  env = suite.load("stepover", "course", task_kwargs={"random": 5, "num_trials": 3,
                                                      "time_limit": 60.0})
  ctrl = controllers.make("crossing", env, crossing_params=params_lib.CrossingParams(
      rearm_alpha=0.3))
  ctrl.reset_learning()
  scales = []
  for _ in range(3):
    ts = env.reset()
    ctrl.begin_trial()
    scales.append([ctrl.lead._alpha_scale])   # pylint: disable=protected-access
    while not ts.last():
      ts = env.step(ctrl.step(ts))
      if ctrl.lead._alpha_scale != scales[-1][-1]:   # pylint: disable=protected-access
        scales[-1].append(ctrl.lead._alpha_scale)   # pylint: disable=protected-access
  assert all(s[0] == 1.0 for s in scales)   # each course's first bar: α_STM
  assert any(s == [1.0, 0.3] for s in scales[1:])   # the later bars: 0.3 α_STM
  with pytest.raises(ValueError, match="rearm_alpha must be > 0"):
    params_lib.CrossingParams(rearm_alpha=0.0)


@pytest.mark.parametrize("heading_frame", [False, True])
def test_the_compiled_sensing_and_steering_equal_the_parts_own_methods(heading_frame):
  # A trial with a pause and steering (not held while a seen bar is ahead: RF's reflex
  # alone holds it): the controller's one compiled call leaves the arrays that the
  # trailing legs', the heading's and the CPG's methods leave (the odometry given
  # this step's ψ), and the clock keeps the pause's odometric travel.
  env = suite.load("stepover", "memory_removed", task_kwargs={
      "random": 3, "num_trials": 2, "base_distance": 0.6, "pause": 0.5,
      "pause_from": 0})
  cp = params_lib.CrossingParams(steer_in_sight=True, heading_frame=heading_frame)
  ctrl = controllers.make("crossing", env, crossing_params=cp)
  twin = trailing.TrailingLegs(cp, touch_threshold=ctrl.params.touch_threshold,
                               settle_window=ctrl.params.settle_window,
                               control_timestep=env.control_timestep())
  heading = heading_lib.Heading(cp.steer_gain, cp.steer_max, env.control_timestep())
  ctrl.reset_learning()
  paused = steered = held = 0
  pause_x = []   # x̂ at the pause's first step and at the first step after it
  for _ in range(2):   # the opening walk, then a trial with the pause
    ts = env.reset()
    ctrl.begin_trial()
    twin.begin_trial()
    heading.begin_trial()
    gains, was_moving = ctrl.cpg.hip_gains, True
    while not ts.last():
      obs = ts.observation
      moving = not obs[names.OBS_PAUSE][0] > 0.5
      paused += not moving
      reflex = ctrl.cpg.reflex_state != cpg_lib.SWING_IDLE
      held += reflex and not ctrl.trailing.due
      heading.sense(obs[names.OBS_GYRO])
      twin.sense(obs, moving, heading.psi)
      side = heading.side_gains(reflex or ctrl.trailing.due)
      if side is not None:
        gains = np.array([side[0], side[1], side[0], side[1]])
        steered += side[0] != 1.0
      ts = env.step(ctrl.step(ts))
      if moving != was_moving:
        pause_x.append(ctrl.odometry.x)
      was_moving = moving
      for ours, theirs in zip(ctrl.trailing.arrays, twin.arrays):
        np.testing.assert_array_equal(ours, theirs)
      np.testing.assert_array_equal(ctrl.heading.array, heading.array)
      np.testing.assert_array_equal(ctrl.cpg.hip_gains, gains)
  assert paused > 10 and steered > 10 and held > 10
  assert len(pause_x) == 2
  assert ctrl.leg_records()[0]["pause_odometry_m"] == pause_x[1] - pause_x[0]
