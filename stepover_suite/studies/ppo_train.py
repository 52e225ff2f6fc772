r"""PPO (stable-baselines3) on a task's drive id: a resumable training run.

  python -m stepover_suite.train_ppo --task=random_psl_n10000 --seed=0 \
      --budget=196608 --output_dir=runs/ppo_n10000 [--resume]

Needs the `rl` extra. The agent sets the CPG's drive once per CPG phase
(`suite.drive_env`); `--n_envs` environments (default 2, one per core, in
`SubprocVecEnv` worker processes) each run the task's schedule, one trial per
episode. Torch uses one
thread. The observations are normalised by SB3's `VecNormalize` (running mean and
variance; rewards are not normalised).

`--budget` is counted in environment steps (drive decisions, summed over the
environments) and is a whole number of checkpoints: a checkpoint every
`--rollouts_per_checkpoint` rollouts of `n_steps` × `n_envs` steps. The run is a
sequence of chunks, one per checkpoint. Each chunk starts from the last checkpoint on
disk, with PPO seeded from (--seed, chunk): s, and environment i rebuilt with task
seed s + i at the trial it was in when the last chunk ended (that trial runs again
from its start; the schedule's trial at each index, its gait and bar, is the same for
every seed). So a run killed at any moment and started again with `--resume` continues
from its last checkpoint and writes the same checkpoints and trials as an
uninterrupted run.

Outputs in `--output_dir`: `checkpoints/ckpt_<steps>.zip` with
`ckpt_<steps>.obs_norm.npz` (the observation statistics, `controllers.ppo`),
`final.zip` and `final.obs_norm.npz` (the last checkpoint), `episodes.parquet` (one
row per finished training trial, in the order they ended: the task's trial record and
the environment steps so far) and `run.json`. A progress line per checkpoint gives the
steps, steps/s, control steps/s and the clean rate of the last 50 obstacle trials.
Evaluate the saved policy with `python -m stepover_suite.run --controller=ppo
--policy=<dir>/final.zip`.
"""

import dataclasses
import functools
import os
import shutil
import sys
import time

import numpy as np
import pandas as pd

from stepover_suite.common import files
from stepover_suite.common import metrics
from stepover_suite.common import overrides
from stepover_suite.controllers import ppo as ppo_lib
from stepover_suite.runner import provenance
from stepover_suite.runner import spec as spec_lib
from stepover_suite.runner import store
from stepover_suite.suite import drive_env
from stepover_suite.suite import gymnasium_envs

EPISODE_COLUMNS = ("episode", "chunk", "env", "trial", "env_steps", "control_steps",
                   "outcome", "psl", "obstacle_height_m", "gait", "gap_at_reflex_m",
                   "sim_time_s")


@dataclasses.dataclass(frozen=True)
class PPOOptions:
  """PPO's hyperparameters: stable-baselines3's defaults (docs/decisions.md,
  "PPO on the drive")."""
  learning_rate: float = 3e-4
  n_steps: int = 2048
  batch_size: int = 64
  n_epochs: int = 10
  gamma: float = 0.99
  gae_lambda: float = 0.95
  clip_range: float = 0.2
  ent_coef: float = 0.0


