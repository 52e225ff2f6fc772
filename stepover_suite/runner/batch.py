"""Batch runs as a library: repeats of one task's schedule, in parallel, as tables.

`run_batch(spec, output_dir, ...)` with a `BatchSpec` is what
`python -m stepover_suite.run` calls (see there for the command line);
`stepover_suite.studies.reproduce` calls `run_batches` for every task.
A repeat is written atomically, as its own parquet files under `parts/`, when it
finishes; a restarted run with `resume=True` runs only the missing repeats.
"""


import concurrent.futures
import dataclasses
import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
from absl import app

from stepover_suite.runner import cli
from stepover_suite import controllers
from stepover_suite.runner import executors
from stepover_suite.common import overrides
from stepover_suite.runner import experiment
from stepover_suite.runner import progress as progress_lib
from stepover_suite import suite
from stepover_suite.runner import video
from stepover_suite.controllers import learning
from stepover_suite.controllers import params as params_lib

RUN_FLAGS = ("task", "controller", "repeats", "trials", "seed", "trace_cell",
             "base_distance", "video_trials", "params", "task_options")
# Task options a batch sets through its own fields, not `task_options`.
_OWN_TASK_OPTIONS = ("random", "num_trials", "base_distance", "environment_kwargs")
AUTO_CELL = "auto"
# Controllers with the learning layers (LearningParams, traces).
_LEARNERS = ("learning", "crossing")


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


def _positive_int(name, value, allow_none=False, low=1):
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
    controller: `learning`, `cpg` or `crossing` (the four-leg tasks).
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

  def __post_init__(self):
    tasks = suite.TASKS_BY_DOMAIN[suite.DOMAIN]
    if self.task not in tasks:
      raise ValueError(f"Unknown task {self.task!r}; allowed: {list(tasks)}.")
    if self.controller not in controllers.CONTROLLERS:
      raise ValueError(f"Unknown controller {self.controller!r}; allowed: "
                       f"{list(controllers.CONTROLLERS)}.")
    set_ = lambda k, v: object.__setattr__(self, k, v)  # frozen
    set_("repeats", _positive_int("repeats", self.repeats))
    set_("trials", _positive_int("trials", self.trials, allow_none=True))
    set_("seed", _positive_int("seed", self.seed, low=0))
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
    if self.params is not None and self.controller not in _LEARNERS:
      raise ValueError(f"params override the learning controllers' LearningParams "
                       f"({list(_LEARNERS)}); the {self.controller!r} controller has "
                       "none.")
    self.learning_params()      # refusals now, not in a worker
    if self.task_options is not None:   # the task checks its options' values
      suite.load(suite.DOMAIN, self.task, task_kwargs={"num_trials": 1,
                                                       **self.task_kwargs()}).close()

  def learning_params(self):
    """The `LearningParams` of the run (None: the controller's defaults)."""
    return _learning_params(self.params)

  def task_kwargs(self):
    """{option: value} of `task_options`."""
    return _task_kwargs(self.task, self.task_options)

  def as_flags(self):
    """The spec as the run's flags (run.json; text as on the command line)."""
    cell = self.trace_cell
    return {"task": self.task, "controller": self.controller, "repeats": self.repeats,
            "trials": self.trials, "seed": self.seed,
            "trace_cell": cell if cell is None or cell == AUTO_CELL
                          else f"{cell[0]},{cell[1]}",
            "base_distance": self.base_distance,
            "video_trials": ",".join(str(t) for t in sorted(self.video_trials)) or None,
            "params": self.params, "task_options": self.task_options}

  @classmethod
  def from_flags(cls, run_flags):
    """A spec from a flags dict (`RUN_FLAGS` keys; missing ones take the defaults)."""
    unknown = set(run_flags) - set(RUN_FLAGS)
    if unknown:
      raise ValueError(f"Unknown batch fields {sorted(unknown)}; allowed: {list(RUN_FLAGS)}.")
    return cls(**{k: v for k, v in run_flags.items() if v is not None})


