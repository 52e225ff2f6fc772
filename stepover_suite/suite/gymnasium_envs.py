"""Gymnasium ids for every task of the suite, through shimmy's dm_control wrapper.

```python
import gymnasium, stepover_suite.suite.gymnasium_envs  # registers stepover_suite/*-v0
env = gymnasium.make("stepover_suite/SingleAp-v0", flat_observation=True)
obs, info = env.reset(seed=0)
```

Needs the `gym` extra (`pip install "stepover_suite[gym]"`: gymnasium and shimmy).
Each task `name` is registered as `stepover_suite/<CamelName>-v0` (`single_ap` →
`SingleAp-v0`, `random_psl_n6` → `RandomPslN6-v0`); `GYM_IDS` maps ids to task names.
One gymnasium episode is one trial of the task's schedule; the next reset runs the
next trial. `reset(seed=s)` starts the schedule afresh from its first trial with task
seed `s` (the task is rebuilt, because random schedules are drawn from the seed), so
a seeded reset is deterministic. Options of `make`: `task_kwargs` (the task's, as for
`suite.load`, without `random`), `environment_kwargs`, `flat_observation` (one float
vector, `FlatObservation`: the same as gymnasium's `FlattenObservation`), `render_mode`
and `render_kwargs` (shimmy's). A step costs about 1.1 composer steps
(`benchmarks/gym_step.py`).

The env declares only the render modes this machine can serve: `human` only with a
display; `rgb_array` and `depth_array` when an offscreen backend starts (EGL, else
OSMesa: `rendering.ensure_offscreen`); `multi_camera` when the model has cameras.
`close()` may be called more than once.

The one-leg step-over tasks also have drive ids, `stepover_suite/<CamelName>Drive-v0`
(`DRIVE_IDS`): the action is the CPG's stride drive, held for one CPG phase
(`drive_env`).
"""

import functools

import dm_env
import gymnasium
import numpy as np

from stepover_suite import suite
from stepover_suite.common import display
from stepover_suite.suite import drive_env
from stepover_suite.suite import rendering

NAMESPACE = "stepover_suite"
_LAST = dm_env.StepType.LAST


def gym_id(task_name, drive=False):
  """The gymnasium id of a task: `single_ap` → `stepover_suite/SingleAp-v0`; with
  `drive`, its drive id `stepover_suite/SingleApDrive-v0` (`drive_env`)."""
  camel = "".join(part[:1].upper() + part[1:] for part in task_name.split("_"))
  return f"{NAMESPACE}/{camel}{'Drive' if drive else ''}-v0"


GYM_IDS = {gym_id(name): name for name in suite.TASKS_BY_DOMAIN[suite.DOMAIN]}
# The one-leg step-over tasks: those the drive action space serves.
DRIVE_TASKS = tuple(name for name in suite.TASKS_BY_DOMAIN[suite.DOMAIN]
                    if name != "walk" and name not in suite.TASKS.tagged("four_legs"))
DRIVE_IDS = {gym_id(name, drive=True): name for name in DRIVE_TASKS}


def _compat_base():
  from shimmy import dm_control_compatibility  # pylint: disable=g-import-not-at-top
  return dm_control_compatibility.DmControlCompatibilityV0


def StepOverGymEnv(task_name, task_kwargs=None, environment_kwargs=None,  # pylint: disable=invalid-name
                   render_mode=None, render_kwargs=None):
  """A stepover task as a gymnasium env: shimmy's `DmControlCompatibilityV0`, whose
  seeded reset restarts the task's schedule with that seed."""
  return _env_class()(task_name, drive_env.unseeded(task_kwargs), environment_kwargs,
                      render_mode, render_kwargs)


@functools.lru_cache(maxsize=None)
def _env_class():
  """The env class, defined on first use (shimmy is an optional dependency)."""
  base = _compat_base()

  class _StepOverGymEnv(base):
    """See `StepOverGymEnv`."""

    def __init__(self, task_name, task_kwargs, environment_kwargs, render_mode,
                 render_kwargs):
      self._spec_args = (task_name, task_kwargs, environment_kwargs)
      self._closed = False
      env = drive_env.load(*self._spec_args, seed=None)
      modes = _render_modes(env.physics.model.ncam)
      self.metadata = dict(base.metadata, render_modes=modes)
      if render_mode is not None and render_mode not in modes:
        env.close()
        raise ValueError(f"render_mode {render_mode!r} cannot be served here; allowed: "
                         f"{modes} (headless: no 'human'; offscreen needs EGL or "
                         "OSMesa).")
      super().__init__(env, render_mode=render_mode, render_kwargs=render_kwargs)
      self.metadata["render_fps"] = round(1.0 / env.control_timestep())   # frames/s

    def close(self):
      if not self._closed:
        self._closed = True
        super().close()

    def step(self, action):
      """shimmy's step without its per-step copies: the suite's observables are
      fresh arrays already (`observables.FreshGeneric`)."""
      ts = self._env.step(action)
      terminated = truncated = False
      if ts.step_type == _LAST:
        terminated, truncated = ts.discount == 0, ts.discount > 0
      if self.render_mode == "human":
        self.viewer.render(self.render_mode)
      return (dict(ts.observation), float(ts.reward or 0.0), bool(terminated),
              bool(truncated), {"timestep.discount": ts.discount,
                                "timestep.step_type": ts.step_type})

    @property
    def dm_env(self):
      """The wrapped dm_control environment (its `task` keeps the records)."""
      return self._env

    def reset(self, *, seed=None, options=None):
      if seed is not None:   # a fresh schedule from its first trial, with this seed
        self._env.close()
        self._env = drive_env.load(*self._spec_args, seed=int(seed))
      return super().reset(seed=seed, options=options)

  return _StepOverGymEnv


@functools.lru_cache(maxsize=None)
def _render_modes(n_cameras):
  """The render modes this machine can serve, for a model with `n_cameras` cameras."""
  modes = [] if display.headless() else ["human"]
  try:
    rendering.ensure_offscreen()
  except rendering.RenderingError:
    return modes
  return modes + ["rgb_array", "depth_array"] + (["multi_camera"] if n_cameras else [])


class FlatObservation(gymnasium.ObservationWrapper):
  """One float vector of every observation, in the Dict space's key order: the same
  vector as gymnasium's `FlattenObservation`, concatenated without its per-step
  dispatch on the space."""

  def __init__(self, env):
    super().__init__(env)
    space = env.observation_space
    self.observation_space = gymnasium.spaces.flatten_space(space)
    self._slices, start = [], 0
    for key, sub in space.spaces.items():
      size = int(np.prod(sub.shape))
      self._slices.append((key, slice(start, start + size)))
      start += size
    self._size = start

  def observation(self, observation):
    out = np.empty(self._size, self.observation_space.dtype)
    for key, where in self._slices:
      out[where] = observation[key].ravel()
    return out


def make_env(task_name, flat_observation=False, **kwargs):
  """The gymnasium env of one task (the registered ids' entry point)."""
  env = StepOverGymEnv(task_name, **kwargs)
  if flat_observation:
    env = FlatObservation(env)
  return env


def register_envs():
  """Registers every task's id and every drive id (idempotent)."""
  for env_id, name in GYM_IDS.items():
    if env_id not in gymnasium.registry:
      gymnasium.register(id=env_id, entry_point=make_env, kwargs={"task_name": name})
  for env_id, name in DRIVE_IDS.items():
    if env_id not in gymnasium.registry:
      gymnasium.register(id=env_id, entry_point=drive_env.DriveEnv,
                         kwargs={"task_name": name})


register_envs()
