"""The options of the suite's step-over tasks (`task_kwargs`), as one dataclass.

Every registered task but `walk` takes the same options; `memory_removed` also takes
`lower`, `pause` and `pause_from`, and the paired tasks `psl_a` and `psl_b`. `TaskOptions` checks every value when it is made, without
building an environment, so a batch refuses a bad option before any worker starts.
"""

import dataclasses
import inspect
import math

import numpy as np

from stepover_suite.common import calibration
from stepover_suite.common import constants
from stepover_suite.common import noise as noise_lib
from stepover_suite.common import terrain as terrain_lib
from stepover_suite.common import timing
from stepover_suite.tasks import base
from stepover_suite.tasks import crossing as crossing_lib
from stepover_suite.tasks import schedules
from stepover_suite.tasks import stepover as stepover_lib

TRIAL_TIME_LIMIT = 120.0   # s: 2 m + a stride at the shortest adapted stride
MEMORY_OPTIONS = ("lower", "pause", "pause_from")   # memory_removed's own
PAIRED_OPTIONS = ("psl_a", "psl_b")   # the paired tasks' own


def check_random(random):
  """`random` as `composer.Environment` takes it; ValueError for anything else."""
  if random is None or isinstance(random, np.random.RandomState):
    return random
  if isinstance(random, (int, np.integer)) and not isinstance(random, bool) and (
      0 <= random < 2**32):
    return int(random)
  raise ValueError(f"random must be a seed (an int in [0, 2**32)), a "
                   f"numpy.random.RandomState or None, got {random!r}.")


def check_time_limit(time_limit):
  if isinstance(time_limit, bool) or not isinstance(time_limit, (int, float)) or not (
      time_limit > 0):
    raise ValueError(f"time_limit must be a positive number of seconds (or inf), got "
                     f"{time_limit!r}.")
  return float(time_limit)


@dataclasses.dataclass(frozen=True)
class TaskOptions:
  """The options of a step-over task.

  Attributes:
    random: seed (int; also seeds the schedule), `np.random.RandomState` or None.
    num_trials: the schedule's length option (None: the task's default).
    base_distance: toe-to-obstacle distance at psl = 0, m (the paper's 2 m).
    obstacle_height: m, in (0, 0.05).
    noise: sensor and actuator noise (`True`: the documented defaults; a dict or a
      `noise.Noise`; `False`: none).
    d_trig: trigger distance of the step-over cue, m.
    nominal_stride: psl's unit, m: one number, a dict by gait, or None for the
      shipped calibration table (`calibration.nominal_stride`).
    start_jitter: half-width of the seeded start placement error, m (0: none).
    oracle: also observe the privileged `oracle_bar_shortening` (the oracle-detector
      ablation) and `oracle_bar_gap` (the `oracle` planner's bar distance).
    physics_timestep, control_timestep: s.
    time_limit: per trial, s (None: the task's default).
    lower: `memory_removed`: `after_fore` (the memory) or `before_fore` (the control:
      seen, never stepped over).
    pause: `memory_removed`: s the robot stands from the lowering.
    pause_from: `memory_removed`: the first trial (schedule index, the opening walk
      0) that pauses; the trials before lower the bar without a pause.
    psl_a, psl_b: the paired tasks: the two start positions, in [0, 1] (None: the
      task's own pair).
    terrain: the ground, a `terrain.Terrain` or a dict of its fields (roughness_m,
      correlation_m, slope_deg); None: the task's own (flat but for the rough and
      slope tasks).
    sensor_faults: the IR array's miscalibration, a `terrain.SensorFaults` or a dict
      of its fields (gain_sd, offset_m, drift_m); None: none.
  """
  random: object = None
  num_trials: int = None
  base_distance: float = 2.0
  obstacle_height: float = schedules.PAPER_HEIGHT
  noise: object = True
  d_trig: float = constants.DEFAULT_D_TRIG
  nominal_stride: object = None
  start_jitter: float = stepover_lib.DEFAULT_START_JITTER
  oracle: bool = False
  physics_timestep: float = timing.DEFAULT_PHYSICS_TIMESTEP
  control_timestep: float = timing.DEFAULT_CONTROL_TIMESTEP
  time_limit: float = None
  lower: str = crossing_lib.Lower.AFTER_FORE
  pause: float = 0.0
  pause_from: int = 0
  psl_a: float = None
  psl_b: float = None
  terrain: object = None
  sensor_faults: object = None

  def __post_init__(self):
    check_random(self.random)
    n = self.num_trials
    if n is not None and (isinstance(n, bool) or not isinstance(n, (int, np.integer))
                          or n < 1):
      raise ValueError(f"num_trials must be a positive integer, got {n!r}.")
    h = self.obstacle_height
    if isinstance(h, bool) or not (isinstance(h, (int, float)) and math.isfinite(h)
                                   and 0 < h < 0.05):
      raise ValueError(f"obstacle_height must be a number of metres in (0, 0.05), got "
                       f"{h!r}.")
    noise_lib.make_noise(self.noise)
    stepover_lib.check_options(base_distance=self.base_distance, d_trig=self.d_trig,
                               start_jitter=self.start_jitter,
                               nominal_stride=self.nominal_stride, oracle=self.oracle)
    base.check_timesteps(self.physics_timestep, self.control_timestep)
    if self.nominal_stride is None:   # the shipped table has this physics step
      calibration.nominal_stride("default", self.physics_timestep)
    if self.time_limit is not None:
      check_time_limit(self.time_limit)
    object.__setattr__(self, "lower", crossing_lib.check_lowering(self.lower, self.pause,
                                                                  self.pause_from))
    object.__setattr__(self, "terrain", terrain_lib.make_terrain(self.terrain))
    object.__setattr__(self, "sensor_faults", terrain_lib.make_faults(self.sensor_faults))
    for name in PAIRED_OPTIONS:
      v = getattr(self, name)
      if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))
                            or not 0.0 <= v <= 1.0):
        raise ValueError(f"{name} must be a start position in [0, 1], got {v!r}.")

  @classmethod
  def of(cls, task_name, kwargs, memory=False, paired=False):
    """The options of task `task_name` from its `task_kwargs`.

    Raises:
      ValueError: an option the task does not take (naming those it takes), or a
        value out of its range.
    """
    refuse_unknown(task_name, kwargs, names(memory, paired))
    return cls(**kwargs)

  def task_kwargs(self):
    """The options the tasks' constructors take (`stepover.StepOver`'s)."""
    return {"base_distance": self.base_distance, "d_trig": self.d_trig,
            "noise": self.noise, "physics_timestep": self.physics_timestep,
            "control_timestep": self.control_timestep,
            "nominal_stride": self.nominal_stride, "start_jitter": self.start_jitter,
            "oracle": self.oracle, "sensor_faults": self.sensor_faults}