@dataclasses.dataclass(frozen=True)
class TrainSpec:
  """One PPO training run.

  Attributes:
    task: a one-leg step-over task (`gymnasium_envs.DRIVE_TASKS`).
    seed: root seed (environments, PPO).
    budget: environment steps (drive decisions, all environments), a whole number of
      checkpoints.
    n_envs: environments, each in its own process (1: in this process).
    rollouts_per_checkpoint: PPO rollouts between checkpoints.
    trials: the task's `num_trials` (its schedule's length; it cycles).
    base_distance: the task's `base_distance`, m (None: its default).
    ppo: `PPOOptions` overrides, 'name=value,...' (None: the defaults).
  """
  task: str
  seed: int = 0
  budget: int = 196608
  n_envs: int = 2
  rollouts_per_checkpoint: int = 4
  trials: int = None
  base_distance: float = None
  ppo: str = None

  def __post_init__(self):
    if self.task not in gymnasium_envs.DRIVE_TASKS:
      raise ValueError(f"task {self.task!r} has no drive id; allowed: "
                       f"{list(gymnasium_envs.DRIVE_TASKS)}.")
    for name in ("seed", "budget", "n_envs", "rollouts_per_checkpoint", "trials"):
      object.__setattr__(self, name, spec_lib.positive_int(
          name, getattr(self, name), allow_none=name == "trials",
          low=0 if name == "seed" else 1))
    object.__setattr__(self, "ppo", overrides.as_text(self.ppo))
    if self.budget % self.checkpoint_steps:
      raise ValueError(f"budget must be a whole number of checkpoints of "
                       f"{self.checkpoint_steps} steps (n_steps {self.options().n_steps} "
                       f"× n_envs {self.n_envs} × rollouts_per_checkpoint "
                       f"{self.rollouts_per_checkpoint}), got {self.budget}.")

  def options(self):
    """The run's `PPOOptions`."""
    if self.ppo is None:
      return PPOOptions()
    return overrides.dataclass_from_text(PPOOptions, self.ppo, "ppo")

  @property
  def checkpoint_steps(self):
    return self.options().n_steps * self.n_envs * self.rollouts_per_checkpoint

  @property
  def num_chunks(self):
    return self.budget // self.checkpoint_steps

  def task_kwargs(self):
    kwargs = {}
    if self.trials is not None:
      kwargs["num_trials"] = self.trials
    if self.base_distance is not None:
      kwargs["base_distance"] = float(self.base_distance)
    return kwargs

  def as_flags(self):
    return dataclasses.asdict(self)


def _make_env(task, task_kwargs):
  return drive_env.DriveEnv(task, task_kwargs=task_kwargs)


def _chunk_seed(seed, chunk):
  return int(np.random.SeedSequence([seed, chunk]).generate_state(1, np.uint32)[0])


def checkpoint_path(output_dir, steps):
  return os.path.join(output_dir, "checkpoints", f"ckpt_{steps:09d}.zip")


def _chunk_part(output_dir, chunk):
  return os.path.join(output_dir, "parts", f"chunk_{chunk:05d}.parquet")


def _state_path(output_dir, chunk):
  return os.path.join(output_dir, "parts", f"chunk_{chunk:05d}.next_trials.npy")


def _done_chunks(spec, output_dir):
  """Chunks whose checkpoint, trials and next trials are all on disk."""
  done = 0
  while done < spec.num_chunks and all(os.path.exists(p) for p in (
      checkpoint_path(output_dir, (done + 1) * spec.checkpoint_steps),
      _chunk_part(output_dir, done), _state_path(output_dir, done))):
    done += 1
  return done


class _Recorder:
  """An SB3 callback's work: the trials that end, and where each environment is."""

  def __init__(self, chunk, n_envs, start_trials):
    self.chunk = chunk
    self.rows = []
    self.next_trials = np.array(start_trials, dtype=np.int64)
    self.control_steps = 0
    self._episode_steps = np.zeros(n_envs, np.int64)

  def on_step(self, num_timesteps, infos, dones):
    for i, (info, done) in enumerate(zip(infos, dones)):
      steps = info.get("control_steps", 0)
      self.control_steps += steps
      self._episode_steps[i] += steps
      if done and "trial_record" in info:
        rec = info["trial_record"]
        self.rows.append({
            "chunk": self.chunk, "env": i, "trial": int(info["trial"]),
            "env_steps": int(num_timesteps),
            "control_steps": int(self._episode_steps[i]),
            **{k: rec.get(k) for k in ("outcome", "psl", "obstacle_height_m", "gait",
                                       "gap_at_reflex_m", "sim_time_s")}})
        self.next_trials[i] = int(info["trial"]) + 1
        self._episode_steps[i] = 0
      else:
        self.next_trials[i] = int(info["trial"])


def _callback(recorder):
  from stable_baselines3.common import callbacks  # pylint: disable=g-import-not-at-top

  class _Callback(callbacks.BaseCallback):

    def _on_step(self):
      recorder.on_step(self.num_timesteps, self.locals["infos"], self.locals["dones"])
      return True

  return _Callback()