def _learning_params(text):
  """`LearningParams` from a batch's `params` text (None for None)."""
  if text is None:
    return None
  return overrides.dataclass_from_text(params_lib.LearningParams, text, "params")


def _task_kwargs(task, text):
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


def repeat_seeds(seed, repeats):
  """Per-repeat seeds from `SeedSequence(seed)` (stable for any `repeats`)."""
  children = np.random.SeedSequence(seed).spawn(repeats)
  return [int(c.generate_state(1, dtype=np.uint32)[0]) for c in children]


def _environment(job):
  kwargs = {"random": job.seed}
  if job.num_trials is not None:
    kwargs["num_trials"] = job.num_trials
  if job.base_distance is not None:
    kwargs["base_distance"] = job.base_distance
  kwargs.update(_task_kwargs(job.task, job.task_options))
  return suite.load(suite.DOMAIN, job.task, task_kwargs=kwargs)


def run_repeat(job):
  """One repeat: returns (trials, strides, traces, patterns, legs) DataFrames (traces
  and patterns None without --trace_cell, legs None but for a four-leg task)."""
  env = _environment(job)
  trace = job.trace_cell is not None and job.controller in _LEARNERS
  options = {"trace": True} if trace else {}
  if job.params is not None:
    options["params"] = _learning_params(job.params)
  ctrl = controllers.make(job.controller, env, **options)
  traces, patterns = [], []
  progress_lib.note(job.progress_path)   # a fresh start, also on --resume

  def collect(row):
    progress_lib.note(job.progress_path, {"trial": row["trial"], "outcome": row["outcome"],
                                          "wall_s": row["wall_time_s"]})
    if trace:
      for t in ctrl.trace_records():
        traces.append({"trial": row["trial"], **t})
      counts = ctrl.activation_pattern()
      for i, j in zip(*np.nonzero(counts)):
        patterns.append({"task": job.task, "repeat": job.repeat, "trial": row["trial"],
                         "psl": row["psl"], "i": int(i) + 1, "j": int(j) + 1,
                         "count": int(counts[i, j])})

  recorder = None
  if job.video_trials:
    recorder = video.TrialRecorder(job.video_trials, job.video_dir, repeat=job.repeat)
  leg_rows = []
  trial_rows, stride_rows = experiment.run_trials(
      env, ctrl, task_name=job.task, repeat=job.repeat, seed=job.seed,
      on_trial=collect, recorder=recorder, leg_rows=leg_rows)
  trials = pd.DataFrame(trial_rows, columns=list(experiment.TRIAL_COLUMNS))
  strides = pd.DataFrame(stride_rows, columns=list(experiment.STRIDE_COLUMNS))
  legs = (pd.DataFrame(leg_rows, columns=list(experiment.LEG_COLUMNS))
          if hasattr(env.task, "leg_records") else None)
  if not trace:
    return trials, strides, None, None, legs
  obstacle_trials = set(trials.loc[trials["obstacle_height_m"] > 0, "trial"])
  return (trials, strides, _trace_table(job, traces, obstacle_trials),
          pd.DataFrame(patterns, columns=["task", "repeat", "trial", "psl", "i", "j",
                                          "count"]), legs)


def _trace_table(job, traces, obstacle_trials):
  """The trace of the chosen cell; `auto`: the cell that fired most in obstacle trials
  (the opening walk, where the untrained forward model flags every cell, not counted)."""
  if not traces:
    return pd.DataFrame()
  if job.trace_cell == AUTO_CELL:
    approach = [t for t in traces if t["trial"] in obstacle_trials] or traces
    cell, _ = learning.cell_trace(approach)
  else:
    cell = job.trace_cell
  (i, j), rows = learning.cell_trace(traces, cell)
  table = pd.DataFrame(rows)
  table.insert(0, "trial", [t["trial"] for t in traces])
  table.insert(0, "repeat", job.repeat)
  table.insert(0, "task", job.task)
  table["cell_i"], table["cell_j"] = i, j
  return table


def _part(output_dir, repeat, kind):
  return os.path.join(output_dir, "parts", f"repeat_{repeat:05d}.{kind}.parquet")


