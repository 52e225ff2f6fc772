"""Does the robot learn to step over? (the learning curves over seeds).

Runs, over `--seeds` seeds, with the `learning` controller and (for contrast) the `cpg`
controller on the same seeds:
  - `single_ap` for 20 obstacle trials: failed trials before the first clean one, and
    the clean rate after it;
  - `psl_sweep`: learning signals per psl with their signs, and trials to the first
    clean one (beside the paper's Fig. 10);
  - `paired_disjoint`: learning signals in the replay of a and b.
Every (task, controller, seed) runs in its own process (`--workers`). Tables are
written to `--output_dir` as CSV.

  python benchmarks/learning.py [--seeds=5] [--first_seed=0] [--workers=2]
      [--output_dir=results/learning] [--param=alpha_stm=50,gate_reflex=false]
      [--noise=actuator_rad=0.001745,hip_rad=0.001745]

`--param` overrides `LearningParams` fields of the `learning` controller, `--noise`
fields of the tasks' `Noise` (rad, m); both for probes.
"""



import concurrent.futures
import os

import pandas as pd
from absl import app
from absl import flags

from stepover_suite.runner import experiment
from stepover_suite import suite
from stepover_suite.common import metrics
from stepover_suite.common import overrides
from stepover_suite.controllers import params as params_lib
from stepover_suite.common import noise as noise_lib

_SEEDS = flags.DEFINE_integer("seeds", 5, "Number of seeds.")
_FIRST = flags.DEFINE_integer("first_seed", 0, "Seeds first_seed .. first_seed+seeds-1.")
_PARAM = flags.DEFINE_list("param", [], "LearningParams overrides, name=value.")
_NOISE = flags.DEFINE_list("noise", [], "Noise overrides of the tasks, name=value "
                           "(ir_m, hip_rad, actuator_rad).")
_WORKERS = flags.DEFINE_integer("workers", os.cpu_count() or 1, "Processes.")
_OUT = flags.DEFINE_string("output_dir", "results/learning", "Where the CSVs go.")
_TASKS = flags.DEFINE_list("tasks", ["single_ap", "psl_sweep", "paired_disjoint"],
                           "Which experiments.")

_TRIALS = flags.DEFINE_integer("num_trials", None, "The tasks' num_trials option "
                               "(default: 20 for single_ap, the task's own otherwise).",
                               lower_bound=1)
_NUM_TRIALS = {"single_ap": 20}


def _run(job):
  task, controller, seed, params, noise = job
  kwargs = {"params": params} if controller == "learning" else {}
  return experiment.run(task, controller=controller, seed=seed,
                        num_trials=_TRIALS.value or _NUM_TRIALS.get(task),
                        controller_kwargs=kwargs,
                        task_kwargs={"noise": noise})


def summarize_single_ap(table):
  print("\nsingle_ap, psl 0.57, 20 trials: failed trials before the first clean one; "
        "clean rate after it")
  for controller, group in table.groupby("controller"):
    cells = []
    for seed, runs in group.groupby("seed"):
      runs = runs[runs["obstacle_height_m"] > 0]
      k = metrics.first_clean(runs["outcome"])
      after = runs["outcome"].iloc[k + 1:] if k is not None else runs["outcome"].iloc[:0]
      rate = (after == "clean").mean() if len(after) else float("nan")
      signals = "".join({-1: "-", 1: "+", 0: "."}[d] for d in runs["delta"])
      head = "no clean trial   " if k is None else f"{k:>5} failed, "
      cells.append(f"seed {seed}: {head}{100 * rate:5.1f}% clean after  [{signals}]  "
                   f"gaps {runs['gap_at_reflex_m'].iloc[0] * 100:.1f}->"
                   f"{runs['gap_at_reflex_m'].iloc[-1] * 100:.1f} cm")
    print(f"  {controller}:")
    for c in cells:
      print(f"    {c}")


