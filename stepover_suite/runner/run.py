r"""Batch runs: repeats of one task's schedule, in parallel, written as pandas tables.

  python -m stepover_suite.run --task=random_psl_n6 --controller=learning \
      --repeats=5 --seed=0 --workers=2 --output_dir=runs/n6 [--resume]

Each repeat runs the task's whole schedule with a fresh learner and its own seed (drawn
from `numpy.random.SeedSequence(--seed)`). A repeat is written atomically, as its own
parquet files under `parts/`, when it finishes; a run killed at any moment and started
again with `--resume` runs only the missing repeats, so it ends with exactly the rows of
an uninterrupted run, and the same flags give the same tables (wall times aside).
Each repeat opens with a walk without obstacle, so `--trials=N` gives N + 1 trials per
repeat. Outputs in `--output_dir`: `trials.parquet`, `strides.parquet`, for a four-leg
task `legs.parquet` (a row per trial, bar and leg), with `--trace_cell`
also `traces.parquet` (one cell through the layers, per stride) and `patterns.parquet`
(each trial's activation pattern: the cells that fired, and how often), and `run.json`
(flags, versions, git revision, per-repeat seeds), and a learner's state at each
repeat's end in `states/` (`--initial_state=THAT_DIR` starts another run's repeats
from them); with `--video_trials=3,10` an mp4
of trials 3 and 10 of every repeat in `videos/` (offscreen: EGL, or else OSMesa, loaded
when a repeat films its first trial; needs `pip install "stepover_suite[video]"`).
Progress (trials done, clean rate so far, time left) goes to stderr every few seconds.
An existing output directory is never overwritten: use `--resume` or a new directory.
"""

import os
import sys

from stepover_suite.suite import rendering


from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.runner import batch
from stepover_suite.runner import executors
from stepover_suite.runner import spec as spec_lib
from stepover_suite.runner import video

_TASKS = list(suite.TASKS_BY_DOMAIN[suite.DOMAIN])

FLAGS = flags.FLAGS


def define_flags():
  """The command line's flags and their checks (defined only when run as a program:
  the module is imported beside other command lines whose flags share names)."""
  flags.DEFINE_enum("task", None, _TASKS, "Task of the stepover domain.")
  flags.DEFINE_enum("controller", "learning", list(controllers.CONTROLLERS), "Controller.")
  flags.DEFINE_integer("repeats", 1, "Repeats (fresh learner and seed each).", lower_bound=1)
  flags.DEFINE_integer("trials", None, "The task's num_trials option.", lower_bound=1)
  flags.DEFINE_integer("seed", 0, "Root seed of the run.", lower_bound=0)
  flags.DEFINE_integer("workers", os.cpu_count() or 1, "Parallel repeats.", lower_bound=1)
  flags.DEFINE_enum("executor", "process", ["process", "dask"],
                    "`process`: one machine; `dask`: a dask.distributed cluster.")
  flags.DEFINE_string("scheduler", None, "dask scheduler address, with --executor=dask "
                      "(default: a local cluster).")
  flags.DEFINE_string("output_dir", None, "Directory of the tables.")
  flags.DEFINE_bool("resume", False, "Continue the run in --output_dir.")
  flags.DEFINE_string("trace_cell", None, "Write traces.parquet for this cell, 'i,j' "
                      "1-based as in the paper; 'auto': the most active cell.")
  flags.DEFINE_float("base_distance", None, "The task's base_distance option, m.",
                     lower_bound=0.05)
  flags.DEFINE_string("video_trials", None, "Trials of every repeat to film, e.g. '1,5' "
                      "(0 = the opening walk): mp4s in <output_dir>/videos.")
  flags.DEFINE_string("params", None, "LearningParams overrides of the learning "
                      "controller, 'name=value,...', e.g. 'gate_reflex=false'.")
  flags.DEFINE_string("policy", None, "The ppo controller's saved policy (.zip, from "
                      "python -m stepover_suite.train_ppo).")
  flags.DEFINE_string("crossing_params", None, "CrossingParams overrides of the "
                      "crossing controller, 'name=value,...', e.g. 'height_ref=0'.")
  flags.DEFINE_string("initial_state", None, "A learner run's directory: repeat r's "
                      "learner starts from its repeat r's final state "
                      "(states/repeat_r.npz), not from zeros.")
  flags.DEFINE_string("task_options", None, "Other options of the task, 'name=value,...', "
                      "e.g. 'start_jitter=0' or 'oracle=true'.")


  @flags.validator("video_trials", message="--video_trials must be comma-separated trial "
                   "numbers >= 0, e.g. '1,5'")
  def _check_video_trials(value):
    try:
      video.parse_trials(value)
    except ValueError:
      return False
    return True


  @flags.validator("trace_cell", message="--trace_cell must be 'auto' or 'i,j' with "
                   "1 <= i <= 10, 1 <= j <= 16")
  def _check_trace_cell(value):
    try:
      spec_lib.parse_trace_cell(value)
    except ValueError:
      return False
    return True


  @flags.multi_flags_validator(["scheduler", "executor"],
                               message="--scheduler needs --executor=dask")
  def _check_scheduler(values):
    return not values["scheduler"] or values["executor"] == "dask"


def main(argv):
  if len(argv) > 1:
    raise app.UsageError(f"Unexpected arguments: {argv[1:]}")
  if FLAGS.task is None or FLAGS.output_dir is None:
    raise app.UsageError("--task and --output_dir are required.")
  try:
    spec = spec_lib.BatchSpec.from_flags({k: getattr(FLAGS, k) for k in spec_lib.RUN_FLAGS})
  except ValueError as e:
    raise app.UsageError(str(e)) from None
  try:
    trials = batch.run_batch(spec, FLAGS.output_dir, FLAGS.resume, FLAGS.workers,
                             FLAGS.executor, FLAGS.scheduler)
  except rendering.RenderingError as e:
    sys.exit(f"stepover run: {e}")
  except (ValueError, executors.ExecutorError) as e:
    raise app.UsageError(str(e)) from None
  obstacle = trials[trials["obstacle_height_m"] > 0]
  clean = (f"clean {100 * (obstacle['outcome'] == 'clean').mean():.1f}% of "
           f"{len(obstacle)} obstacle trials" if len(obstacle) else "no obstacle trials")
  repeats = trials["repeat"].nunique()
  print(f"{len(trials)} trials in {FLAGS.output_dir} ({repeats} repeat"
        f"{'s' if repeats != 1 else ''}, each the opening walk and its obstacle "
        f"trials); {clean}; learning signals {int((trials['delta'] != 0).sum())}")

