"""The stepover task suite, loaded as `dm_control.suite` loads its tasks.

```python
from stepover_suite import suite
env = suite.load("stepover", "walk", task_kwargs={"random": 0})
```

`ALL_TASKS` lists `(domain, task)` pairs and `TASKS_BY_DOMAIN` the tasks of each
domain; `TASKS.tagged("paper")` filters by tag. Unknown names raise the same
`ValueError` as `dm_control.suite.load`.
"""

import collections
import inspect

from dm_control import composer
from dm_control.utils import containers

from stepover_suite import arena as arena_lib
from stepover_suite import ir_array as ir_array_lib
from stepover_suite import quadruped
from stepover_suite.tasks import walk as walk_lib

DOMAIN = "stepover"
_WALK_TIME_LIMIT = 120.0   # s: 2 m at the shortest stride (μ = 16, ≈ 2.3 cm/s) takes ≈ 90 s

TASKS = containers.TaggedTasks()


def _environment(task, random, time_limit, environment_kwargs):
  kwargs = dict(environment_kwargs or {})
  kwargs.setdefault("time_limit", time_limit)
  kwargs.setdefault("strip_singleton_obs_buffer_dim", True)
  # The arena moves and resizes the obstacle in the compiled model; recompiling
  # (composer's default) would cost ≈ 70 ms per episode and undo such changes.
  kwargs.setdefault("recompile_mjcf_every_episode", False)
  # One mj_step per physics step (composer's legacy step adds an mj_step1 per step to
  # refresh position-dependent fields): observations then describe the state at the
  # start of the last physics step, 2 ms before the control step ends.
  kwargs.setdefault("legacy_step", False)
  return composer.Environment(task, random_state=random, **kwargs)


@TASKS.add("paper", "section_5_1", "short")
def walk(random=None, distance=2.0, gait="default", noise=True,
         physics_timestep=0.002, control_timestep=0.008, time_limit=_WALK_TIME_LIMIT,
         environment_kwargs=None):
  """Walk 2 m on flat ground without obstacle (gait, stride length, FIM training).

  Args:
    random: seed (int), `np.random.RandomState` or None.
    distance: walked distance that ends the episode, m.
    gait: `default`, `fast` or `slow`.
    noise: sensor and actuator noise (`True`: the documented defaults).
    physics_timestep: MuJoCo step, s.
    control_timestep: control period, s.
    time_limit: episode time limit, s.
    environment_kwargs: extra keyword arguments of `composer.Environment`.
  """
  task = walk_lib.Walk(quadruped.Quadruped(), ir_array_lib.IRArray(),
                       arena_lib.StepOverArena(), distance=distance, gait=gait,
                       noise=noise, physics_timestep=physics_timestep,
                       control_timestep=control_timestep)
  return _environment(task, random, time_limit, environment_kwargs)


_DOMAINS = {DOMAIN: TASKS}

ALL_TASKS = tuple((domain, name) for domain, tasks in _DOMAINS.items() for name in tasks)
TASKS_BY_DOMAIN = collections.OrderedDict(
    (domain, tuple(tasks)) for domain, tasks in _DOMAINS.items())


def load(domain_name, task_name, task_kwargs=None, environment_kwargs=None):
  """Returns the `composer.Environment` of one task of the suite.

  Args:
    domain_name: the domain, `"stepover"`.
    task_name: a task of the domain (see `TASKS_BY_DOMAIN`).
    task_kwargs: optional dict of the task's keyword arguments (`random` for the seed).
    environment_kwargs: optional dict of `composer.Environment` keyword arguments.

  Raises:
    ValueError: for an unknown domain, task or task keyword argument.
  """
  if domain_name not in _DOMAINS:
    raise ValueError(f"Domain {domain_name!r} does not exist. Allowed domains: "
                     f"{sorted(_DOMAINS)}.")
  tasks = _DOMAINS[domain_name]
  if task_name not in tasks:
    raise ValueError(f"Level {task_name!r} does not exist in domain {domain_name!r}. "
                     f"Allowed tasks: {list(tasks)}.")
  factory = tasks[task_name]
  task_kwargs = dict(task_kwargs or {})
  allowed = set(inspect.signature(factory).parameters) - {"environment_kwargs"}
  unknown = set(task_kwargs) - allowed
  if unknown:
    raise ValueError(f"Unknown task_kwargs {sorted(unknown)} for task {task_name!r}; "
                     f"allowed: {sorted(allowed)}.")
  return factory(environment_kwargs=environment_kwargs, **task_kwargs)