def _vec_env(spec):
  """The environments (their processes live for the whole run; each chunk's reset
  rebuilds their tasks)."""
  from stable_baselines3.common import vec_env  # pylint: disable=g-import-not-at-top
  make = functools.partial(_make_env, spec.task, spec.task_kwargs())
  if spec.n_envs == 1:
    return vec_env.DummyVecEnv([make])
  return vec_env.SubprocVecEnv([make] * spec.n_envs)


def _normalized(venv):
  from stable_baselines3.common import vec_env  # pylint: disable=g-import-not-at-top
  return vec_env.VecNormalize(venv, norm_obs=True, norm_reward=False,
                              clip_obs=ppo_lib.CLIP_OBS)


def _save(model, normalize, path):
  model.save(path)
  rms = normalize.obs_rms
  ppo_lib.save_normalizer(ppo_lib.normalizer_path(path), rms.mean, rms.var, rms.count)


def train(spec, output_dir, resume=False, log=sys.stderr):
  """Runs (or resumes) the training run `spec` in `output_dir`; returns its episodes
  table.

  Raises:
    store.RunDirError: `output_dir` holds something else, or a run with other flags.
    ImportError: the `rl` extra is missing.
  """
  import torch  # pylint: disable=g-import-not-at-top
  torch.set_num_threads(1)
  meta = os.path.join(output_dir, "run.json")
  store.check_writable(output_dir)
  if store.check_resume(output_dir, "run.json", spec.as_flags(), resume, what="training run"):
    os.makedirs(os.path.join(output_dir, "checkpoints"), exist_ok=True)
    os.makedirs(os.path.join(output_dir, "parts"), exist_ok=True)
    files.write_json(meta, {"flags": spec.as_flags(), "versions": provenance.versions(),
                            "git_revision": provenance.git_revision()})
  done = _done_chunks(spec, output_dir)
  options = dataclasses.asdict(spec.options())
  venv = _vec_env(spec) if done < spec.num_chunks else None
  try:
    for chunk in range(done, spec.num_chunks):
      _train_chunk(spec, output_dir, chunk, venv, options, log)
  finally:
    if venv is not None:
      venv.close()
  final = checkpoint_path(output_dir, spec.budget)
  shutil.copyfile(final, os.path.join(output_dir, "final.zip"))
  shutil.copyfile(ppo_lib.normalizer_path(final),
                  ppo_lib.normalizer_path(os.path.join(output_dir, "final.zip")))
  episodes = _merge(output_dir, spec.num_chunks)
  with files.atomic_path(os.path.join(output_dir, "episodes.parquet")) as tmp:
    episodes.to_parquet(tmp, index=False)
  return episodes


