"""What parameter searches and sensitivity sweeps share: parameters, metrics, evaluation.

A *parameter* is a named field of `LearningParams` (`alpha_stm`, `gain_a`, `th`, …),
`CPGParams` (`reflex_knee_factor`, …), the tasks' `Noise` (`ir_m`, `hip_rad`,
`actuator_rad`), the trigger distance `d_trig`, or the IR beams' geometry (`ir_near`,
`ir_far`: floor hits of the nearest and farthest beam, m ahead of the bracket, the
other beams evenly between). A name may be qualified (`learning.th`).

A *metric* is computed from the trials of an experiment run with those parameters, on
one seed (`METRICS`); an evaluation averages each over its seeds. Every metric is a
loss (lower is better); the objective is a weighted sum of losses.

`evaluate(params, metrics, seed)` runs what the metrics need for one seed and returns
{metric: value}. It builds its environments from `suite.stepover_environment` and the
schedules, and its controller with `controllers.make`, so that every parameter reaches
the place it acts.
"""

import dataclasses
import enum
import math
import time

import numpy as np

from stepover_suite import controllers
from stepover_suite.common import constants
from stepover_suite.common import metrics
from stepover_suite.runner import experiment
from stepover_suite.common import noise as noise_lib
from stepover_suite import suite
from stepover_suite.controllers import cpg as cpg_lib
from stepover_suite.controllers import params as params_lib
from stepover_suite.tasks import schedules

_IR_DEFAULTS = {"ir_near": 0.08, "ir_far": 0.30}   # the MJCF's beams, m
_GROUPS = {
    "learning": params_lib.LearningParams,
    "cpg": cpg_lib.CPGParams,
    "noise": noise_lib.Noise,
}
_SKIP = {"learning": {"n_sensors", "n_phases"}, "cpg": {"hip_offsets_deg",
                                                        "knee_flex_sign", "n_phases",
                                                        "dt"}}


@dataclasses.dataclass(frozen=True)
class Parameter:
  """One tunable parameter: its group, name, default and kind (float, int, bool or an
  enum's values)."""
  group: str
  name: str
  default: object
  kind: object

  @property
  def qualified(self):
    return f"{self.group}.{self.name}"


def _parameters():
  out = {}
  for group, cls in _GROUPS.items():
    defaults = cls()
    for f in dataclasses.fields(cls):
      if f.name in _SKIP.get(group, ()):
        continue
      value = getattr(defaults, f.name)
      out[f.name] = Parameter(group, f.name, value, type(value))
  out["d_trig"] = Parameter("task", "d_trig", constants.DEFAULT_D_TRIG, float)
  for name, value in _IR_DEFAULTS.items():
    out[name] = Parameter("ir", name, value, float)
  return out


PARAMETERS = _parameters()


def parameter(name):
  """The `Parameter` called `name` (plain or qualified); ValueError naming the allowed."""
  plain = name.split(".", 1)[1] if "." in name else name
  found = PARAMETERS.get(plain)
  if found is None or ("." in name and found.qualified != name):
    raise ValueError(f"Unknown parameter {name!r}; allowed: "
                     f"{', '.join(sorted(PARAMETERS))} (or qualified, e.g. learning.th).")
  return found


def check_values(values):
  """Builds everything `values` ({name: value}) configures; ValueError (naming the
  field and what is allowed) if a value is outside what its parameter takes."""
  configure(values)


def configure(values):
  """(task kwargs, controller kwargs) for {name: value}: the defaults elsewhere."""
  by_group = {g: {} for g in list(_GROUPS) + ["task", "ir"]}
  for name, value in values.items():
    p = parameter(name)
    if isinstance(p.default, enum.Enum):
      value = type(p.default)(value)
    elif p.kind is int and not isinstance(value, bool):
      if float(value) != int(value):
        raise ValueError(f"{p.name} takes whole numbers, got {value!r}.")
      value = int(value)
    elif p.kind is bool:
      value = bool(value)
    else:
      value = float(value)
    by_group[p.group][p.name] = value
  learning = params_lib.LearningParams(**by_group["learning"])
  cpg = cpg_lib.CPGParams(**by_group["cpg"])
  noise = noise_lib.Noise(**by_group["noise"])
  near = by_group["ir"].get("ir_near", _IR_DEFAULTS["ir_near"])
  far = by_group["ir"].get("ir_far", _IR_DEFAULTS["ir_far"])
  if not 0 < near < far:
    raise ValueError(f"IR beams need 0 < ir_near < ir_far (m), got {near} and {far}.")
  d_trig = by_group["task"].get("d_trig", constants.DEFAULT_D_TRIG)
  if not (math.isfinite(d_trig) and d_trig > 0):
    raise ValueError(f"d_trig must be a positive number of metres, got {d_trig!r}.")
  task = {"noise": noise, "d_trig": d_trig,
          "ir_hit_distances": None if "ir_near" not in by_group["ir"]
          and "ir_far" not in by_group["ir"] else tuple(np.linspace(near, far, 10))}
  return task, {"params": learning, "cpg_params": cpg}


# -- Metrics ------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Metric:
  """A loss from one experiment of one seed. `experiment` names what it needs."""
  name: str
  experiment: str
  description: str


