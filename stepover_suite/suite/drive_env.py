"""Gymnasium drive ids: the agent sets the stride modulation, the CPG and the step-over
reflex do the rest.

```python
import gymnasium, stepover_suite.suite.gymnasium_envs  # registers the ids
env = gymnasium.make("stepover_suite/RandomPslN10000Drive-v0")
obs, info = env.reset(seed=0)
obs, reward, terminated, truncated, info = env.step([0.0])   # the nominal stride
```

Every one-leg step-over task `name` (not `walk`, not the four-leg tasks) is also
registered as `stepover_suite/<CamelName>Drive-v0` (`DRIVE_IDS`). One episode is one
trial of the task's schedule, as for the joint-target ids, and the task judges it
from physics alone (+1 clean, −1 collision, 0 otherwise, at the trial's end). The
environment holds a `controllers.drive.DrivePolicy`: the action is the drive, one
float in [-1, 1] (0: the nominal stride, −1 and 1: μ 16 and 144 deg², linear in the
hip amplitude √μ), held for one CPG phase. One `step` runs the control steps (8 ms
each) until the phase ends or the trial does: ≈ 9.4 control steps, 75 ms at the
default gait. The observation is one float32 vector (`DriveEnv.layout`): the phase's
mean IR ranges, the hip angles, the sole, fore and back paw touches, the cue, the
gait, the CPG phase (one-hot) and the drive in force.

`reset(seed=s)` rebuilds the task with seed `s` (its schedule starts afresh);
`reset(options={"trial": t})` makes the trial run trial `t` of the schedule (0-based),
e.g. to resume a training run. `info` carries `trial` (the schedule index),
`control_steps` (in this step) and, at a trial's end, `trial_record` (the task's
record: outcome, psl, gait, ...). Options of `make`: `task_kwargs` (as for
`suite.load`, without `random`), `environment_kwargs`.
"""

import dm_env
import gymnasium
import numpy as np

from stepover_suite import suite
from stepover_suite.controllers import drive as drive_lib

_LAST = dm_env.StepType.LAST


def load(task_name, task_kwargs, environment_kwargs, seed):
  """The task's environment with task seed `seed` (the gym ids' one way to build it)."""
  return suite.load(suite.DOMAIN, task_name, task_kwargs=dict(task_kwargs, random=seed),
                    environment_kwargs=environment_kwargs)


def unseeded(task_kwargs):
  """A copy of a gym id's `task_kwargs`; ValueError if they hold the seed."""
  task_kwargs = dict(task_kwargs or {})
  if "random" in task_kwargs:
    raise ValueError("Pass the seed to reset(seed=...), not task_kwargs['random'].")
  return task_kwargs


class DriveEnv(gymnasium.Env):
  """A step-over task whose action is the CPG's drive (see the module docstring)."""

  metadata = {"render_modes": []}

  def __init__(self, task_name, task_kwargs=None, environment_kwargs=None):
    self._spec_args = (task_name, unseeded(task_kwargs), environment_kwargs)
    self._env = load(*self._spec_args, seed=None)
    self._drive = self._make_drive()
    self.layout = self._drive.layout
    self.observation_space = gymnasium.spaces.Box(
        -np.inf, np.inf, (self._drive.observation_size,), np.float32)
    self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (1,), np.float32)
    self._timestep = None

  def _make_drive(self):
    env = self._env
    return drive_lib.DrivePolicy(env.observation_spec(), env.action_spec(),
                                 env.control_timestep())

  @property
  def dm_env(self):
    """The wrapped dm_control environment (its `task` keeps the records)."""
    return self._env

  def reset(self, *, seed=None, options=None):
    super().reset(seed=seed)
    options = dict(options or {})
    unknown = set(options) - {"trial"}
    if unknown:
      raise ValueError(f"Unknown reset options {sorted(unknown)}; allowed: ['trial'].")
    if seed is not None:   # a fresh schedule from its first trial, with this seed
      self._env.close()
      self._env = load(*self._spec_args, seed=int(seed))
    if "trial" in options:
      self._env.task.seek(options["trial"])
    self._timestep = self._env.reset()
    self._drive.begin_trial()
    obs = self._drive.observation(self._timestep.observation)
    return obs, {"trial": self._env.task.trial_index}

  def step(self, action):
    if self._timestep is None:
      raise RuntimeError("Call reset() before step().")
    drive = self._drive
    drive.set_drive(np.asarray(action, dtype=float).reshape(-1)[0])
    env, ts, reward, steps = self._env, self._timestep, 0.0, 0
    while True:
      ts = env.step(drive.advance(ts))
      steps += 1
      reward += ts.reward or 0.0
      if ts.step_type == _LAST or drive.decision_due:
        break
    info = {"trial": env.task.trial_index, "control_steps": steps}
    terminated = truncated = False
    if ts.step_type == _LAST:
      terminated, truncated = ts.discount == 0, ts.discount > 0
      info["trial_record"] = env.task.trial_record()
      self._timestep = None
    else:
      self._timestep = ts
    return drive.observation(ts.observation), float(reward), bool(terminated), \
        bool(truncated), info

  def close(self):
    if self._env is not None:
      self._env.close()
      self._env = None


def evaluate(act, task_name, seed, num_trials, task_kwargs=None):
  """Scores a drive policy: the records of `num_trials` trials of `task_name`'s
  schedule (the opening walk too) drawn from task seed `seed`.

  Args:
    act: a function from the drive observation (float32 vector) to the drive.
    task_name: a one-leg task.
    seed: the task seed (the benchmark's held-out seeds: `studies.baselines`).
    num_trials: the task's `num_trials` option (its obstacle trials).
    task_kwargs: the task's other options (e.g. `base_distance`).

  Returns:
    One `records.TrialRecord` row (a dict: outcome, psl, gait, ...) per trial.
  """
  env = DriveEnv(task_name, task_kwargs=dict(task_kwargs or {}, num_trials=num_trials))
  rows = []
  try:
    obs, _ = env.reset(seed=seed)
    while True:
      obs, _, terminated, truncated, info = env.step([act(obs)])
      if terminated or truncated:
        rows.append(info["trial_record"])
        if len(rows) == env.dm_env.task.num_trials:
          return rows
        obs, _ = env.reset()
  finally:
    env.close()
