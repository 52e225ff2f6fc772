r"""The robot learning to step over, in under a minute: `python -m stepover_suite.demo`.

Runs `single_ap` (the paper's Fig. 5: one start position, psl 0.57) with the
`learning` controller for `--trials` obstacle trials after the opening walk, and prints
each trial as it ends: its outcome, the gap between toe and bar when the right fore paw
lifted for the step-over, the learning signal δ it raised (−1: it started too close,
shorten the approach; +1: too far, lengthen it) and the mean stride of the approach.
A learner usually fails its first trials, each failure moving the approach, until the
gap falls in the clean window (≈ 5.3–6.7 cm) and stays there.

The tables go to `--output_dir` (a run directory, as `python -m stepover_suite.run`
writes: trials.parquet, strides.parquet, run.json), and with matplotlib installed
(`pip install ".[figures]"`) its figure, figures/trials.png.

  python -m stepover_suite.demo [--trials=20] [--seed=0] [--output_dir=stepover_demo]
"""

import json
import os
import time



from absl import app
from absl import flags
import pandas as pd

from stepover_suite import controllers
from stepover_suite.common import metrics
from stepover_suite.runner import experiment
from stepover_suite.runner import spec as spec_lib
from stepover_suite import suite

_MARK = "stepover_suite.demo"   # run.json's written_by: the command
FLAGS = flags.FLAGS


def define_flags():
  """Defines the command line's flags (only when it runs: importing the module defines
  none, so that modules with flags of the same names can be imported together)."""
  flags.DEFINE_integer("trials", 20, "Obstacle trials after the opening walk.",
                       lower_bound=1)
  flags.DEFINE_integer("seed", 0, "Seed of the task (noise).", lower_bound=0)
  flags.DEFINE_string("output_dir", "stepover_demo", "Where the tables and the figure "
                      "go (a directory of an earlier demo is replaced).")



def _check_output(path):
  """A new directory, or one an earlier demo wrote (replaced); refuses anything else."""
  meta = os.path.join(path, "run.json")
  if os.path.isdir(path) and os.listdir(path):
    try:
      with open(meta) as f:
        ours = json.load(f).get("written_by") == _MARK
    except (OSError, ValueError):
      ours = False
    if not ours:
      raise app.UsageError(f"--output_dir {path!r} exists and was not written by the "
                           "demo; choose another directory.")
  os.makedirs(path, exist_ok=True)


def _line(row):
  gap = row["gap_at_reflex_m"]
  stride = row["approach_stride_m"]
  delta = {-1: "-1 (shorten)", 1: "+1 (lengthen)", 0: "0"}[row["delta"]]
  if row["obstacle_height_m"] == 0:
    return (f"trial {row['trial']:3d}  opening walk, no obstacle (trains the forward "
            f"model), stride {100 * stride:.2f} cm")
  return (f"trial {row['trial']:3d}  {row['outcome']:9s}  gap at the reflex "
          f"{100 * gap:5.2f} cm  delta {delta:13s}  approach stride {100 * stride:.2f} cm")


def main(argv):
  if len(argv) > 1:
    raise app.UsageError(f"Unexpected arguments: {argv[1:]}")
  out = FLAGS.output_dir
  _check_output(out)
  spec = spec_lib.BatchSpec("single_ap", "learning", repeats=1, trials=FLAGS.trials,
                         seed=FLAGS.seed)
  env = suite.load(suite.DOMAIN, spec.task, task_kwargs={"random": spec.seed,
                                                        "num_trials": spec.trials})
  ctrl = controllers.make(spec.controller, env)
  print(f"single_ap: the toe starts 2 m + {env.task.schedule[1].psl} stride from a "
        f"0.85 cm bar; seed {spec.seed}; {spec.trials} trials after the opening walk",
        flush=True)
  start = time.time()
  rows, strides = experiment.run_trials(env, ctrl, task_name=spec.task, seed=spec.seed,
                                        on_trial=lambda r: print(_line(r), flush=True))
  trials = pd.DataFrame(rows, columns=list(experiment.TRIAL_COLUMNS))
  trials.to_parquet(os.path.join(out, "trials.parquet"), index=False)
  pd.DataFrame(strides, columns=list(experiment.STRIDE_COLUMNS)).to_parquet(
      os.path.join(out, "strides.parquet"), index=False)
  with open(os.path.join(out, "run.json"), "w") as f:
    json.dump({"flags": spec.as_flags(), "written_by": _MARK}, f, indent=2)
  obstacle = trials[trials["obstacle_height_m"] > 0]
  clean = obstacle["outcome"].to_numpy() == "clean"
  first = metrics.first_clean(obstacle["outcome"])
  print(f"\n{int(clean.sum())} of {len(obstacle)} trials clean"
        + (f"; the first clean one after {first} failed" if first is not None else "")
        + f"; {int((obstacle['delta'] != 0).sum())} learning signals; "
        f"{time.time() - start:.0f} s")
  print(f"tables: {os.path.join(out, 'trials.parquet')}, "
        f"{os.path.join(out, 'strides.parquet')}")
  try:
    from stepover_suite.analysis import figures  # pylint: disable=g-import-not-at-top
    figure = figures.trial_curve(trials, os.path.join(out, "figures", "trials.png"))
    print(f"figure: {figure}")
  except ImportError:
    print("figure: not drawn (pip install \".[figures]\" for matplotlib)")
  return 0

