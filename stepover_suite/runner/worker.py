"""One repeat of a batch, run in a worker process: its environment, its controller,
its tables."""

import numpy as np
import pandas as pd

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.common import records
from stepover_suite.controllers import crossing
from stepover_suite.controllers import learning
from stepover_suite.runner import experiment
from stepover_suite.runner import progress as progress_lib
from stepover_suite.runner import spec as spec_lib
from stepover_suite.runner import store
from stepover_suite.runner import video

def environment(job):
  kwargs = {"random": job.seed}
  if job.num_trials is not None:
    kwargs["num_trials"] = job.num_trials
  if job.base_distance is not None:
    kwargs["base_distance"] = job.base_distance
  kwargs.update(spec_lib.task_kwargs(job.task, job.task_options))
  if job.controller in spec_lib.PRIVILEGED:
    kwargs["oracle"] = True
  return suite.load(suite.DOMAIN, job.task, task_kwargs=kwargs)


def run_repeat(job):
  """One repeat: returns ((trials, strides, traces, patterns, legs), state): the
  DataFrames (traces and patterns None without --trace_cell, legs None but for a
  four-leg task) and the controller's final `state_dict()` (None if it has none)."""
  env = environment(job)
  trace = job.trace_cell is not None and job.controller in spec_lib.LEARNERS
  options = {"trace": True} if trace else {}
  if job.params is not None:
    options["params"] = spec_lib.learning_params(job.params)
  if job.policy is not None:
    options["policy_path"] = job.policy
  if job.crossing_params is not None:
    options["crossing_params"] = spec_lib.crossing_params(job.crossing_params)
  ctrl = controllers.make(job.controller, env, **options)
  start = None
  if job.initial_state is not None:
    start = _starter(store.state_path(job.initial_state, job.repeat))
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
      on_trial=collect, recorder=recorder, leg_rows=leg_rows, on_fresh_learner=start)
  state = ctrl.state_dict() if hasattr(ctrl, "state_dict") else None
  trials = pd.DataFrame(trial_rows, columns=list(experiment.TRIAL_COLUMNS))
  strides = pd.DataFrame(stride_rows, columns=list(experiment.STRIDE_COLUMNS))
  legs = (pd.DataFrame(leg_rows, columns=list(experiment.LEG_COLUMNS))
          if hasattr(env.task, "leg_records") else None)
  if not trace:
    return (trials, strides, None, None, legs), state
  obstacle_trials = set(trials.loc[trials["obstacle_height_m"] > 0, "trial"])
  return (trials, strides, _trace_table(job, traces, obstacle_trials),
          pd.DataFrame(patterns, columns=["task", "repeat", "trial", "psl", "i", "j",
                                          "count"]), legs), state


def _starter(path):
  """callback(ctrl) loading the learner state saved at `path` (its CrossingParams
  may differ from the controller's: the learned arrays are taken as they are)."""
  state = learning.read_state(path)

  def start(ctrl):
    if isinstance(ctrl, crossing.CrossingPolicy):
      ctrl.load_state_dict(state, path, check_crossing_params=False)
    else:
      ctrl.load_state_dict(state, path)
  return start


def _trace_table(job, traces, obstacle_trials):
  """The trace of the chosen cell; `auto`: the cell that fired most in obstacle trials
  (the opening walk, where the untrained forward model flags every cell, not counted)."""
  if not traces:
    return pd.DataFrame()
  if job.trace_cell == spec_lib.AUTO_CELL:
    approach = [t for t in traces if t["trial"] in obstacle_trials] or traces
    cell, _ = records.cell_trace(approach)
  else:
    cell = job.trace_cell
  (i, j), rows = records.cell_trace(traces, cell)
  table = pd.DataFrame(rows)
  table.insert(0, "trial", [t["trial"] for t in traces])
  table.insert(0, "repeat", job.repeat)
  table.insert(0, "task", job.task)
  table["cell_i"], table["cell_j"] = i, j
  return table
