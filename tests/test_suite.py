"""suite.load, the registry and its errors (as dm_control.suite)."""

import pandas as pd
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


def test_every_step_over_task_takes_the_terrain_and_faults_options():
  rough = {"roughness_m": 0.001, "slope_deg": 2.0}
  for name in suite.TASKS:
    if name == "walk":
      continue
    env = suite.load("stepover", name, task_kwargs={
        "random": 1, "num_trials": 2, "terrain": rough,
        "sensor_faults": {"gain_sd": 0.05}})
    assert env.task.arena.terrain.roughness_m == 0.001, name
    assert env.task.sensor_gauge is not None, name


def test_terrain_tasks_default_to_their_ground_and_take_a_changed_field():
  rough = suite.load("stepover", "rough_random_psl_n6", task_kwargs={"random": 0})
  assert rough.task.arena.terrain.roughness_m == 0.002
  slope = suite.load("stepover", "slope_random_psl_n6",
                     task_kwargs={"random": 0, "terrain": {"slope_deg": -5}})
  assert slope.task.arena.terrain.slope_deg == -5.0
  both = suite.load("stepover", "rough_random_psl_n6",
                    task_kwargs={"random": 0, "terrain": {"slope_deg": 2}})
  assert both.task.arena.terrain.roughness_m == 0.002   # the task's own, kept
  with pytest.raises(ValueError, match="Terrain.slope_deg must be in"):
    suite.load("stepover", "slope_random_psl_n6", task_kwargs={"terrain": {"slope_deg": 30}})


def _table(task, seed, trials, **kwargs):
  from stepover_suite.runner import experiment   # pylint: disable=import-outside-toplevel
  return experiment.run(task, "cpg", seed=seed, num_trials=trials,
                        task_kwargs=dict(base_distance=0.3, **kwargs))


@pytest.mark.parametrize("task", ["rough_random_psl_n6", "slope_random_psl_n6",
                                  "varied_bars"])
def test_same_seed_same_table_off_flat_ground(task):
  a, b = _table(task, 3, 2), _table(task, 3, 2)   # the opening walk and one trial
  cols = [c for c in a.columns if c != "wall_time_s"]
  pd.testing.assert_frame_equal(a[cols], b[cols])
