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
vector, gymnasium's `FlattenObservation`), `render_mode` and `render_kwargs` (shimmy's).
"""

import functools

import gymnasium

from stepover_suite import suite

NAMESPACE = "stepover_suite"


def gym_id(task_name):
  """The gymnasium id of a task: `single_ap` → `stepover_suite/SingleAp-v0`."""
  camel = "".join(part[:1].upper() + part[1:] for part in task_name.split("_"))
  return f"{NAMESPACE}/{camel}-v0"


GYM_IDS = {gym_id(name): name for name in suite.TASKS_BY_DOMAIN[suite.DOMAIN]}


def _compat_base():
  from shimmy import dm_control_compatibility  # pylint: disable=g-import-not-at-top
  return dm_control_compatibility.DmControlCompatibilityV0


def _load(task_name, task_kwargs, environment_kwargs, seed):
  return suite.load(suite.DOMAIN, task_name, task_kwargs=dict(task_kwargs, random=seed),
                    environment_kwargs=environment_kwargs)


def StepOverGymEnv(task_name, task_kwargs=None, environment_kwargs=None,  # pylint: disable=invalid-name
                   render_mode=None, render_kwargs=None):
  """A stepover task as a gymnasium env: shimmy's `DmControlCompatibilityV0`, whose
  seeded reset restarts the task's schedule with that seed."""
  task_kwargs = dict(task_kwargs or {})
  if "random" in task_kwargs:
    raise ValueError("Pass the seed to reset(seed=...), not task_kwargs['random'].")
  return _env_class()(task_name, task_kwargs, environment_kwargs, render_mode,
                      render_kwargs)


@functools.lru_cache(maxsize=None)
def _env_class():
  """The env class, defined on first use (shimmy is an optional dependency)."""
  base = _compat_base()

  class _StepOverGymEnv(base):
    """See `StepOverGymEnv`."""

    def __init__(self, task_name, task_kwargs, environment_kwargs, render_mode,
                 render_kwargs):
      self._spec_args = (task_name, task_kwargs, environment_kwargs)
      super().__init__(_load(*self._spec_args, seed=None), render_mode=render_mode,
                       render_kwargs=render_kwargs)

    @property
    def dm_env(self):
      """The wrapped dm_control environment (its `task` keeps the records)."""
      return self._env

    def reset(self, *, seed=None, options=None):
      if seed is not None:   # a fresh schedule from its first trial, with this seed
        self._env.close()
        self._env = _load(*self._spec_args, seed=int(seed))
      return super().reset(seed=seed, options=options)

  return _StepOverGymEnv


def make_env(task_name, flat_observation=False, **kwargs):
  """The gymnasium env of one task (the registered ids' entry point)."""
  env = StepOverGymEnv(task_name, **kwargs)
  if flat_observation:
    env = gymnasium.wrappers.FlattenObservation(env)
  return env


def register_envs():
  """Registers every task's id (idempotent)."""
  for env_id, name in GYM_IDS.items():
    if env_id not in gymnasium.registry:
      gymnasium.register(id=env_id, entry_point=make_env, kwargs={"task_name": name})


register_envs()
