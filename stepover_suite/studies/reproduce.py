r"""Every experiment of the paper, a no-learning baseline and ablations; then the
figures and REPORT.md.

  python -m stepover_suite.reproduce --output_dir=DIR [--workers=2] [--scale=1.0] \
      [--base_distance=M] [--baseline] [--ablations] [--ablation_repeats=3]
  python -m stepover_suite.reproduce --output_dir=DIR --extended   # then: the rest

Runs each task with `stepover_suite.runner.batch` (one run directory per task, laid out as
`stepover_suite.analysis.tables` describes; `--resume`-able: an interrupted reproduce continues
where it stopped), then writes the figures (`DIR/figures/*.png`) and `DIR/REPORT.md`
(`stepover_suite.analysis.report`). `--scale` < 1 runs that fraction of the paper's 500 trials
in the long experiments (Figs. 11-12; the report says so); the short ones (Figs. 5-10)
always run in full.

Besides the paper's experiments:
- Fig. 12b in two more orders of the heights (`size_change_rising`, `_falling`);
- the baseline: the `cpg` controller (no learning) on every schedule, one repeat, the
  long experiments' first `BASELINE_TRIALS` trials (without learning every trial is
  alike);
- the ablations (`ABLATIONS`): the learning controller with one mechanism changed, on
  `ABLATION_TASKS`, with the first `--ablation_repeats` repeat seeds of the main run.

`--extended` runs, into the same directory and with the same root seed, the
experiments that test the paper's claims beyond its figures (a second command with
its own time; the first part, already there, is resumed, not rerun):
- `INTERFERENCE_GRID`: the paired schedule at every pair of `GRID_PSLS` (a, b),
  `GRID_REPEATS` repeats, with the start's detections silenced (the default) and on
  (`start_strides=0`), under `interference/<arm>/a<a>_b<b>/`;
- `EXTENDED_EXPERIMENTS`: the heights interleaved trial by trial and Fig. 12a with
  the paper's slow duty factor 0.8, with their no-learning baselines;
- `START_2M_TASKS`: Figs. 11-12's main tasks at the paper's 2 m start, under
  `start_2m/`, `START_2M_TRIALS` trials each.
"""

from stepover_suite.common import timing


import dataclasses
import os
import sys
import time

from absl import app
from absl import flags

from stepover_suite.runner import batch as run_lib
from stepover_suite.runner import spec as spec_lib
from stepover_suite.common import calibration
from stepover_suite.analysis import extended
from stepover_suite.analysis import interference
from stepover_suite.analysis import report
from stepover_suite.analysis import tables

# Re-exported: the figures and the report of a reproduce directory.
make_figures = report.make_figures
write_report = report.write_report
is_run_dir = tables.is_run_dir
run_dirs = tables.run_dirs

# The reproduce starts this many nominal strides closer than the paper's 2 m: the same
# gap at the reflex for every psl, half the walk (docs/decisions.md, "The reproduce
# starts 13 strides closer").
STRIDES_CLOSER = 13

# Task: the paper's trial count (the task's num_trials option).
EXPERIMENTS = {
    "single_ap": 10, "paired_equivalent": 10, "paired_disjoint": 10,
    "paired_interfering": 10, "psl_sweep": 10,
    "random_psl_n6": 500, "random_psl_n8": 500, "random_psl_n10": 500,
    "random_psl_n15": 500, "random_psl_n20": 500, "random_psl_n10000": 500,
    "gait_change": 500, "size_change": 500,
    "size_change_rising": 500, "size_change_falling": 500,
}
TRACED = ("single_ap", "paired_equivalent", "paired_disjoint", "paired_interfering")
BASELINE_TRIALS = 100
ABLATION_TASKS = {"single_ap": 10, "paired_interfering": 10, "random_psl_n6": 200}

# The extended part (--extended).
GRID_PSLS = (0.0, 0.15, 0.3, 0.45, 0.6, 0.75)
GRID_REPEATS = 3
# Arm: `LearningParams` overrides.
INTERFERENCE_ARMS = {"start_silent": None, "start_detects": "start_strides=0"}
EXTENDED_EXPERIMENTS = {"size_interleaved": 500, "gait_change_duty08": 500}
EXTENDED_BASELINE_TRIALS = {"size_interleaved": 300, "gait_change_duty08": 100}
START_2M_DIR = extended.START_2M_DIR
START_2M_TASKS = ("random_psl_n6", "random_psl_n10000", "gait_change", "size_change")
START_2M_TRIALS = 200


@dataclasses.dataclass(frozen=True)
class Ablation:
  """One mechanism changed: `LearningParams` and task option overrides (text)."""
  params: str
  task_options: str = None


ABLATIONS = {
    "no_reflex_gating": Ablation("gate_reflex=false"),        # learns from the reflex
    "exact_normalisation": Ablation("column_rule=normalize"),  # the paper's Σ|w| = 1
    "oracle_detector": Ablation("detector=oracle", "oracle=true"),   # the bar, exactly
    "start_detections": Ablation("start_strides=0"),   # the start from rest detects
}


def default_base_distance():
  """2 m − `STRIDES_CLOSER` nominal strides of the default gait, m."""
  sl = calibration.nominal_stride("default", timing.DEFAULT_PHYSICS_TIMESTEP)
  return round(2.0 - STRIDES_CLOSER * sl, 4)


def _scaled(n, scale):
  return max(1, int(round(n * scale))) if n >= 100 else n