def _train_chunk(spec, output_dir, chunk, venv, options, log):
  """One chunk: from the last checkpoint on disk to the next."""
  from stable_baselines3 import PPO  # pylint: disable=g-import-not-at-top
  start = time.time()
  seed = _chunk_seed(spec.seed, chunk)
  if chunk == 0:
    next_trials = np.zeros(spec.n_envs, np.int64)
  else:
    next_trials = np.load(_state_path(output_dir, chunk - 1))
  env = _normalized(venv)
  if chunk == 0:
    model = PPO("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **options)
  else:
    path = checkpoint_path(output_dir, chunk * spec.checkpoint_steps)
    model = PPO.load(path, env=env, device="cpu")
    mean, var, count = ppo_lib.read_normalizer(ppo_lib.normalizer_path(path))
    env.obs_rms.mean, env.obs_rms.var, env.obs_rms.count = mean, var, count
    model.set_random_seed(seed)   # PPO's generators; environment i: seed + i
  env.set_options([{"trial": int(t)} for t in next_trials])   # the next reset's
  recorder = _Recorder(chunk, spec.n_envs, next_trials)
  model.learn(spec.checkpoint_steps, callback=_callback(recorder),
              reset_num_timesteps=False)
  steps = (chunk + 1) * spec.checkpoint_steps
  table = pd.DataFrame(recorder.rows, columns=[c for c in EPISODE_COLUMNS
                                               if c not in ("episode",)])
  with files.atomic_path(_chunk_part(output_dir, chunk)) as tmp:
    table.to_parquet(tmp, index=False)
  with files.atomic_path(_state_path(output_dir, chunk)) as tmp:
    with open(tmp, "wb") as f:
      np.save(f, recorder.next_trials)
  ckpt = checkpoint_path(output_dir, steps)
  partial = ckpt[:-4] + ".partial.zip"   # the checkpoint last: it marks the chunk
  _save(model, env, partial)
  os.replace(ppo_lib.normalizer_path(partial), ppo_lib.normalizer_path(ckpt))
  os.replace(partial, ckpt)
  wall = time.time() - start
  episodes = _merge(output_dir, chunk + 1)
  obstacle = episodes[episodes["obstacle_height_m"] > 0]["outcome"]
  print(f"train_ppo {spec.task} seed {spec.seed}: {steps}/{spec.budget} steps, "
        f"{spec.checkpoint_steps / wall:.0f} steps/s, "
        f"{recorder.control_steps / wall:.0f} control steps/s, "
        f"{len(episodes)} trials, clean {100 * metrics.clean_last(obstacle):.0f}% of the "
        f"last {min(len(obstacle), metrics.WINDOW)}", file=log, flush=True)


def _merge(output_dir, chunks):
  parts = [pd.read_parquet(_chunk_part(output_dir, c)) for c in range(chunks)]
  table = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(
      columns=[c for c in EPISODE_COLUMNS if c != "episode"])
  table.insert(0, "episode", np.arange(len(table)))
  return table


# -- The command line ------------------------------------------------------------------


def define_flags():
  from absl import flags  # pylint: disable=g-import-not-at-top
  flags.DEFINE_enum("task", None, list(gymnasium_envs.DRIVE_TASKS), "A one-leg task.")
  flags.DEFINE_integer("seed", 0, "Root seed.", lower_bound=0)
  flags.DEFINE_integer("budget", TrainSpec.budget, "Environment steps (drive decisions, "
                       "all environments): a whole number of checkpoints.", lower_bound=1)
  flags.DEFINE_integer("n_envs", 2, "Environments, one process each.", lower_bound=1)
  flags.DEFINE_integer("rollouts_per_checkpoint", 4, "PPO rollouts per checkpoint.",
                       lower_bound=1)
  flags.DEFINE_integer("trials", None, "The task's num_trials option.", lower_bound=1)
  flags.DEFINE_float("base_distance", None, "The task's base_distance option, m.",
                     lower_bound=0.0)
  flags.DEFINE_string("ppo", None, "PPOOptions overrides, 'name=value,...', e.g. "
                      "'learning_rate=0.001,n_steps=1024'.")
  flags.DEFINE_string("output_dir", None, "Directory of the run.")
  flags.DEFINE_bool("resume", False, "Continue the run in --output_dir.")


def main(argv):
  from absl import app  # pylint: disable=g-import-not-at-top
  from absl import flags  # pylint: disable=g-import-not-at-top
  f = flags.FLAGS
  if len(argv) > 1:
    raise app.UsageError(f"Unexpected arguments: {argv[1:]}")
  if f.task is None or f.output_dir is None:
    raise app.UsageError("--task and --output_dir are required.")
  try:
    spec = TrainSpec(task=f.task, seed=f.seed, budget=f.budget, n_envs=f.n_envs,
                     rollouts_per_checkpoint=f.rollouts_per_checkpoint, trials=f.trials,
                     base_distance=f.base_distance, ppo=f.ppo)
    episodes = train(spec, f.output_dir, f.resume)
  except ImportError as e:
    sys.exit(f"train_ppo: {e} (pip install 'stepover_suite[rl]').")
  except ValueError as e:
    raise app.UsageError(str(e)) from None
  obstacle = episodes[episodes["obstacle_height_m"] > 0]["outcome"]
  print(f"{len(episodes)} training trials in {f.output_dir}; clean "
        f"{100 * metrics.clean_last(obstacle):.0f}% of the last "
        f"{min(len(obstacle), metrics.WINDOW)}; policy {f.output_dir}/final.zip")
