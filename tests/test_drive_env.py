"""The drive ids: every one-leg task, one float per CPG phase, a trial per episode."""

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
pytest.importorskip("shimmy")

from gymnasium.utils import env_checker  # pylint: disable=g-import-not-at-top,wrong-import-position

from stepover_suite import suite  # pylint: disable=g-import-not-at-top,wrong-import-position
from stepover_suite.suite import gymnasium_envs  # pylint: disable=g-import-not-at-top,wrong-import-position

_KW = {"task_kwargs": {"num_trials": 2, "base_distance": 0.3}}


def test_every_one_leg_task_has_a_drive_id():
  one_leg = [n for n in suite.TASKS_BY_DOMAIN["stepover"]
             if n != "walk" and n not in suite.TASKS.tagged("four_legs")]
  assert sorted(gymnasium_envs.DRIVE_IDS.values()) == sorted(one_leg)
  assert gymnasium_envs.gym_id("random_psl_n10000", drive=True) == \
      "stepover_suite/RandomPslN10000Drive-v0"


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_the_env_checker_passes_and_the_action_is_one_drive():
  env = gymnasium.make("stepover_suite/RandomPslN6Drive-v0", **_KW)
  env_checker.check_env(env.unwrapped)
  assert env.action_space.shape == (1,)
  assert (env.action_space.low[0], env.action_space.high[0]) == (-1.0, 1.0)
  env.close()


def test_a_seeded_trial_is_deterministic_and_ends_with_the_tasks_record():
  env = gymnasium.make("stepover_suite/SingleApDrive-v0", **_KW)
  env.reset(seed=4, options={"trial": 1})   # past the opening walk
  first, reward, info = _run_after_seek(env, 4)
  again, reward2, info2 = _run_after_seek(env, 4)
  np.testing.assert_array_equal(first, again)
  record = info["trial_record"]
  assert info["trial"] == 1 and record["psl"] == pytest.approx(0.57)
  assert record["outcome"] in ("clean", "collision", "short", "fall", "timeout")
  assert reward == {"clean": 1.0, "collision": -1.0}.get(record["outcome"], 0.0)
  assert reward == reward2
  with pytest.raises(ValueError, match="allowed: \\['trial'\\]"):
    env.reset(options={"episode": 3})
  env.close()


def _run_after_seek(env, seed):
  obs, info = env.reset(seed=seed, options={"trial": 1})
  assert info["trial"] == 1
  out = [obs]
  while True:
    obs, reward, terminated, truncated, info = env.step([0.3])
    out.append(obs)
    assert 1 <= info["control_steps"] <= 20   # one CPG phase, ≈ 9.4 control steps
    if terminated or truncated:
      return np.array(out), reward, info


def test_the_drive_changes_the_stride():
  env = gymnasium.make("stepover_suite/SingleApDrive-v0", **_KW)
  strides = {}
  for drive in (-1.0, 1.0):
    env.reset(seed=1)   # the opening walk, 2 m without a bar
    for _ in range(120):
      env.step([drive])
    strides[drive] = env.unwrapped.dm_env.physics.data.qpos[0]
  assert strides[1.0] > strides[-1.0] + 0.1   # m: long strides go further
  env.close()