def batches(output_dir, repeats, scale, seed, base_distance=None, baseline=True,
            ablations=True, ablation_repeats=3):
  """[(BatchSpec, run directory)] of a reproduce, the longest first."""
  out = []
  for task, n in EXPERIMENTS.items():
    out.append((spec_lib.BatchSpec(task, "learning", repeats, _scaled(n, scale), seed,
                                  trace_cell="auto" if task in TRACED else None,
                                  base_distance=base_distance),
                os.path.join(output_dir, task)))
    if baseline:
      out.append((spec_lib.BatchSpec(task, "cpg", 1, min(_scaled(n, scale), BASELINE_TRIALS)
                                    if n >= 100 else n, seed,
                                    base_distance=base_distance),
                  os.path.join(output_dir, tables.BASELINE_DIR, task)))
  if ablations:
    for name, ablation in ABLATIONS.items():
      for task, n in ABLATION_TASKS.items():
        out.append((spec_lib.BatchSpec(task, "learning", min(ablation_repeats, repeats),
                                      _scaled(n, scale), seed, base_distance=base_distance,
                                      params=ablation.params,
                                      task_options=ablation.task_options),
                    os.path.join(output_dir, tables.ABLATION_PREFIX + name, task)))
  return sorted(out, key=lambda b: -(b[0].trials or 0) * b[0].repeats)


def extended_batches(output_dir, repeats, scale, seed, base_distance=None):
  """[(BatchSpec, run directory)] of the extended part, the longest first."""
  out = []
  for task, n in EXTENDED_EXPERIMENTS.items():
    out.append((spec_lib.BatchSpec(task, "learning", repeats, _scaled(n, scale), seed,
                                  base_distance=base_distance),
                os.path.join(output_dir, task)))
    out.append((spec_lib.BatchSpec(task, "cpg", 1,
                                  _scaled(EXTENDED_BASELINE_TRIALS[task], scale), seed,
                                  base_distance=base_distance),
                os.path.join(output_dir, tables.BASELINE_DIR, task)))
  for task in START_2M_TASKS:
    out.append((spec_lib.BatchSpec(task, "learning", repeats,
                                  _scaled(START_2M_TRIALS, scale), seed,
                                  base_distance=2.0),
                os.path.join(output_dir, START_2M_DIR, task)))
  for arm, options in INTERFERENCE_ARMS.items():
    for a in GRID_PSLS:
      for b in GRID_PSLS:
        out.append((spec_lib.BatchSpec(
            "paired_interfering", "learning", min(GRID_REPEATS, repeats), None, seed,
            trace_cell="auto", base_distance=base_distance, params=options,
            task_options=f"psl_a={a},psl_b={b}"),
                    os.path.join(output_dir, interference.grid_dir(arm, a, b))))
  return sorted(out, key=lambda b: -(b[0].trials or 0) * b[0].repeats)


def run_all(output_dir, repeats, scale, workers, seed, base_distance=None, baseline=True,
            ablations=True, ablation_repeats=3, extended=False):
  """Every batch of the reproduce on one pool of `workers` (the long ones first, so
  that the short ones fill the workers the last long repeats leave free); with
  `extended`, the extended part's too."""
  todo = batches(output_dir, repeats, scale, seed, base_distance, baseline, ablations,
                 ablation_repeats)
  if extended:
    todo += extended_batches(output_dir, repeats, scale, seed, base_distance)
  start = time.time()
  results = run_lib.run_batches(todo, resume=True, workers=workers)
  print(f"[reproduce] {sum(len(t) for t in results)} trials of {len(results)} runs "
        f"in {(time.time() - start) / 60:.1f} min", file=sys.stderr, flush=True)
  return {os.path.relpath(d, output_dir): t for (_, d), t in zip(todo, results)}


def define_flags():
  """The command line's flags (defined only when run as a program)."""
  flags.DEFINE_string("output_dir", None, "Where everything goes.")
  flags.DEFINE_integer("workers", os.cpu_count() or 1, "Parallel repeats.", lower_bound=1)
  flags.DEFINE_integer("repeats", 5, "Repeats of every experiment.", lower_bound=1)
  flags.DEFINE_float("scale", 1.0, "Fraction of the paper's 500 trials in the long "
                     "experiments (Figs. 11-12).", lower_bound=0.001, upper_bound=1.0)
  flags.DEFINE_integer("seed", 0, "Root seed.", lower_bound=0)
  flags.DEFINE_float("base_distance", None, "Start distance at psl = 0, m (default: 2 m "
                     "− 13 nominal strides ≈ 1.04 m; the tasks' default and the "
                     "paper's: 2 m).", lower_bound=0.3)
  flags.DEFINE_bool("baseline", True, "Also run the cpg controller (no learning) on "
                    "every schedule.")
  flags.DEFINE_bool("ablations", True, "Also run the ablations.")
  flags.DEFINE_integer("ablation_repeats", 3, "Repeats of each ablation.", lower_bound=1)
  flags.DEFINE_bool("extended", False, "Also run the extended part: the interference "
                    "grid, the interleaved heights, the slow gait at duty 0.8 and "
                    "Figs. 11-12 at the 2 m start.")


def main(argv):
  del argv
  f = flags.FLAGS
  if f.output_dir is None:
    raise app.UsageError("--output_dir is required.")
  start = time.time()
  base_distance = default_base_distance() if f.base_distance is None else f.base_distance
  run_all(f.output_dir, f.repeats, f.scale, f.workers, f.seed, base_distance,
          f.baseline, f.ablations, f.ablation_repeats, f.extended)
  made = make_figures(f.output_dir)
  path = write_report(f.output_dir)
  print(f"{len(made)} figures and {path} in {(time.time() - start) / 60:.1f} min")
