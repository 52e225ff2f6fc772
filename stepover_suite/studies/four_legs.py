r"""The four-leg experiments: the whole robot over the bar, and the memory experiment;
then their figures, videos and FOUR_LEGS.md.

  python -m stepover_suite.four_legs --output_dir=DIR [--workers=2] [--repeats=3] \
      [--seed=2470] [--media]

Runs with `stepover_suite.runner.batch` (one run directory per experiment, `--resume`-able):
- `cross_random_psl_n6`, `cross_random_psl_n10000` (200 trials) and `course` (200
  courses of 5 bars, reported over the last 50), controller `crossing`;
- a baseline: `cross_random_psl_n6` with the one-leg `learning` controller (no
  memory), one repeat, the first `BASELINE_TRIALS` trials;
- `memory_removed` in each condition of `MEMORY_CONDITIONS`: the bar lowered after
  the fore legs crossed with pauses of 0, 2 and 10 s, and the control, lowered before
  the fore legs reached it.
Then `report()` writes DIR/FOUR_LEGS.md and DIR/figures/four_legs_*.png, and
`--media` the paw-height figure of one clean crossing and the mp4s
(`crossing_media.py`).
"""



import dataclasses
import os

import pandas as pd
from absl import app
from absl import flags

from stepover_suite.runner import batch as run_lib
from stepover_suite.runner import spec as spec_lib
from stepover_suite.common import constants as names
from stepover_suite.analysis import tables

BASE_DISTANCE = 1.0355   # m: the reproduce's start, 2 m − 13 nominal strides
BASELINE_TRIALS = 200
TRIALS = {"cross_random_psl_n6": 200, "cross_random_psl_n10000": 200, "course": 200}
# name: (lower, pause s)
MEMORY_CONDITIONS = {"memory_after_pause0": ("after_fore", 0.0),
                     "memory_after_pause2": ("after_fore", 2.0),
                     "memory_after_pause10": ("after_fore", 10.0),
                     "memory_before_pause2": ("before_fore", 2.0)}
MEMORY_TRIALS = 40
LAST = 50   # the block of trials "after learning"
MEMORY_SKIP = 10   # memory trials left out of its summary: the learner still learning
HIND = ("LH", "RH")


@dataclasses.dataclass(frozen=True)
class Experiment:
  """One run directory of the four-leg experiments."""
  name: str
  spec: spec_lib.BatchSpec


def experiments(repeats, seed, scale=1.0):
  """The run directories' names and specs (`scale`: a fraction of every count)."""
  n = lambda count: max(2, int(round(scale * count)))
  out = [Experiment(task, spec_lib.BatchSpec(
      task=task, controller="crossing", repeats=repeats, trials=n(count), seed=seed,
      base_distance=BASE_DISTANCE)) for task, count in TRIALS.items()]
  out.append(Experiment("baseline_learning_cross_random_psl_n6", spec_lib.BatchSpec(
      task="cross_random_psl_n6", controller="learning", repeats=1,
      trials=n(BASELINE_TRIALS), seed=seed, base_distance=BASE_DISTANCE)))
  for name, (lower, pause) in MEMORY_CONDITIONS.items():
    out.append(Experiment(name, spec_lib.BatchSpec(
        task="memory_removed", controller="crossing", repeats=repeats,
        trials=n(MEMORY_TRIALS), seed=seed, base_distance=BASE_DISTANCE,
        task_options=f"lower={lower},pause={pause:g}")))
  return out


def _legs(run_dir):
  return tables.read(*os.path.split(run_dir), kind="legs")


def _obstacle_trials(run_dir):
  return tables.obstacle_trials(tables.read(*os.path.split(run_dir)))


def crossing_summary(run_dir, last=LAST):
  """Per repeat: the share of the last `last` obstacle trials with every leg clean,
  and each leg's clean share there."""
  trials = _obstacle_trials(run_dir)
  legs = _legs(run_dir)
  rows = []
  for repeat, t in trials.groupby("repeat"):
    block = t.tail(last)
    row = {"repeat": int(repeat), "trials": len(block),
           "all_clean": float((block["outcome"] == "clean").mean())}
    if legs is not None:
      lb = legs[(legs["repeat"] == repeat) & legs["trial"].isin(block["trial"])]
      per_bar = lb.groupby(["trial", "bar"])["outcome"].apply(
          lambda o: bool((o == "clean").all()))
      row["bars_clean"] = float(per_bar.mean()) if len(per_bar) else float("nan")
      row["timeouts"] = int((block["outcome"] == "timeout").sum())
      for leg in names.LEGS:
        row[leg] = float((lb.loc[lb["leg"] == leg, "outcome"] == "clean").mean())
    rows.append(row)
  return pd.DataFrame(rows)


def memory_summary(run_dir, skip=MEMORY_SKIP):
  """The hind paws over the bar's old place, per trial after the first `skip`:
  height over it, the leg's ordinary swing height and their ratio."""
  legs = _legs(run_dir)
  legs = legs[legs["leg"].isin(HIND) & (legs["trial"] > skip)].copy()
  legs["ratio"] = legs["height_over_bar_m"] / legs["swing_height_m"]
  return legs