def _progress_path(output_dir, repeat):
  """Per-trial progress of a running repeat: one JSON line per trial."""
  return os.path.join(output_dir, "parts", f"repeat_{repeat:05d}.progress")


def write_repeat(output_dir, repeat, tables):
  """Writes one repeat's tables atomically (temporary file, then rename)."""
  trials, strides, traces, patterns, legs = tables
  os.makedirs(os.path.join(output_dir, "parts"), exist_ok=True)
  # The trials part is renamed last: its presence marks the repeat as done.
  for kind, table in (("strides", strides), ("traces", traces), ("patterns", patterns),
                      ("legs", legs), ("trials", trials)):
    if table is None:
      continue
    path = _part(output_dir, repeat, kind)
    tmp = path + ".tmp"
    table.to_parquet(tmp, index=False)
    os.replace(tmp, path)


def done_repeats(output_dir):
  parts = os.path.join(output_dir, "parts")
  if not os.path.isdir(parts):
    return set()
  return {int(name.split("_")[1].split(".")[0]) for name in os.listdir(parts)
          if name.endswith(".trials.parquet")}


def merge(output_dir, repeats):
  """Concatenates the parts of repeats 0..repeats-1 into the run's tables."""
  for kind in ("trials", "strides", "traces", "patterns", "legs"):
    paths = [_part(output_dir, r, kind) for r in range(repeats)]
    paths = [p for p in paths if os.path.exists(p)]
    if not paths:
      continue
    table = pd.concat([pd.read_parquet(p) for p in paths], ignore_index=True)
    tmp = os.path.join(output_dir, f"{kind}.parquet.tmp")
    table.to_parquet(tmp, index=False)
    os.replace(tmp, os.path.join(output_dir, f"{kind}.parquet"))


def _versions():
  import dm_control  # pylint: disable=g-import-not-at-top
  import mujoco  # pylint: disable=g-import-not-at-top
  try:
    from importlib import metadata  # pylint: disable=g-import-not-at-top
    ours = metadata.version("stepover_suite")
  except Exception:  # pylint: disable=broad-except
    ours = "unknown"
  return {"stepover_suite": ours, "mujoco": mujoco.__version__,
          "dm_control": getattr(dm_control, "__version__", "unknown"),
          "numpy": np.__version__, "pandas": pd.__version__,
          "python": sys.version.split()[0]}


def _git_revision():
  try:
    return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                          cwd=os.path.dirname(__file__), check=True).stdout.strip()
  except (OSError, subprocess.CalledProcessError):
    return None


def prepare_output(output_dir, run_flags, resume, create=True):
  """Creates the run's directory and run.json, or checks them on --resume.

  Args:
    output_dir, run_flags, resume: the run's directory, flags and --resume.
    create: False: only check (a new run's directory is not created).

  Returns:
    Whether the directory holds a new run (False: a resumed one).
  """
  meta_path = os.path.join(output_dir, "run.json")
  if not cli.check_resume(output_dir, "run.json", run_flags, resume):
    return False
  if not create:
    return True
  os.makedirs(output_dir, exist_ok=True)
  meta = {"flags": run_flags, "versions": _versions(), "git_revision": _git_revision(),
          "repeat_seeds": repeat_seeds(run_flags["seed"], run_flags["repeats"])}
  tmp = meta_path + ".tmp"
  with open(tmp, "w") as f:
    json.dump(meta, f, indent=2)
  os.replace(tmp, meta_path)
  return True


def _discard_if_empty(output_dir):
  """Removes a run directory this call created if no repeat was written to it, so
  that a plain rerun is not refused."""
  if done_repeats(output_dir):
    return
  parts = os.path.join(output_dir, "parts")
  if os.path.isdir(parts):
    for name in os.listdir(parts):
      if name.endswith((".progress", ".tmp")):
        os.remove(os.path.join(parts, name))
    if not os.listdir(parts):
      os.rmdir(parts)
  meta = os.path.join(output_dir, "run.json")
  if set(os.listdir(output_dir)) <= {"run.json"}:
    if os.path.exists(meta):
      os.remove(meta)
    os.rmdir(output_dir)


