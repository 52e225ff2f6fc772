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
import dataclasses
import inspect

import numpy as np
from dm_control import composer
from dm_control.utils import containers

from stepover_suite.common import terrain as terrain_lib
from stepover_suite.common import timing
from stepover_suite.entities import arena as arena_lib
from stepover_suite.entities import ir_array as ir_array_lib
from stepover_suite.entities import quadruped
from stepover_suite.suite import environment
from stepover_suite.suite import options as options_lib
from stepover_suite.tasks import crossing as crossing_lib
from stepover_suite.tasks import schedules
from stepover_suite.tasks import stepover as stepover_lib
from stepover_suite.tasks import walk as walk_lib

DOMAIN = "stepover"
_WALK_TIME_LIMIT = 120.0   # s: 2 m at the shortest stride (μ = 16, ≈ 2.3 cm/s) takes ≈ 90 s

TASKS = containers.TaggedTasks()


# composer.Environment's options (environment.Environment adds `fuse_substeps`).
# (`random_state` is the task's `random`).
_ENVIRONMENT_KWARGS = tuple(
    p for p in inspect.signature(composer.Environment.__init__).parameters
    if p not in ("self", "task", "random_state")) + ("fuse_substeps",)


def _environment(task, random, time_limit, environment_kwargs):
  random = options_lib.check_random(random)
  time_limit = options_lib.check_time_limit(time_limit)
  kwargs = dict(environment_kwargs or {})
  unknown = set(kwargs) - set(_ENVIRONMENT_KWARGS)
  if unknown:
    raise ValueError(f"Unknown environment_kwargs {sorted(unknown)}; allowed: "
                     f"{sorted(_ENVIRONMENT_KWARGS)}.")
  kwargs.setdefault("time_limit", time_limit)
  kwargs.setdefault("strip_singleton_obs_buffer_dim", True)
  # The arena moves and resizes the obstacle in the compiled model; recompiling
  # (composer's default) would undo such changes, at a cost per episode.
  kwargs.setdefault("recompile_mjcf_every_episode", False)
  # One mj_step per physics step (composer's legacy step adds an mj_step1 per step to
  # refresh position-dependent fields): observations then describe the state at the
  # start of the last physics step, 2 ms before the control step ends.
  kwargs.setdefault("legacy_step", False)
  return environment.Environment(task, random_state=random, **kwargs)