def summarize_psl_sweep(table):
  print("\npsl_sweep (learning): signals per psl (- shorten, + lengthen), trials to the "
        "first clean one, per seed")
  group = table[(table["controller"] == "learning") & (table["obstacle_height_m"] > 0)]
  for psl, runs in group.groupby("psl"):
    parts = []
    for seed, r in runs.groupby("seed"):
      signals = "".join({-1: "-", 1: "+", 0: "."}[d] for d in r["delta"])
      k = metrics.first_clean(r["outcome"])
      parts.append(f"{signals}({'x' if k is None else k})")
    n_minus = (runs["delta"] == -1).sum() / runs["seed"].nunique()
    n_plus = (runs["delta"] == 1).sum() / runs["seed"].nunique()
    clean_last = (runs.groupby("seed").tail(5)["outcome"] == "clean").mean()
    print(f"  psl {psl:4.2f}: mean -{n_minus:.1f} +{n_plus:.1f} signals; last 5 "
          f"{100 * clean_last:3.0f}% clean;  " + " ".join(parts))


def summarize_paired(table):
  print("\npaired_disjoint (learning): signals per block a, b, walk, a', b'")
  group = table[table["controller"] == "learning"]
  quiet = 0
  for seed, runs in group.groupby("seed"):
    runs = runs.iloc[1:]   # the opening walk
    blocks = [runs.iloc[i:i + n] for i, n in ((0, 10), (10, 10), (20, 5), (25, 10),
                                              (35, 10))]
    counts = [int((b["delta"] != 0).sum()) for b in blocks]
    replay = counts[3] + counts[4]
    quiet += replay == 0
    print(f"  seed {seed}: {counts}  replay signals {replay}")
  print(f"  seeds without a signal in the replay: {quiet} of {group['seed'].nunique()} "
        "(target >= 3 of 5)")


def summarize_blocks(table, block=50):
  """Any other task: per seed, signals and clean share in each block of obstacle trials."""
  task = table["task"].iloc[0]
  print(f"\n{task} (learning): per {block} obstacle trials, signals / clean %, per seed")
  group = table[(table["controller"] == "learning") & (table["obstacle_height_m"] > 0)]
  for seed, runs in group.groupby("seed"):
    cells = []
    for start in range(0, len(runs), block):
      b = runs.iloc[start:start + block]
      cells.append(f"{int((b['delta'] != 0).sum())}/{100 * (b['outcome'] == 'clean').mean():.0f}%")
    print(f"  seed {seed}: " + "  ".join(cells))


_SUMMARIES = {"single_ap": summarize_single_ap, "psl_sweep": summarize_psl_sweep,
              "paired_disjoint": summarize_paired}


@flags.validator("tasks", message="--tasks must name tasks of the stepover domain "
                 "other than walk")
def _check_tasks(values):
  return all(t in suite.TASKS_BY_DOMAIN[suite.DOMAIN] and t != "walk" for t in values)


def main(argv):
  del argv
  params = overrides.dataclass_from_text(params_lib.LearningParams, _PARAM.value,
                                          "--param")
  noise = overrides.dataclass_from_text(noise_lib.Noise, _NOISE.value, "--noise")
  os.makedirs(_OUT.value, exist_ok=True)
  seeds = range(_FIRST.value, _FIRST.value + _SEEDS.value)
  print(f"seeds {seeds.start}..{seeds.stop - 1}; LearningParams overrides: "
        f"{_PARAM.value or 'none'}; {noise}")
  jobs = []
  for task in _TASKS.value:
    controllers = ("learning", "cpg") if task == "single_ap" else ("learning",)
    jobs += [(task, c, s, params, noise) for c in controllers for s in seeds]
  tables = {}
  with concurrent.futures.ProcessPoolExecutor(_WORKERS.value) as pool:
    for job, table in zip(jobs, pool.map(_run, jobs)):
      tables.setdefault(job[0], []).append(table.assign(controller=job[1]))
  for task, parts in tables.items():
    table = pd.concat(parts, ignore_index=True)
    table.to_csv(os.path.join(_OUT.value, f"{task}.csv"), index=False)
    _SUMMARIES.get(task, summarize_blocks)(table)


if __name__ == "__main__":
  app.run(main)
