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


_HEADLESS_CHECK = """
import gymnasium, warnings
import stepover_suite.suite.gymnasium_envs
from gymnasium.utils.env_checker import check_env
warnings.simplefilter("ignore")
env = gymnasium.make("stepover_suite/SingleAp-v0")
modes = env.unwrapped.metadata["render_modes"]
assert "human" not in modes, modes
check_env(env.unwrapped)   # its defaults: every declared render mode
env.close()
env.close()
print("ok", modes)
"""


def test_check_env_with_its_defaults_passes_without_a_display():
  import os, subprocess, sys  # pylint: disable=g-import-not-at-top,multiple-imports
  env = {k: v for k, v in os.environ.items()
         if k not in ("DISPLAY", "WAYLAND_DISPLAY", "MUJOCO_GL")}
  result = subprocess.run([sys.executable, "-c", _HEADLESS_CHECK], env=env,
                          capture_output=True, text=True, timeout=300)
  assert result.returncode == 0, result.stderr[-2000:]
  assert result.stdout.startswith("ok"), result.stdout


def test_a_render_mode_that_cannot_be_served_is_refused_in_one_line():
  modes = gymnasium_envs._render_modes(0)   # pylint: disable=protected-access
  if "human" in modes:
    pytest.skip("this machine has a display")
  with pytest.raises(ValueError, match="render_mode 'human' cannot be served"):
    gymnasium.make("stepover_suite/SingleAp-v0", render_mode="human")


def test_the_gym_extra_declares_what_its_import_needs():
  import configparser, os  # pylint: disable=g-import-not-at-top,multiple-imports
  cfg = configparser.ConfigParser()
  cfg.read(os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                        "setup.cfg"))
  gym = cfg["options.extras_require"]["gym"]
  # shimmy's dm_control wrapper imports gymnasium's MuJoCo renderer, which needs
  # packaging: nothing else in the gym extra brings it.
  for name in ("gymnasium", "shimmy", "packaging"):
    assert name in gym, (name, gym)


def test_the_flat_observation_is_gymnasiums_flattening():
  env = gymnasium_envs.StepOverGymEnv("single_ap")
  flat = gymnasium_envs.FlatObservation(gymnasium_envs.StepOverGymEnv("single_ap"))
  reference = gymnasium.wrappers.FlattenObservation(
      gymnasium_envs.StepOverGymEnv("single_ap"))
  assert flat.observation_space == reference.observation_space
  obs, _ = env.reset(seed=3)
  a, _ = flat.reset(seed=3)
  b, _ = reference.reset(seed=3)
  np.testing.assert_array_equal(a, b)
  action = np.zeros(env.action_space.shape)
  for _ in range(20):
    a, ra, ta, ua, _ = flat.step(action)
    b, rb, tb, ub, _ = reference.step(action)
    np.testing.assert_array_equal(a, b)
    assert (ra, ta, ua) == (rb, tb, ub)
  for e in (env, flat, reference):
    e.close()


def test_a_trial_ends_with_gymnasiums_flags_and_truncated_at_the_time_limit():
  for kwargs, want in (({"time_limit": 0.08}, (False, True)), ({}, None)):
    env = gymnasium.make("stepover_suite/SingleAp-v0",
                         task_kwargs=dict(kwargs, base_distance=0.3, num_trials=1))
    env.reset(seed=0)
    env.reset()   # the obstacle trial
    zero = np.zeros(env.action_space.shape)
    for _ in range(20000):
      _, reward, terminated, truncated, info = env.step(zero)
      if terminated or truncated:
        break
    if want is not None:
      assert (terminated, truncated) == want
    else:   # standing still: the time limit, or an outcome
      assert terminated or truncated
    assert isinstance(reward, float) and "timestep.discount" in info
    env.close()


def test_terrain_ids_take_the_ground_option():
  env = gymnasium.make("stepover_suite/RoughRandomPslN6-v0",
                       task_kwargs={"terrain": {"roughness_m": 0.001}})
  env.reset(seed=2)
  assert env.unwrapped.dm_env.task.arena.terrain.roughness_m == 0.001
  assert env.unwrapped.dm_env.task.arena.ground is not None
  env.close()
