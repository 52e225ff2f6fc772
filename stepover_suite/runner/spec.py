"""What a batch run runs: `BatchSpec` (one task's repeats, checked when made) and
`RepeatJob` (one repeat, as a worker runs it)."""

import dataclasses
import os

import numpy as np

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.common import overrides
from stepover_suite.controllers import params as params_lib
from stepover_suite.runner import video

RUN_FLAGS = ("task", "controller", "repeats", "trials", "seed", "trace_cell",
             "base_distance", "video_trials", "params", "task_options", "policy",
             "crossing_params", "initial_state")
# Task options a batch sets through its own fields, not `task_options`.
_OWN_TASK_OPTIONS = ("random", "num_trials", "base_distance", "environment_kwargs")
AUTO_CELL = "auto"
# Controllers with the learning layers (LearningParams, traces).
LEARNERS = ("learning", "crossing")
# Controllers that read the task's privileged observations (the task option oracle).
PRIVILEGED = ("oracle",)
# Controllers that run a saved policy (`policy`).
POLICIES = ("ppo",)


def parse_trace_cell(value):
  """None, `"auto"` or a 1-based (i, j) cell from 'i,j' text or a pair.

  Raises:
    ValueError: anything else, or a cell outside 1..10 x 1..16.
  """
  if value is None or value == AUTO_CELL:
    return value
  try:
    i, j = (int(v) for v in (value.split(",") if isinstance(value, str) else value))
  except (TypeError, ValueError):
    raise ValueError(f"trace_cell must be 'auto' or 'i,j' (1-based sensor and phase), "
                     f"got {value!r}.") from None
  if not (1 <= i <= 10 and 1 <= j <= 16):
    raise ValueError(f"trace_cell must have 1 <= i <= 10 and 1 <= j <= 16, got {value!r}.")
  return (i, j)


def positive_int(name, value, allow_none=False, low=1):
  """`value` as an int; ValueError naming `name` unless it is an integer >= `low`
  (or None with `allow_none`)."""
  if value is None and allow_none:
    return None
  if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
    raise ValueError(f"{name} must be an integer >= {low}, got {value!r}.")
  return int(value)