def refuse_unknown(task_name, kwargs, allowed):
  """ValueError naming the options in `kwargs` that are not `allowed`, and those that
  are."""
  unknown = set(kwargs) - set(allowed)
  if unknown and unknown <= set(MEMORY_OPTIONS):
    raise ValueError(f"{' and '.join(sorted(unknown))}: options of memory_removed, "
                     f"not of {task_name}.")
  if unknown and unknown <= set(PAIRED_OPTIONS):
    raise ValueError(f"{' and '.join(sorted(unknown))}: options of the paired tasks, "
                     f"not of {task_name}.")
  if unknown:
    raise ValueError(f"Unknown task_kwargs {sorted(unknown)} for task {task_name!r}; "
                     f"allowed: {sorted(allowed)}.")


def _takes(name, memory, paired):
  return ((memory or name not in MEMORY_OPTIONS)
          and (paired or name not in PAIRED_OPTIONS))


def names(memory=False, paired=False):
  """The option names of a step-over task (with `memory_removed`'s if `memory`, the
  paired tasks' if `paired`)."""
  return tuple(f.name for f in dataclasses.fields(TaskOptions)
               if _takes(f.name, memory, paired))


def signature(memory=False, time_limit=TRIAL_TIME_LIMIT, paired=False, terrain=None):
  """The keyword signature of a registered task's factory: its options, their
  defaults (`time_limit` and `terrain`: the task's own), and `environment_kwargs`."""
  params = []
  own = {"time_limit": time_limit, "terrain": terrain}
  for f in dataclasses.fields(TaskOptions):
    if _takes(f.name, memory, paired):
      default = own.get(f.name, f.default)
      params.append(inspect.Parameter(f.name, inspect.Parameter.KEYWORD_ONLY,
                                      default=default))
  params.append(inspect.Parameter("environment_kwargs", inspect.Parameter.KEYWORD_ONLY,
                                  default=None))
  return inspect.Signature(params)
