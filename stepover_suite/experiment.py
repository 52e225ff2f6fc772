"""Running an experiment from Python: one task's schedule, one controller, one seed.

```python
from stepover_suite import experiment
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
from stepover_suite import records
from stepover_suite import suite

TRIAL_COLUMNS = records.TRIAL_COLUMNS
STRIDE_COLUMNS = records.STRIDE_COLUMNS


def run_trials(env, ctrl, num_trials=None, task_name="", repeat=0, seed=None,
               on_trial=None, recorder=None):
  """Runs `num_trials` episodes (default: the schedule); returns (trials, strides).

  Args:
    env: a stepover environment whose task has a schedule.
    ctrl: a controller from `controllers.make` for `env`.
    num_trials: episodes to run (default `env.task.num_trials`).
    task_name, repeat, seed: written into every row.
    on_trial: optional callback(trial_row) after each trial (progress).
    recorder: optional `video.TrialRecorder`; the trials it wants are filmed.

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
                          "bl": float(c.get("bl", float("nan")))})
    if on_trial is not None:
      on_trial(row)
  return trial_rows, stride_rows


def run(task, controller="learning", seed=0, num_trials=None, task_kwargs=None,
        controller_kwargs=None, strides=False):
  """Runs one task's schedule with one controller and seed.

  Args:
    task: a task name of the `stepover` domain.
    controller: `learning` or `cpg`.
    seed: the environment seed (noise and random schedules).
    num_trials: the task's `num_trials` option (its schedule length), if given.
    task_kwargs: further task options.
    controller_kwargs: options of `controllers.make`.
    strides: also return the strides table.

  Returns:
    The trials table (pandas.DataFrame, TRIAL_COLUMNS), or (trials, strides).
  """
  kwargs = dict(task_kwargs or {}, random=seed)
  if num_trials is not None:
    kwargs["num_trials"] = num_trials
  env = suite.load("stepover", task, task_kwargs=kwargs)
  ctrl = controllers.make(controller, env, **(controller_kwargs or {}))
  trial_rows, stride_rows = run_trials(env, ctrl, task_name=task, seed=seed)
  trials = pd.DataFrame(trial_rows, columns=list(TRIAL_COLUMNS))
  if strides:
    return trials, pd.DataFrame(stride_rows, columns=list(STRIDE_COLUMNS))
  return trials