def _jobs(spec, output_dir):
  seeds = repeat_seeds(spec.seed, spec.repeats)
  finished = done_repeats(output_dir)
  os.makedirs(os.path.join(output_dir, "parts"), exist_ok=True)
  return [RepeatJob(spec.task, spec.controller, r, seeds[r], spec.trials,
                    spec.base_distance, spec.trace_cell, spec.video_trials,
                    os.path.join(output_dir, "videos"), _progress_path(output_dir, r),
                    spec.params, spec.task_options)
          for r in range(spec.repeats) if r not in finished]


def _run_jobs(batches, pool):
  """Submits every missing repeat of `batches` to `pool` and writes each as it ends."""
  jobs = [(output_dir, job) for spec, output_dir in batches
          for job in _jobs(spec, output_dir)]
  # Schedule lengths (for the time left): building an environment is cheap, and every
  # repeat of a batch has the same number of trials.
  lengths = {}
  for output_dir, job in jobs:
    if output_dir not in lengths:
      lengths[output_dir] = _environment(job).task.num_trials
  progress = progress_lib.Progress(
      {(output_dir, job.repeat): (lengths[output_dir], job.video_trials)
       for output_dir, job in jobs}, progress_path=lambda key: _progress_path(*key))
  pending = {}
  try:
    pending = {pool.submit(run_repeat, job): (output_dir, job) for output_dir, job in jobs}
    while pending:
      done, _ = concurrent.futures.wait(
          pending, timeout=2.0, return_when=concurrent.futures.FIRST_COMPLETED)
      for future in done:
        output_dir, job = pending.pop(future)
        tables = future.result()
        write_repeat(output_dir, job.repeat, tables)
        progress.finish((output_dir, job.repeat), tables[0])
        if os.path.exists(job.progress_path):
          os.remove(job.progress_path)
      progress.poll()
  except KeyboardInterrupt:
    sys.stderr.write(f"\n[stepover run] interrupted: finished repeats are kept, "
                     f"{len(pending)} not written; rerun with --resume.\n")
    raise
  finally:
    # On any early exit, the repeats not yet started are dropped: shutdown(wait=True)
    # would otherwise run them all, for results nobody writes.
    for future in pending:
      future.cancel()


def run_batches(batches, resume=False, workers=1, executor="process", scheduler=None):
  """Runs (or resumes) several batches on one pool of workers.

  Args:
    batches: a sequence of (spec, output_dir), each spec a `BatchSpec` (or its flags
      dict); their repeats are submitted in this order (put the longest first, so
      that the short ones fill the last free workers).
    resume, workers, executor, scheduler: as `run_batch`.

  Returns:
    The merged trials table of each batch, in order.
  """
  batches = [(as_spec(spec), output_dir) for spec, output_dir in batches]
  if scheduler and executor != "dask":
    raise app.UsageError("--scheduler needs --executor=dask.")
  for spec, output_dir in batches:   # refusals first: nothing started, nothing written
    prepare_output(output_dir, spec.as_flags(), resume, create=False)
  try:
    pool, client = executors.make(executor, workers, scheduler)
  except (executors.ExecutorError, ValueError) as e:
    raise app.UsageError(str(e)) from None
  created = []
  try:
    for spec, output_dir in batches:
      if prepare_output(output_dir, spec.as_flags(), resume):
        created.append(output_dir)
    _run_jobs(batches, pool)
  except BaseException:
    for output_dir in created:   # a run that failed before writing anything
      _discard_if_empty(output_dir)
    raise
  finally:
    pool.shutdown(wait=True)
    if client is not None:
      client.close()
  tables = []
  for spec, output_dir in batches:
    merge(output_dir, spec.repeats)
    tables.append(pd.read_parquet(os.path.join(output_dir, "trials.parquet")))
  return tables


def run_batch(spec, output_dir, resume=False, workers=1, executor="process",
              scheduler=None):
  """Runs (or resumes) a batch of a `BatchSpec` (or its flags dict); returns the merged
  trials table."""
  return run_batches([(spec, output_dir)], resume, workers, executor, scheduler)[0]
