"""suite.load, the registry and its errors (as dm_control.suite)."""

import pytest
from dm_control import composer

from stepover_suite.common import timing
from stepover_suite import suite


def test_registry_lists_walk():
  assert ("stepover", "walk") in suite.ALL_TASKS
  assert "walk" in suite.TASKS_BY_DOMAIN["stepover"]
  assert "walk" in suite.TASKS.tagged("paper")


def test_load_returns_a_composer_environment():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0})
  assert isinstance(env, composer.Environment)
  assert env.control_timestep() == pytest.approx(0.008)
  assert env.physics.model.opt.timestep == pytest.approx(timing.DEFAULT_PHYSICS_TIMESTEP)


def test_unknown_domain_and_task_are_value_errors_naming_the_allowed():
  with pytest.raises(ValueError, match="Domain 'cartpole' does not exist.*stepover"):
    suite.load("cartpole", "walk")
  with pytest.raises(ValueError, match="Level 'run' does not exist.*walk"):
    suite.load("stepover", "run")
  with pytest.raises(ValueError, match="Unknown task_kwargs.*'speed'.*allowed"):
    suite.load("stepover", "walk", task_kwargs={"speed": 1})


def test_bad_task_values_are_value_errors():
  with pytest.raises(ValueError, match="gait"):
    suite.load("stepover", "walk", task_kwargs={"gait": "gallop"})
  with pytest.raises(ValueError, match="distance"):
    suite.load("stepover", "walk", task_kwargs={"distance": -1.0})
  with pytest.raises(ValueError, match="whole multiple"):
    suite.load("stepover", "walk", task_kwargs={"physics_timestep": 0.003})
  with pytest.raises(ValueError, match="Noise"):
    suite.load("stepover", "walk", task_kwargs={"noise": {"ir_m": -1.0}})


def test_environment_kwargs_reach_the_environment():
  env = suite.load("stepover", "walk", environment_kwargs={"time_limit": 0.08})
  ts = env.reset()
  steps = 0
  while not ts.last():
    ts = env.step(env.physics.data.ctrl.copy())
    steps += 1
  assert steps == 10


def test_unknown_environment_kwargs_are_value_errors_naming_the_allowed():
  with pytest.raises(ValueError, match="Unknown environment_kwargs \\['bogus'\\]; "
                                       "allowed: .*time_limit"):
    suite.load("stepover", "single_ap", environment_kwargs={"bogus": 1})


@pytest.mark.parametrize("task", ["walk", "single_ap"])
def test_bad_seeds_and_time_limits_are_value_errors_naming_the_field(task):
  for random in ("abc", -1, 1.5, True):
    with pytest.raises(ValueError, match="random must be a seed"):
      suite.load("stepover", task, task_kwargs={"random": random})
  for limit in (float("nan"), -1.0, 0.0, "10"):
    with pytest.raises(ValueError, match="time_limit must be a positive number"):
      suite.load("stepover", task, task_kwargs={"time_limit": limit})
  assert suite.load("stepover", task, task_kwargs={"time_limit": float("inf")})
