"""Running an experiment from Python: one task's schedule, one controller, one seed.

```python
from stepover_suite.runner import experiment
trials = experiment.run("single_ap", controller="learning", seed=0)   # DataFrame
```

The loop: one episode per trial; the runner starts a fresh learner where the
schedule says so (`Trial.reset_learner`) and joins the task's record (the simulator's
view) with the controller's (what it did and learned). Bookkeeping is the runner's:
the controller only ever sees observations.
"""

import time

import pandas as pd

from stepover_suite import controllers
from stepover_suite.common import records
from stepover_suite import suite

TRIAL_COLUMNS = records.TRIAL_COLUMNS
STRIDE_COLUMNS = records.STRIDE_COLUMNS
LEG_COLUMNS = records.LEG_COLUMNS
_CONTROLLER_LEG = records.ControllerLegRecord().as_row()


def run_trials(env, ctrl, num_trials=None, task_name="", repeat=0, seed=None,
               on_trial=None, recorder=None, leg_rows=None, on_fresh_learner=None):
  """Runs `num_trials` episodes (default: the schedule); returns (trials, strides).

  Args:
    env: a stepover environment whose task has a schedule.
    ctrl: a controller from `controllers.make` for `env`.
    num_trials: episodes to run (default `env.task.num_trials`).
    task_name, repeat, seed: written into every row.
    on_trial: optional callback(trial_row) after each trial (progress).
    recorder: optional `video.TrialRecorder`; the trials it wants are filmed.
    leg_rows: optional list; a four-leg task's rows per trial, bar and leg
      (LEG_COLUMNS: the task's `leg_records` joined with the controller's) are
      appended to it.
    on_fresh_learner: optional callback(ctrl) after each `reset_learning()` the
      schedule asks for (e.g. loading a trained learner's state).

  Returns:
    Two lists of dicts: trial rows (TRIAL_COLUMNS) and stride rows (STRIDE_COLUMNS).
  """
  task = env.task
  n = task.num_trials if num_trials is None else int(num_trials)
  trial_rows, stride_rows = [], []
  for k in range(n):
    start = time.perf_counter()
    if getattr(task.next_trial, "reset_learner", False) and hasattr(ctrl,
                                                                      "reset_learning"):
      ctrl.reset_learning()
      if on_fresh_learner is not None:
        on_fresh_learner(ctrl)
    ts = env.reset()
    ctrl.begin_trial()
    if recorder is not None and recorder.wants(k):
      writer = recorder.open(k, env)
      while not ts.last():
        ts = env.step(ctrl.step(ts))
        writer.frame(env.physics)
      writer.close()
    else:
      while not ts.last():
        ts = env.step(ctrl.step(ts))
    row = {"task": task_name, "repeat": repeat, "seed": seed, "trial": k,
           **task.trial_record(), **ctrl.trial_record(),
           "wall_time_s": round(time.perf_counter() - start, 6)}
    trial_rows.append(row)
    ctrl_strides = {r["stride"]: r for r in ctrl.stride_records()}
    for r in task.stride_records():
      c = ctrl_strides.get(r["stride"], {})
      stride_rows.append({"task": task_name, "repeat": repeat, "trial": k,
                          "stride": r["stride"], "stride_length_m": r["stride_length_m"],
                          "in_approach": bool(r.get("in_approach", False)),
                          "mu": float(c.get("mu", float("nan"))),
                          "bl": float(c.get("bl", float("nan"))),
                          "n_detections": float(c.get("n_detections", float("nan")))})
    if leg_rows is not None and hasattr(task, "leg_records"):
      mine = {(r["bar"], r["leg"]): r for r in getattr(ctrl, "leg_records",
                                                       lambda: [])()}
      for r in task.leg_records():
        c = mine.get((r["bar"], r["leg"]), {})
        leg_rows.append({"task": task_name, "repeat": repeat, "trial": k, **r,
                         **{key: c.get(key, v) for key, v in _CONTROLLER_LEG.items()}})
    if on_trial is not None:
      on_trial(row)
  return trial_rows, stride_rows


def run(task, controller="learning", seed=0, num_trials=None, task_kwargs=None,
        controller_kwargs=None, strides=False, legs=False):
  """Runs one task's schedule with one controller and seed.

  Args:
    task: a task name of the `stepover` domain.
    controller: `learning` or `cpg`.
    seed: the environment seed (noise and random schedules).
    num_trials: the task's `num_trials` option (its schedule length), if given.
    task_kwargs: further task options.
    controller_kwargs: options of `controllers.make`.
    strides: also return the strides table.
    legs: also return the legs table (LEG_COLUMNS; rows only for four-leg tasks).

  Returns:
    The trials table (pandas.DataFrame, TRIAL_COLUMNS), or a tuple of it and the
    strides and/or legs tables, in that order.
  """
  kwargs = dict(task_kwargs or {}, random=seed)
  if num_trials is not None:
    kwargs["num_trials"] = num_trials
  env = suite.load("stepover", task, task_kwargs=kwargs)
  ctrl = controllers.make(controller, env, **(controller_kwargs or {}))
  leg_rows = []
  trial_rows, stride_rows = run_trials(env, ctrl, task_name=task, seed=seed,
                                       leg_rows=leg_rows)
  out = [pd.DataFrame(trial_rows, columns=list(TRIAL_COLUMNS))]
  if strides:
    out.append(pd.DataFrame(stride_rows, columns=list(STRIDE_COLUMNS)))
  if legs:
    out.append(pd.DataFrame(leg_rows, columns=list(LEG_COLUMNS)))
  return out[0] if len(out) == 1 else tuple(out)