METRICS = {m.name: m for m in (
    Metric("single_ap_failed", "single_ap",
           "single_ap: failed trials before the first clean one (all if none)"),
    Metric("single_ap_unclean_after", "single_ap",
           "single_ap: share of trials after the first clean one that are not clean "
           "(1 if none)"),
    Metric("paired_replay_signals", "paired_disjoint",
           "paired_disjoint: learning signals in the replay blocks a' and b'"),
    Metric("interfering_no_relearn", "paired_interfering",
           "paired_interfering: 1 if the replay a' had no learning signal (a, unlearned "
           "by b, should be re-learned), else 0"),
    Metric("random_unclean_last", "random_psl_n6",
           "random_psl_n6: share of the last 50 obstacle trials not clean"),
    Metric("false_per_100", "flat",
           "flat ground after the opening walk: strides with a detection per 100"),
)}

@dataclasses.dataclass(frozen=True)
class Scale:
  """How much of each experiment an evaluation runs.

  Attributes:
    single_ap_trials: obstacle trials of single_ap.
    paired_trials: trials per block of paired_disjoint and paired_interfering.
    random_trials: obstacle trials of random_psl_n6 (the task's: 500).
    flat_walks: 2 m walks after the opening one, for false detections.
    base_distance: toe-to-bar distance at psl 0, m (the paper's 2 m).
  """
  single_ap_trials: int = 20
  paired_trials: int = 10
  random_trials: int = 150
  flat_walks: int = 4
  base_distance: float = 2.0


FULL = Scale()
# A smoke-test scale (tests, a first look): seconds per evaluation, not for results.
QUICK = Scale(single_ap_trials=3, paired_trials=2, random_trials=6, flat_walks=1,
              base_distance=0.3)


def _schedule(name, seed, scale):
  if name == "single_ap":
    return schedules.single_ap(scale.single_ap_trials)
  if name == "paired_disjoint":
    return schedules.paired(0.0, 0.7, n=scale.paired_trials)
  if name == "paired_interfering":
    return schedules.paired(0.0, 0.4, n=scale.paired_trials)
  if name == "random_psl_n6":
    return schedules.random_psl_block(6, scale.random_trials,
                                      np.random.default_rng(seed))
  if name == "flat":
    return schedules.fresh(schedules.repeat_psl(0.0, scale.flat_walks, 0.0))
  raise ValueError(f"Unknown experiment {name!r}.")


def _run(name, seed, task_kwargs, controller_kwargs, scale):
  env = suite.stepover_environment(_schedule(name, seed, scale), random=seed,
                                   base_distance=scale.base_distance, **task_kwargs)
  ctrl = controllers.make("learning", env, **controller_kwargs)
  strides = []

  def keep_strides(row):
    if row["trial"] > 0 and row["obstacle_height_m"] == 0:
      strides.extend(ctrl.stride_records())
  trials, _ = experiment.run_trials(env, ctrl, task_name=name, seed=seed,
                                    on_trial=keep_strides)
  return trials, strides


def _losses(name, trials, strides, scale):
  obstacle = [t for t in trials if t["obstacle_height_m"] > 0]
  outcomes = np.array([t["outcome"] for t in obstacle])
  if name == "single_ap":
    after = metrics.clean_after_first(outcomes)
    return {"single_ap_failed": float(metrics.failed_before_clean(outcomes,
                                                                  len(outcomes))),
            "single_ap_unclean_after": 1.0 - after if np.isfinite(after) else 1.0}
  if name == "paired_disjoint":
    n = scale.paired_trials
    deltas = np.array([t["delta"] for t in trials[1:]])   # a, b, 5 walks, a', b'
    return {"paired_replay_signals": float(np.count_nonzero(deltas[2 * n + 5:]))}
  if name == "paired_interfering":
    n = scale.paired_trials
    deltas = np.array([t["delta"] for t in trials[1:]])   # a, b, 5 walks, a', b'
    return {"interfering_no_relearn": float(not np.any(deltas[2 * n + 5:3 * n + 5]))}
  if name == "random_psl_n6":
    return {"random_unclean_last": 1.0 - metrics.clean_last(outcomes, 50)}
  flagged = sum(1 for s in strides if s["n_detections"] > 0)
  return {"false_per_100": 100.0 * flagged / max(len(strides), 1)}


def evaluate(values, metrics, seed, scale=FULL):
  """({metric: loss}, wall time s) of the parameters {name: value} on one seed."""
  task_kwargs, controller_kwargs = configure(values)
  start = time.perf_counter()
  out = {}
  for name in dict.fromkeys(METRICS[m].experiment for m in metrics):
    trials, strides = _run(name, seed, task_kwargs, controller_kwargs, scale)
    out.update(_losses(name, trials, strides, scale))
  return {m: out[m] for m in metrics}, time.perf_counter() - start


def parse_weights(text):
  """{metric: weight} from 'name=w,name=w' (every metric named must exist)."""
  weights = {}
  for item in [t for t in (text or "").split(",") if t.strip()]:
    name, sep, value = item.partition("=")
    name = name.strip()
    if not sep or name not in METRICS:
      raise ValueError(f"--weights wants metric=weight items, got {item!r}; metrics: "
                       f"{', '.join(METRICS)}.")
    try:
      weights[name] = float(value)
    except ValueError:
      raise ValueError(f"--weights: the weight of {name} must be a number, got "
                       f"{value!r}.") from None
  if not weights:
    raise ValueError(f"--weights names no metric; metrics: {', '.join(METRICS)}.")
  return weights


def objective(losses, weights):
  return float(sum(weights[m] * losses[m] for m in weights))
