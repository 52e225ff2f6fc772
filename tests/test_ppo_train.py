"""PPO training on a drive id: checkpoints, a resume that changes nothing, the policy
as a controller. Needs the `rl` extra."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("gymnasium")

from stepover_suite import controllers  # pylint: disable=g-import-not-at-top,wrong-import-position
from stepover_suite import suite  # pylint: disable=g-import-not-at-top,wrong-import-position
from stepover_suite.controllers import ppo as ppo_lib  # pylint: disable=g-import-not-at-top,wrong-import-position
from stepover_suite.runner import experiment  # pylint: disable=g-import-not-at-top,wrong-import-position
from stepover_suite.studies import ppo_train  # pylint: disable=g-import-not-at-top,wrong-import-position
from stepover_suite.suite import drive_env  # pylint: disable=g-import-not-at-top,wrong-import-position

_TINY = dict(task="single_ap", seed=7, budget=128, n_envs=1, rollouts_per_checkpoint=1,
             trials=2, base_distance=0.3, ppo="n_steps=64,batch_size=32,n_epochs=2")


def _params(path):
  from stable_baselines3 import PPO  # pylint: disable=g-import-not-at-top
  return {k: v.numpy().copy() for k, v in
          PPO.load(path, device="cpu").policy.state_dict().items()}


def _same_checkpoint(a, b):
  pa, pb = _params(a), _params(b)
  assert pa.keys() == pb.keys()
  for key in pa:
    np.testing.assert_array_equal(pa[key], pb[key])
  for x, y in zip(ppo_lib.read_normalizer(ppo_lib.normalizer_path(a)),
                  ppo_lib.read_normalizer(ppo_lib.normalizer_path(b))):
    np.testing.assert_array_equal(x, y)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
  out = str(tmp_path_factory.mktemp("ppo") / "a")
  episodes = ppo_train.train(ppo_train.TrainSpec(**_TINY), out, log=open(os.devnull, "w"))
  return out, episodes


def test_a_run_writes_its_checkpoints_trials_and_final_policy(trained):
  out, episodes = trained
  for steps in (64, 128):
    assert os.path.exists(ppo_train.checkpoint_path(out, steps))
  assert os.path.exists(os.path.join(out, "final.zip"))
  assert os.path.exists(os.path.join(out, "final.obs_norm.npz"))
  assert list(episodes["episode"]) == list(range(len(episodes)))
  assert set(episodes.columns) == set(ppo_train.EPISODE_COLUMNS)
  assert episodes["env_steps"].is_monotonic_increasing


def test_a_resumed_run_gives_the_same_checkpoints_and_trials(trained, tmp_path):
  a, episodes = trained
  b = str(tmp_path / "b")
  ppo_train.train(ppo_train.TrainSpec(**_TINY), b, log=open(os.devnull, "w"))
  _same_checkpoint(ppo_train.checkpoint_path(a, 128), ppo_train.checkpoint_path(b, 128))
  # As if killed in the second chunk: its checkpoint and tables never written.
  last = ppo_train.checkpoint_path(b, 128)
  os.remove(last)
  os.remove(ppo_lib.normalizer_path(last))
  os.remove(os.path.join(b, "parts", "chunk_00001.parquet"))
  with pytest.raises(ValueError, match="--resume"):
    ppo_train.train(ppo_train.TrainSpec(**_TINY), b, log=open(os.devnull, "w"))
  again = ppo_train.train(ppo_train.TrainSpec(**_TINY), b, resume=True,
                          log=open(os.devnull, "w"))
  _same_checkpoint(ppo_train.checkpoint_path(a, 128), last)
  pd.testing.assert_frame_equal(episodes, again)


def test_bad_specs_are_refused_in_one_line():
  with pytest.raises(ValueError, match="whole number of checkpoints of 64 steps"):
    ppo_train.TrainSpec(**dict(_TINY, budget=100))
  with pytest.raises(ValueError, match="has no drive id; allowed"):
    ppo_train.TrainSpec(**dict(_TINY, task="course"))
  with pytest.raises(ValueError, match="ppo"):
    ppo_train.TrainSpec(**dict(_TINY, ppo="gamma=high"))


def test_the_ppo_controller_acts_as_the_policy_does_on_the_drive_id(trained):
  out, _ = trained
  path = os.path.join(out, "final.zip")
  model = ppo_lib.load_model(path)
  mean, var, _ = ppo_lib.read_normalizer(ppo_lib.normalizer_path(path))
  kwargs = {"num_trials": 1, "base_distance": 0.3}
  env = drive_env.DriveEnv("single_ap", task_kwargs=kwargs)
  obs, _ = env.reset(seed=11)
  records = []
  while len(records) < 2:   # the opening walk, then the trial
    action, _ = model.predict(ppo_lib.normalize(obs, mean, var), deterministic=True)
    obs, _, terminated, truncated, info = env.step(action)
    if terminated or truncated:
      records.append(info["trial_record"])
      obs, _ = env.reset()
  composer_env = suite.load("stepover", "single_ap", task_kwargs=dict(kwargs, random=11))
  ctrl = controllers.make("ppo", composer_env, policy_path=path)
  rows, _ = experiment.run_trials(composer_env, ctrl, task_name="single_ap")
  for ours, theirs in zip(rows, records):
    for key in ("outcome", "gap_at_reflex_m", "sim_time_s"):
      assert ours[key] == theirs[key] or (np.isnan(ours[key]) and np.isnan(theirs[key]))


def test_a_missing_policy_is_named():
  env = suite.load("stepover", "single_ap", task_kwargs={"num_trials": 1})
  with pytest.raises(FileNotFoundError, match="train_ppo"):
    controllers.make("ppo", env, policy_path="/nonexistent/final.zip")


@pytest.mark.slow
def test_the_command_line_resumes_after_a_kill(tmp_path):
  flags = ["--task=single_ap", "--seed=3", "--budget=256", "--n_envs=2",
           "--rollouts_per_checkpoint=1", "--trials=2", "--base_distance=0.3",
           "--ppo=n_steps=32,batch_size=32,n_epochs=2"]
  cmd = [sys.executable, "-m", "stepover_suite.train_ppo"] + flags
  a, b = str(tmp_path / "a"), str(tmp_path / "b")
  subprocess.run(cmd + [f"--output_dir={a}"], check=True, capture_output=True)
  proc = subprocess.Popen(cmd + [f"--output_dir={b}"], stdout=subprocess.DEVNULL,
                          stderr=subprocess.DEVNULL, start_new_session=True)
  first = ppo_train.checkpoint_path(b, 64)
  deadline = time.time() + 120
  while not os.path.exists(first) and time.time() < deadline:
    time.sleep(0.05)
  os.killpg(proc.pid, signal.SIGKILL)   # the run and its environment workers
  proc.wait()
  assert not os.path.exists(os.path.join(b, "final.zip"))
  subprocess.run(cmd + [f"--output_dir={b}", "--resume"], check=True,
                 capture_output=True)
  for steps in (64, 128, 192, 256):
    _same_checkpoint(ppo_train.checkpoint_path(a, steps),
                     ppo_train.checkpoint_path(b, steps))
  pd.testing.assert_frame_equal(pd.read_parquet(os.path.join(a, "episodes.parquet")),
                                pd.read_parquet(os.path.join(b, "episodes.parquet")))
