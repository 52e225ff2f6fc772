"""controllers.make and the CPG policy: built from specs, follows gait and cue."""

import numpy as np
import pytest

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.controllers import cpg as cpg_lib


@pytest.fixture(scope="module")
def env():
  return suite.load("stepover", "walk", task_kwargs={"random": 0})


def test_make_builds_from_specs_and_refuses_unknown_names(env):
  ctrl = controllers.make("cpg", env)
  assert ctrl.substeps == 8   # 8 ms control step, 1 ms CPG Euler step
  with pytest.raises(ValueError, match="Unknown controller 'sac'.*cpg"):
    controllers.make("sac", env)


def test_actions_are_within_the_action_spec(env):
  ctrl = controllers.make("cpg", env)
  spec = env.action_spec()
  ts = env.reset()
  ctrl.begin_trial()
  ctrl.cpg.set_mu(400.0)   # a huge amplitude must still be clipped to the spec
  for _ in range(300):
    action = ctrl.step(ts)
    assert np.all(action >= spec.minimum) and np.all(action <= spec.maximum)
    ts = env.step(action)


def test_policy_follows_the_gait_observation(env):
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  ctrl.step(ts)
  assert ctrl.cpg.gait.name == "default"
  env.task.set_gait("fast")
  ts = env.step(ctrl.step(ts))
  ctrl.step(ts)
  assert ctrl.cpg.gait.name == "fast"
  env.task.set_gait("default")


def test_cue_arms_the_reflex_once_per_trial(env):
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  obs = dict(ts.observation)
  obs["stepover_cue"] = np.ones(1)
  ctrl.step(ts._replace(observation=obs))
  assert ctrl.cpg.reflex_state in (cpg_lib.SWING_ARMED, cpg_lib.SWING_ACTIVE)
  ctrl.begin_trial()
  assert ctrl.cpg.reflex_state == cpg_lib.SWING_IDLE


def test_missing_observations_are_refused(env):
  spec = dict(env.observation_spec())
  del spec["gait"]
  with pytest.raises(ValueError, match="lacks the observations"):
    controllers.CPGPolicy(spec, env.action_spec(), env.control_timestep())