@TASKS.add("paper", "section_5_1", "short")
def walk(random=None, distance=2.0, gait="default", noise=True,
         physics_timestep=timing.DEFAULT_PHYSICS_TIMESTEP,
         control_timestep=timing.DEFAULT_CONTROL_TIMESTEP, time_limit=_WALK_TIME_LIMIT,
         environment_kwargs=None, ir_hit_distances=None):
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
    ir_hit_distances: re-aims the 10 IR beams (m ahead of the bracket; default: the
      MJCF's 8-30 cm).
  """
  task = walk_lib.Walk(quadruped.Quadruped(),
                       ir_array_lib.IRArray(hit_distances=ir_hit_distances),
                       arena_lib.StepOverArena(), distance=distance, gait=gait,
                       noise=noise, physics_timestep=physics_timestep,
                       control_timestep=control_timestep)
  return _environment(task, random, time_limit, environment_kwargs)


def _schedule_rng(random):
  """The schedule's generator: from the task seed when it is an int."""
  random = options_lib.check_random(random)
  if isinstance(random, int):
    return np.random.default_rng(int(random))
  if isinstance(random, np.random.RandomState):
    return np.random.default_rng(random.randint(2**31))
  return np.random.default_rng()


def stepover_environment(schedule, environment_kwargs=None, ir_hit_distances=None,
                         **options):
  """An environment running a custom schedule (a sequence of `schedules.Trial`).

  The registered tasks are this with the paper's schedules. `options` are those of
  `options.TaskOptions` but `num_trials`, `obstacle_height`, `lower` and `pause` (the
  schedule sets them); `ir_hit_distances` re-aims the 10 IR beams (m ahead of the
  bracket; default: the MJCF's 8-30 cm).
  """
  opts = _custom_options(options, "stepover_environment")
  task = stepover_lib.StepOver(
      quadruped.Quadruped(), ir_array_lib.IRArray(hit_distances=ir_hit_distances),
      arena_lib.StepOverArena(terrain=opts.terrain), schedule=schedule,
      **opts.task_kwargs())
  return _environment(task, opts.random, _time_limit(opts), environment_kwargs)


_SCHEDULE_OPTIONS = ("num_trials", "obstacle_height") + options_lib.MEMORY_OPTIONS


def _custom_options(options, what):
  allowed = [n for n in options_lib.names(memory=True) if n not in _SCHEDULE_OPTIONS]
  unknown = set(options) - set(allowed)
  if unknown:
    raise ValueError(f"Unknown options {sorted(unknown)} of {what}; allowed: "
                     f"{sorted(allowed)}.")
  return options_lib.TaskOptions(**options)


def _time_limit(opts, default=options_lib.TRIAL_TIME_LIMIT):
  return default if opts.time_limit is None else opts.time_limit


def _count(num_trials, default):
  """The schedule's length: `num_trials` (checked by `TaskOptions`) or the default."""
  return default if num_trials is None else int(num_trials)


_COMMON_DOC = """
  Args: the fields of `options.TaskOptions`{extra}, and
    environment_kwargs: extra keyword arguments of `composer.Environment`.
  num_trials: {num_trials}
"""


def _register(name, tags, build, num_trials_doc, four_legs=False,
              time_limit=options_lib.TRIAL_TIME_LIMIT, terrain=None, **fixed):
  """Registers a task whose schedule is `build(num_trials, height, rng)`: a one-leg
  step-over task, or with `four_legs` a crossing (`fixed`: `Crossing`'s options);
  `terrain`: the task's default ground (None: flat)."""
  memory = name == "memory_removed"
  paired = name.startswith("paired")

  def factory(environment_kwargs=None, **kwargs):
    # The task's own ground; a dict of fields changes only those.
    if kwargs.get("terrain") is None:
      kwargs["terrain"] = terrain
    elif isinstance(kwargs["terrain"], dict) and terrain is not None:
      kwargs["terrain"] = terrain_lib.make_terrain(
          {**dataclasses.asdict(terrain), **kwargs["terrain"]})
    opts = options_lib.TaskOptions.of(name, kwargs, memory=memory, paired=paired)
    pair = (opts.psl_a, opts.psl_b) if paired else ()
    schedule = build(opts.num_trials, float(opts.obstacle_height),
                     _schedule_rng(opts.random), *pair)
    if not four_legs:
      task = stepover_lib.StepOver(
          quadruped.Quadruped(), ir_array_lib.IRArray(),
          arena_lib.StepOverArena(terrain=opts.terrain), schedule=schedule,
          **opts.task_kwargs())
    else:
      lowering = (dict(lower=opts.lower, pause=opts.pause, pause_from=opts.pause_from)
                  if memory else {})
      task = _crossing_task(schedule, opts, **fixed, **lowering)
    # A memory trial's pause is added to its time limit.
    limit = _time_limit(opts, time_limit + (opts.pause if memory else 0.0))
    return _environment(task, opts.random, limit, environment_kwargs)
  factory.__name__ = name
  factory.__signature__ = options_lib.signature(memory=memory, time_limit=time_limit,
                                                paired=paired, terrain=terrain)
  factory.__doc__ = (build.__doc__ or "") + _COMMON_DOC.format(
      num_trials=num_trials_doc, extra=" (with `lower`, `pause` and `pause_from`)" if memory else "")
  TASKS.add(*tags)(factory)


def _single_ap(n, h, rng):
  """Figs. 5-7: psl = 0.57; the opening walk, then `num_trials` (10) trials."""
  return schedules.single_ap(_count(n, 10), h)


def _paired(a, b):
  def build(n, h, rng, psl_a=None, psl_b=None):
    """Figs. 8-9: a fresh learner; n at psl a, n at b, 5 walks, n at a, n at b
    (`psl_a`, `psl_b`: another pair)."""
    return schedules.paired(a if psl_a is None else psl_a, b if psl_b is None else psl_b,
                            _count(n, 10), 5, h)
  return build


def _psl_sweep(n, h, rng):
  """Fig. 10: psl 0, 0.1, ..., 0.9 and 0.85; `num_trials` (10) each, fresh learner each."""
  return schedules.psl_sweep(_count(n, 10), height=h)


def _random(n_positions):
  def build(n, h, rng):
    """Fig. 11: psl = k/N, k uniform with replacement; `num_trials` (500) trials."""
    return schedules.random_psl_block(n_positions, _count(n, 500), rng, h)
  return build


def _scaled_counts(n, default=(100, 200, 200)):
  if n is None:
    return default
  total = _count(n, 500)
  counts = [max(1, round(total * c / sum(default))) for c in default]
  counts[-1] = max(1, total - sum(counts[:-1]))
  return tuple(counts)


def _gait_change(n, h, rng):
  """Fig. 12a: N = 10000; default gait 100 trials, fast 200, slow 200."""
  del h
  return schedules.gait_change(rng, _scaled_counts(n))


def _gait_change_duty08(n, h, rng):
  """Fig. 12a with the paper's slow duty factor 0.8 (gait `slow_d08`): N = 10000;
  default gait 100 trials, fast 200, slow_d08 200."""
  del h
  return schedules.gait_change(rng, _scaled_counts(n),
                               gaits=schedules.GAIT_ORDERS["duty08"])


def _size_interleaved(n, h, rng):
  """Bar heights 0.5, 0.85 and 1 cm interleaved trial by trial, shuffled, equally
  often; N = 10000; `num_trials` (500) trials."""
  del h
  return schedules.size_interleaved(rng, _count(n, 500))


def _size_change(n, h, rng):
  """Fig. 12b: N = 10000; 0.85 cm 100 trials, 0.5 cm 200, 1 cm 200."""
  del h
  return schedules.size_change(rng, _scaled_counts(n))


def _size_order(order):
  heights = schedules.SIZE_ORDERS[order]
  def build(n, h, rng):
    del h
    return schedules.size_change(rng, _scaled_counts(n), heights=heights)
  blocks = ", ".join(f"{x * 100:g} cm {c}" for x, c in zip(heights, (100, 200, 200)))
  build.__doc__ = f"Fig. 12b in another order: N = 10000; {blocks} trials."
  return build


_register("single_ap", ("paper", "fig5", "fig6", "fig7", "short"), _single_ap,
          "obstacle trials after the opening walk (10).")
_register("paired_equivalent", ("paper", "fig8", "fig9"), _paired(0.0, 1.0),
          "trials per block (10).")
_register("paired_disjoint", ("paper", "fig8", "fig9"), _paired(0.0, 0.7),
          "trials per block (10).")
_register("paired_interfering", ("paper", "fig8", "fig9"), _paired(0.0, 0.4),
          "trials per block (10).")
_register("psl_sweep", ("paper", "fig10"), _psl_sweep, "trials per psl (10).")
for _n in (6, 8, 10, 15, 20, 10000):
  _register(f"random_psl_n{_n}", ("paper", "fig11", "random"), _random(_n),
            "obstacle trials after the opening walk (500).")
_register("gait_change", ("paper", "fig12"), _gait_change,
          "obstacle trials, split 1:2:2 over the gaits (500).")
_register("size_change", ("paper", "fig12"), _size_change,
          "obstacle trials, split 1:2:2 over the sizes (500); obstacle_height is "
          "ignored.")
_register("gait_change_duty08", ("fig12", "duty08"), _gait_change_duty08,
          "obstacle trials, split 1:2:2 over the gaits (500).")
_register("size_interleaved", ("fig12", "interleaved"), _size_interleaved,
          "obstacle trials (500); obstacle_height is ignored.")
for _order in ("rising", "falling"):
  _register(f"size_change_{_order}", ("fig12", "orders"), _size_order(_order),
            "obstacle trials, split 1:2:2 over the sizes (500); obstacle_height is "
            "ignored.")

# -- Off flat ground (docs/decisions.md, "Off flat ground") -----------------------

ROUGH_TERRAIN = terrain_lib.Terrain(roughness_m=0.002)
SLOPE_TERRAIN = terrain_lib.Terrain(slope_deg=5.0)


def _rough(n_positions):
  def build(n, h, rng):
    """Fig. 11 on rough ground (`terrain`: 2 mm RMS, 4 cm correlation by default,
    redrawn every trial): psl = k/N, k uniform; `num_trials` (500) trials."""
    return schedules.random_psl_block(n_positions, _count(n, 500), rng, h)
  return build


def _slope(n_positions):
  def build(n, h, rng):
    """Fig. 11 on a slope (`terrain`: 5° uphill by default; a negative slope_deg is
    downhill): psl = k/N, k uniform; `num_trials` (500) trials."""
    return schedules.random_psl_block(n_positions, _count(n, 500), rng, h)
  return build


def _varied_bars(n, h, rng):
  """A new bar every trial: height uniform in 0.3-1.5 cm, a box's depth
  log-uniform in 0.2-3 cm, a round pole (diameter = height) one trial in four;
  psl = k/10000; `num_trials` (500) trials after the opening walk."""
  del h
  return schedules.varied_bars(rng, _count(n, 500))


_register("rough_random_psl_n6", ("terrain", "random"), _rough(6),
          "obstacle trials after the opening walk (500).", terrain=ROUGH_TERRAIN)
_register("slope_random_psl_n6", ("terrain", "random"), _slope(6),
          "obstacle trials after the opening walk (500).", terrain=SLOPE_TERRAIN)
_register("varied_bars", ("terrain", "bars"), _varied_bars,
          "obstacle trials (500); obstacle_height is ignored.")

# -- The four-leg tasks: the whole robot crosses (tasks/crossing.py) ---------------

COURSE_BARS = 5              # bars of `course`
COURSE_SPACING = (0.6, 1.0)  # m between successive bars' near faces
# s: 5 bars up to 1 m apart at the slowest adapted stride (≈ 2.3 cm/s), in the limit
# of a one-bar trial each (docs/decisions.md, "Four legs").
_COURSE_TIME_LIMIT = 300.0


def crossing_environment(schedule, environment_kwargs=None, num_bars=1,
                         spacing=COURSE_SPACING, lower=crossing_lib.Lower.NEVER, pause=0.0,
                         **options):
  """An environment running a custom four-leg schedule: bars across both tracks,
  trials that end with the whole robot across (`crossing.Crossing`); `options` as
  `stepover_environment`'s."""
  opts = _custom_options(options, "crossing_environment")
  task = _crossing_task(schedule, opts, num_bars=num_bars, spacing=spacing, lower=lower,
                        pause=pause)
  return _environment(task, opts.random, _time_limit(opts), environment_kwargs)


def _crossing_task(schedule, opts, num_bars=1, spacing=COURSE_SPACING,
                   lower=crossing_lib.Lower.NEVER, pause=0.0, pause_from=0):
  arena = arena_lib.StepOverArena(obstacle_width=arena_lib.FULL_WIDTH, obstacle_y=0.0,
                                  num_obstacles=max(1, int(num_bars)),
                                  terrain=opts.terrain)
  return crossing_lib.Crossing(
      quadruped.Quadruped(), ir_array_lib.IRArray(), arena, schedule=schedule,
      num_bars=num_bars, spacing=spacing, lower=lower, pause=pause,
      pause_from=pause_from, **opts.task_kwargs())


def _register_four_legs(name, tags, build, num_trials_doc, **kwargs):
  _register(name, tags, build, num_trials_doc, four_legs=True, **kwargs)


def _cross_random(n_positions, default):
  def build(n, h, rng):
    return schedules.random_psl_block(n_positions, _count(n, default), rng, h)
  build.__doc__ = (f"All four legs over the bar: psl = k/{n_positions}, k uniform; "
                   f"`num_trials` ({default}) trials after the opening walk.")
  return build


_register_four_legs("cross_single_ap", ("four_legs", "short"), _single_ap,
                    "obstacle trials after the opening walk (10).")
_register_four_legs("cross_random_psl_n6", ("four_legs", "random"),
                    _cross_random(6, 200), "obstacle trials after the opening walk (200).")
_register_four_legs("cross_random_psl_n10000", ("four_legs", "random"),
                    _cross_random(10000, 200),
                    "obstacle trials after the opening walk (200).")


def _course(n, h, rng):
  """A course: 5 bars 0.6-1 m apart in one corridor, every bar crossed in one episode;
  psl = k/10000 for the first; `num_trials` (50) courses after the opening walk."""
  return schedules.random_psl_block(10000, _count(n, 50), rng, h)


_register_four_legs("course", ("four_legs",), _course,
                    "courses after the opening walk (50).", num_bars=COURSE_BARS,
                    spacing=COURSE_SPACING, time_limit=_COURSE_TIME_LIMIT)


def _memory(n, h, rng):
  """McVea & Pearson's memory experiment: the bar is sunk into the floor once both
  fore paws stand past it (or, `lower="before_fore"`, before any fore leg reached
  it), with an optional `pause` in which the robot stands; psl = k/10000;
  `num_trials` (30) trials after the opening walk."""
  return schedules.random_psl_block(10000, _count(n, 30), rng, h)


_register_four_legs("memory_removed", ("four_legs", "memory"), _memory,
                    "trials after the opening walk (30).")

_DOMAINS = {DOMAIN: TASKS}

ALL_TASKS = tuple((domain, name) for domain, tasks in _DOMAINS.items() for name in tasks)
TASKS_BY_DOMAIN = collections.OrderedDict(
    (domain, tuple(tasks)) for domain, tasks in _DOMAINS.items())


def check_task_kwargs(task_name, task_kwargs, base_distance=None):
  """Checks the options of task `task_name` without building it (a step-over task's
  values too; `walk`'s names only).

  Args:
    task_name: a task of the stepover domain.
    task_kwargs: its options.
    base_distance: the `base_distance` option, if given apart (m).

  Raises:
    ValueError: as `load`'s.
  """
  if task_name not in TASKS:
    raise ValueError(f"Unknown task {task_name!r}; allowed: {list(TASKS)}.")
  kwargs = dict(task_kwargs or {})
  if base_distance is not None:
    kwargs["base_distance"] = base_distance
  allowed = set(inspect.signature(TASKS[task_name]).parameters) - {"environment_kwargs"}
  options_lib.refuse_unknown(task_name, kwargs, allowed)
  if task_name != "walk":
    options_lib.TaskOptions.of(task_name, kwargs,
                               memory=options_lib.MEMORY_OPTIONS[0] in allowed,
                               paired=options_lib.PAIRED_OPTIONS[0] in allowed)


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
  options_lib.refuse_unknown(task_name, task_kwargs, allowed)
  return factory(environment_kwargs=environment_kwargs, **task_kwargs)
