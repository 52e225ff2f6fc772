"""The suite's environment: fused substeps give exactly composer's trials."""

import numpy as np
import pandas as pd

from stepover_suite import controllers
from stepover_suite.runner import experiment
from stepover_suite import suite


def _run(fuse):
  env = suite.load("stepover", "single_ap", task_kwargs={
      "random": 5, "num_trials": 2, "base_distance": 0.3},
                   environment_kwargs={"fuse_substeps": fuse})
  ctrl = controllers.make("learning", env)
  trials, strides = experiment.run_trials(env, ctrl)
  return env, pd.DataFrame(trials).drop(columns="wall_time_s"), pd.DataFrame(strides)


def test_fused_substeps_give_composers_trials():
  fused_env, fused, fused_strides = _run(True)
  plain_env, plain, plain_strides = _run(False)
  assert fused_env.fuses_substeps and not plain_env.fuses_substeps
  pd.testing.assert_frame_equal(fused, plain)   # noise on: the random draws agree too
  pd.testing.assert_frame_equal(fused_strides, plain_strides)


def test_a_substep_hook_gets_every_substep():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0, "distance": 0.2})
  calls = []
  ts = env.reset()
  assert env.fuses_substeps
  env.add_extra_hook("after_substep", lambda physics, random_state: calls.append(1))
  assert not env.fuses_substeps   # at once, not only from the next reset
  ctrl = controllers.make("cpg", env)
  ctrl.begin_trial()
  for _ in range(10):
    ts = env.step(ctrl.step(ts))
  assert len(calls) == 10 * round(env.control_timestep() / env.physics.timestep())


def test_fused_observations_equal_composers_step_by_step():
  """Every observation (values, dtypes, order, noise draws) and sensordata agree."""
  envs = [suite.load("stepover", "single_ap", task_kwargs={
      "random": 3, "num_trials": 1, "base_distance": 0.3},
                     environment_kwargs={"fuse_substeps": fuse}) for fuse in (True, False)]
  steps = [env.reset() for env in envs]
  ctrl = controllers.make("cpg", envs[0])
  ctrl.begin_trial()
  for _ in range(300):
    action = ctrl.step(steps[0])
    steps = [env.step(action) for env in envs]
    fused, plain = (ts.observation for ts in steps)
    assert list(fused) == list(plain)
    for name in plain:
      assert fused[name].dtype == plain[name].dtype, name
      np.testing.assert_array_equal(fused[name], plain[name], err_msg=name)
    np.testing.assert_array_equal(envs[0].physics.data.sensordata,
                                  envs[1].physics.data.sensordata)
    assert steps[0].step_type == steps[1].step_type


def test_a_new_mujoco_warning_in_a_fused_step_is_a_physics_error():
  import mujoco  # pylint: disable=g-import-not-at-top
  import pytest  # pylint: disable=g-import-not-at-top
  from dm_control.rl import control  # pylint: disable=g-import-not-at-top
  env = suite.load("stepover", "walk", task_kwargs={"random": 0})
  env.reset()
  stand = env.physics.data.ctrl.copy()
  env.step(stand)
  env.physics.data.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)].number += 1
  with pytest.raises(control.PhysicsError, match="BADQACC"):
    env.step(stand)
