"""Gymnasium ids for every task, through shimmy: the env checker passes on each."""

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
pytest.importorskip("shimmy")

from gymnasium.utils import env_checker  # pylint: disable=g-import-not-at-top,wrong-import-position

from stepover_suite.suite import gymnasium_envs  # pylint: disable=g-import-not-at-top,wrong-import-position
from stepover_suite import suite  # pylint: disable=g-import-not-at-top,wrong-import-position


def test_every_task_has_an_id():
  assert sorted(gymnasium_envs.GYM_IDS.values()) == sorted(suite.TASKS_BY_DOMAIN["stepover"])
  assert gymnasium_envs.gym_id("random_psl_n6") == "stepover_suite/RandomPslN6-v0"
  assert "stepover_suite/SingleAp-v0" in gymnasium.registry


@pytest.mark.filterwarnings("ignore::UserWarning")
@pytest.mark.parametrize("env_id", sorted(gymnasium_envs.GYM_IDS))
def test_the_env_checker_passes(env_id):
  env = gymnasium.make(env_id)
  # Rendering needs an OpenGL backend (MUJOCO_GL): tests/test_video.py covers it.
  env_checker.check_env(env.unwrapped, skip_render_check=True)
  env.close()


def test_flat_observations_and_a_trial_as_an_episode():
  env = gymnasium.make("stepover_suite/SingleAp-v0", flat_observation=True,
                       task_kwargs={"num_trials": 1, "base_distance": 0.3})
  obs, _ = env.reset(seed=3)
  assert obs.shape == (30,) and env.observation_space.contains(obs)
  again, _ = env.reset(seed=3)
  np.testing.assert_array_equal(obs, again)   # a seeded reset restarts the schedule
  task = env.unwrapped.dm_env.task
  assert task.trial_index == 0                 # the opening walk
  stand = env.unwrapped.dm_env.physics.data.ctrl.copy()
  for _ in range(20):
    obs, reward, terminated, truncated, _ = env.step(stand)
    assert env.observation_space.contains(obs) and not (terminated or truncated)
  with pytest.raises(ValueError, match="reset\\(seed"):
    gymnasium.make("stepover_suite/Walk-v0", task_kwargs={"random": 1})