@dataclasses.dataclass(frozen=True)
class BatchSpec:
  """What a batch run runs: `repeats` repeats of one task's schedule.

  Attributes:
    task: a task of the stepover domain.
    controller: `learning`, `cpg`, `oracle` (the task's privileged observations are
      switched on for it), `ppo` (with `policy`) or `crossing` (the four-leg tasks).
    repeats: repeats, each with a fresh learner and its own seed.
    trials: the task's `num_trials` option (None: the task's default).
    seed: root seed; repeat r's seed is `repeat_seeds(seed, repeats)[r]`.
    trace_cell: None, `"auto"` or a 1-based (i, j) cell to trace (`traces.parquet`).
    base_distance: the task's `base_distance` option, m (None: its default).
    video_trials: trial indices of every repeat to film (0 is the opening walk).
    params: `LearningParams` overrides of the learning controller, 'name=value,...'
      (None: the defaults), e.g. 'gate_reflex=false' for an ablation.
    task_options: the task's other options, 'name=value,...' (None: its defaults),
      e.g. 'oracle=true' or 'start_jitter=0'.
    policy: the `ppo` controller's saved policy (a `.zip` path).
    crossing_params: `CrossingParams` overrides of the `crossing` controller,
      'name=value,...' (None: the defaults), e.g. 'height_ref=0'.
    initial_state: a learner batch's run directory: repeat r's learner starts from
      its repeat r's final state (`states/repeat_r.npz`) instead of zeros (None:
      fresh). Its LearningParams must be the run's; CrossingParams may differ.
  """
  task: str
  controller: str = "learning"
  repeats: int = 1
  trials: int = None
  seed: int = 0
  trace_cell: object = None
  base_distance: float = None
  video_trials: frozenset = frozenset()
  params: str = None
  task_options: str = None
  policy: str = None
  crossing_params: str = None
  initial_state: str = None

  def __post_init__(self):
    tasks = suite.TASKS_BY_DOMAIN[suite.DOMAIN]
    if self.task not in tasks:
      raise ValueError(f"Unknown task {self.task!r}; allowed: {list(tasks)}.")
    if self.controller not in controllers.CONTROLLERS:
      raise ValueError(f"Unknown controller {self.controller!r}; allowed: "
                       f"{list(controllers.CONTROLLERS)}.")
    set_ = lambda k, v: object.__setattr__(self, k, v)  # frozen
    set_("repeats", positive_int("repeats", self.repeats))
    set_("trials", positive_int("trials", self.trials, allow_none=True))
    set_("seed", positive_int("seed", self.seed, low=0))
    set_("trace_cell", parse_trace_cell(self.trace_cell))
    if self.base_distance is not None:
      if isinstance(self.base_distance, bool) or not (
          isinstance(self.base_distance, (int, float)) and self.base_distance > 0
          and np.isfinite(self.base_distance)):
        raise ValueError(f"base_distance must be positive (metres), got "
                         f"{self.base_distance!r}.")
      set_("base_distance", float(self.base_distance))
    trials = self.video_trials
    set_("video_trials", video.parse_trials(trials) if trials is None
         or isinstance(trials, str) else frozenset(int(t) for t in trials))
    set_("params", overrides.as_text(self.params))
    set_("task_options", overrides.as_text(self.task_options))
    set_("crossing_params", overrides.as_text(self.crossing_params))
    if (self.crossing_params is not None
        and self.controller not in controllers.FOUR_LEG_CONTROLLERS):
      raise ValueError(f"crossing_params override the four-leg controllers' "
                       f"CrossingParams ({list(controllers.FOUR_LEG_CONTROLLERS)}); the "
                       f"{self.controller!r} controller has none.")
    if self.params is not None and self.controller not in LEARNERS:
      raise ValueError(f"params override the learning controllers' LearningParams "
                       f"({list(LEARNERS)}); the {self.controller!r} controller has "
                       "none.")
    if (self.policy is None) == (self.controller in POLICIES):
      raise ValueError(f"policy (a saved policy's path) goes with the {list(POLICIES)} "
                       f"controllers, and they need one; got controller "
                       f"{self.controller!r}, policy {self.policy!r}.")
    if self.initial_state is not None:
      if not isinstance(self.initial_state, (str, os.PathLike)):
        raise ValueError(f"initial_state must be a run directory, got "
                         f"{self.initial_state!r}.")
      if self.controller not in LEARNERS:
        raise ValueError(f"initial_state starts a learner ({list(LEARNERS)}) from a "
                         f"trained state; the {self.controller!r} controller has none.")
      set_("initial_state", os.fspath(self.initial_state))
    if self.policy is not None:
      set_("policy", str(self.policy))
      if not os.path.isfile(self.policy):
        raise ValueError(f"policy {self.policy!r}: no such file (a policy saved by "
                         "python -m stepover_suite.train_ppo, e.g. RUN_DIR/final.zip).")
    four_legs = list(suite.TASKS.tagged("four_legs"))
    if self.controller in controllers.FOUR_LEG_CONTROLLERS and self.task not in four_legs:
      raise ValueError(f"the {self.controller!r} controller needs a four-leg task "
                       f"({', '.join(four_legs)}), got {self.task!r}.")
    self.learning_params()      # refusals now, not in a worker
    crossing_params(self.crossing_params)
    suite.check_task_kwargs(self.task, self.task_kwargs(), self.base_distance)

  def learning_params(self):
    """The `LearningParams` of the run (None: the controller's defaults)."""
    return learning_params(self.params)

  def task_kwargs(self):
    """{option: value} of `task_options`."""
    return task_kwargs(self.task, self.task_options)

  def as_flags(self):
    """The spec as the run's flags (run.json; text as on the command line)."""
    cell = self.trace_cell
    # crossing_params and initial_state only when set: the run.json of runs made
    # before them stay valid.
    extra = {k: getattr(self, k) for k in ("crossing_params", "initial_state")
             if getattr(self, k) is not None}
    return {**extra, "task": self.task, "controller": self.controller, "repeats": self.repeats,
            "trials": self.trials, "seed": self.seed,
            "trace_cell": cell if cell is None or cell == AUTO_CELL
                          else f"{cell[0]},{cell[1]}",
            "base_distance": self.base_distance,
            "video_trials": ",".join(str(t) for t in sorted(self.video_trials)) or None,
            "params": self.params, "task_options": self.task_options,
            "policy": self.policy}

  @classmethod
  def from_flags(cls, run_flags):
    """A spec from a flags dict (`RUN_FLAGS` keys; missing ones take the defaults)."""
    unknown = set(run_flags) - set(RUN_FLAGS)
    if unknown:
      raise ValueError(f"Unknown batch fields {sorted(unknown)}; allowed: {list(RUN_FLAGS)}.")
    return cls(**{k: v for k, v in run_flags.items() if v is not None})


def learning_params(text):
  """`LearningParams` from a batch's `params` text (None for None)."""
  if text is None:
    return None
  return overrides.dataclass_from_text(params_lib.LearningParams, text, "params")


def crossing_params(text):
  """`CrossingParams` from a batch's `crossing_params` text (None for None)."""
  if text is None:
    return None
  return overrides.dataclass_from_text(params_lib.CrossingParams, text,
                                       "crossing_params")


def task_kwargs(task, text):
  """{option: value} of a batch's `task_options` text for `task`."""
  return overrides.options_from_text(suite.TASKS[task], text, "task_options",
                                     exclude=_OWN_TASK_OPTIONS)


def as_spec(spec):
  """A `BatchSpec` from a spec or a flags dict."""
  return spec if isinstance(spec, BatchSpec) else BatchSpec.from_flags(dict(spec))


@dataclasses.dataclass(frozen=True)
class RepeatJob:
  """One repeat of a batch, as a worker runs it."""
  task: str
  controller: str
  repeat: int
  seed: int
  num_trials: int = None
  base_distance: float = None
  trace_cell: object = None          # None, "auto" or a 1-based (i, j)
  video_trials: frozenset = frozenset()
  video_dir: str = None
  progress_path: str = None
  params: str = None
  task_options: str = None
  policy: str = None
  crossing_params: str = None
  initial_state: str = None   # the run whose repeat's state it starts from (None: fresh)


def repeat_seeds(seed, repeats):
  """Per-repeat seeds from `SeedSequence(seed)` (stable for any `repeats`)."""
  children = np.random.SeedSequence(seed).spawn(repeats)
  return [int(c.generate_state(1, dtype=np.uint32)[0]) for c in children]