def report(output_dir):
  """Writes FOUR_LEGS.md and the figures from the run directories in `output_dir`."""
  from stepover_suite.analysis import figures   # pylint: disable=import-outside-toplevel
  figs = os.path.join(output_dir, "figures")
  os.makedirs(figs, exist_ok=True)
  lines = ["# Four legs over the bar", "",
           "Made by `python -m stepover_suite.four_legs`; every figure below is "
           "computed from the tables in this directory.", ""]
  lines += ["## All four legs clean, last 50 trials", "",
            "| experiment | repeats | all four clean | bars with all four clean | LF | "
            "RF | LH | RH | time-outs |", "|---|---|---|---|---|---|---|---|---|"]
  curves = {}
  for name in list(TRIALS) + ["baseline_learning_cross_random_psl_n6"]:
    run_dir = os.path.join(output_dir, name)
    if not tables.is_run_dir(run_dir):
      continue
    s = crossing_summary(run_dir)
    mean, lo, hi = tables.bootstrap_ci(s["all_clean"].to_numpy())
    kind = tables.interval_kind(s["all_clean"].to_numpy())
    spread = (f"[{100 * lo:.0f}, {100 * hi:.0f}]" if kind != "range"
              else f"(range {100 * lo:.0f}–{100 * hi:.0f})")
    per_leg = " | ".join(f"{100 * s[leg].mean():.0f}%" for leg in names.LEGS)
    lines.append(f"| {name} | {len(s)} | {100 * mean:.1f}% {spread} "
                 f"| {100 * s['bars_clean'].mean():.1f}% | {per_leg} | "
                 f"{int(s['timeouts'].sum())} |")
    curves[name] = _obstacle_trials(run_dir)
  lines += ["", "All four clean: the trial's outcome (every leg clean at every bar), "
            "per repeat, mean and a bootstrap 95% interval over repeats in brackets "
            "(with fewer than 5 repeats: their range). Bars with all "
            "four clean: the share of (trial, bar) pairs where no leg touched the bar "
            "(a course has 5 bars per trial). Per leg: the share of (trial, bar) pairs "
            "where that leg never touched the bar. Time-outs: trials of the block cut "
            "by the time limit.", ""]
  if curves:
    figures.four_leg_learning_curves(curves, os.path.join(figs,
                                                          "four_legs_learning.png"))
    lines += ["![learning](figures/four_legs_learning.png)", ""]
  memory = {}
  for name in MEMORY_CONDITIONS:
    run_dir = os.path.join(output_dir, name)
    if tables.is_run_dir(run_dir):
      memory[name] = memory_summary(run_dir)
  if memory:
    lines += ["## The memory experiment (hind paws over the bar's place)", "",
              f"Trials after the first {MEMORY_SKIP} of each repeat (a trained "
              "learner).", "",
              "| condition | hind steps | median height over the place | median "
              "ordinary swing | median ratio | share ≥ 2× |", "|---|---|---|---|---|---|"]
    for name, m in memory.items():
      ok = m["ratio"].notna()
      lines.append(
          f"| {name} | {int(ok.sum())} | {1000 * m['height_over_bar_m'].median():.1f} "
          f"mm | {1000 * m['swing_height_m'].median():.1f} mm | "
          f"{m['ratio'].median():.2f} | {100 * (m.loc[ok, 'ratio'] >= 2).mean():.0f}% |")
    figures.memory_step_heights(memory, os.path.join(figs, "four_legs_memory.png"))
    lines += ["", "![memory](figures/four_legs_memory.png)", ""]
  media = os.path.join(figs, "four_legs_paw_heights.png")
  if os.path.exists(media):
    lines += ["## One clean crossing", "", "![paws](figures/four_legs_paw_heights.png)",
              ""]
  with open(os.path.join(output_dir, "FOUR_LEGS.md"), "w") as f:
    f.write("\n".join(lines) + "\n")
  return "\n".join(lines)


def define_flags():
  """The command line's flags (defined only when run as a program: the module is
  also imported beside `reproduce`, whose flags share names)."""
  flags.DEFINE_string("output_dir", None, "Where everything goes.")
  flags.DEFINE_integer("workers", os.cpu_count() or 1, "Parallel repeats.",
                       lower_bound=1)
  flags.DEFINE_integer("repeats", 3, "Repeats of every experiment.", lower_bound=1)
  flags.DEFINE_integer("seed", 2470, "Root seed (2470: the confirmatory report's; no "
                       "parameter was chosen on it).",
                       lower_bound=0)
  flags.DEFINE_bool("media", True, "Also the paw-height figure and the mp4s.")
  flags.DEFINE_bool("report_only", False, "Only (re)write the report.")
  flags.DEFINE_float("scale", 1.0, "Fraction of every experiment's trials (a quick "
                     "look).", lower_bound=0.001, upper_bound=1.0)


def main(argv):
  del argv
  f = flags.FLAGS
  if not f.output_dir:
    raise app.UsageError("--output_dir is required.")
  out = f.output_dir
  if not f.report_only:
    batches = [(e.spec, os.path.join(out, e.name))
               for e in experiments(f.repeats, f.seed, f.scale)]
    resume = any(tables.is_run_dir(d) for _, d in batches)
    run_lib.run_batches(batches, resume=resume, workers=f.workers)
    if f.media:
      from stepover_suite.studies import crossing_media   # pylint: disable=import-outside-toplevel
      crossing_media.make(out, seed=f.seed)
  print(report(out))

