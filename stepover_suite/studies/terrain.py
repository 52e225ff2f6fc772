r"""Off flat ground: where the paper's detector and learner break, as curves; then
their figures and TERRAIN.md.

  python -m stepover_suite.terrain --output_dir=DIR [--workers=2] [--repeats=3] \
      [--seed=2722] [--scale=1] [--only=cross_rough_0mm__crossing,...]

Runs with `stepover_suite.runner.batch` (one run directory per condition and
controller, `--resume`-able), every one-leg condition with the paper's learner
(`learning`, `TRIALS` trials, the last `LAST` reported) and without learning
(`cpg`, `BASELINE_TRIALS` trials: it learns nothing, so every trial is a "last"
one):
- roughness (`ROUGHNESS`): `rough_random_psl_n6` from 0.5 mm RMS to where walking
  fails, beside `random_psl_n6` on the plane;
- slopes (`SLOPES`): `slope_random_psl_n6`, up and down;
- IR faults (`FAULTS`): `random_psl_n6` with per-beam gain, offset and drift errors;
- `varied_bars`: a new bar height, depth and shape every trial;
- the adaptive threshold (`ADAPTIVE`, `LearningParams.adaptive_k`) beside the plain
  detector at every slope and at roughness up to `ADAPTIVE_MAX_ROUGHNESS`, and the
  forward model given the trunk's height and pitch (`POSTURE`,
  `LearningParams.fim_posture`) on that rough ground, on the same seeds;
- the four-leg controller (`crossing`) on `cross_random_psl_n6` at two roughness
  levels and on the plane.
Then `report()` writes DIR/TERRAIN.md and DIR/figures/terrain_*.png from the tables.
`--only` runs just the named run directories (a study's committed directories keep
only the merged tables, not the parts a resume reads: remove the runs to make again
and name them here), then writes the report from every table in DIR.
"""

import dataclasses
import os

import numpy as np
import pandas as pd
from absl import app
from absl import flags

from stepover_suite.analysis import tables
from stepover_suite.common import calibration
from stepover_suite.common import timing
from stepover_suite.runner import batch as run_lib
from stepover_suite.runner import spec as spec_lib
from stepover_suite.studies import reproduce

BASE_DISTANCE = reproduce.default_base_distance()   # m: the reproduce's start
# s per trial: about 4 times a trial on the plane from BASE_DISTANCE (a robot that
# makes no headway on rough ground times out here).
TIME_LIMIT = 60.0
TRIALS = 200
BASELINE_TRIALS = 50
LAST = 50
ROUGHNESS = (0.0005, 0.001, 0.002, 0.003, 0.005)   # m RMS
SLOPES = (-5.0, -2.0, 2.0, 5.0)                     # degrees, > 0 uphill
FAULTS = {"gain10": "gain_sd=0.1", "offset5mm": "offset_m=0.005",
          "drift10mm": "drift_m=0.01"}
FOUR_LEG_ROUGHNESS = (0.0005, 0.001)
ADAPTIVE = "adaptive_k=3"   # LearningParams of the adaptive detector
# The adaptive detector runs on the slopes and up to this roughness (m RMS): beyond
# it the robot's walk, not its detector, fails first.
ADAPTIVE_MAX_ROUGHNESS = 0.002
# LearningParams of the forward model given the trunk's height and pitch; it runs on
# rough ground up to ADAPTIVE_MAX_ROUGHNESS.
POSTURE = "fim_posture=true,posture_scale=10"
# A stride is "far" (no bar in the beams' reach: 8-30 cm ahead of the bracket) when it
# began more than this far from the bar, or in a trial without one.
FAR_GAP = 0.4


@dataclasses.dataclass(frozen=True)
class Condition:
  """One ground or sensor condition: a task and its options."""
  name: str
  sweep: str          # roughness, slope, faults, bars
  level: float        # the sweep's x: mm RMS, degrees, or 0
  task: str
  task_options: str = None


def conditions():
  """Every one-leg condition of the study, the plane first."""
  out = [Condition("flat", "roughness", 0.0, "random_psl_n6")]
  out += [Condition(f"rough_{1000 * r:g}mm", "roughness", 1000 * r,
                    "rough_random_psl_n6", f"terrain.roughness_m={r:g}")
          for r in ROUGHNESS]
  out += [Condition(f"slope_{s:+g}deg", "slope", s, "slope_random_psl_n6",
                    f"terrain.slope_deg={s:g}") for s in SLOPES]
  out += [Condition(f"faults_{name}", "faults", 0.0, "random_psl_n6",
                    ",".join(f"sensor_faults.{v}" for v in text.split(",")))
          for name, text in FAULTS.items()]
  out.append(Condition("varied_bars", "bars", 0.0, "varied_bars"))
  return out


@dataclasses.dataclass(frozen=True)
class Experiment:
  """One run directory: a condition under one controller."""
  name: str
  condition: Condition
  controller: str     # learning, adaptive, cpg, crossing
  spec: spec_lib.BatchSpec


def experiments(repeats, seed, scale=1.0):
  """The run directories' names and specs (`scale`: a fraction of every count)."""
  n = lambda count: max(2, int(round(scale * count)))
  out = []
  for c in conditions():
    runs = [("learning", "learning", None, TRIALS), ("cpg", "cpg", None, BASELINE_TRIALS)]
    rough = c.sweep == "roughness" and c.level <= 1000 * ADAPTIVE_MAX_ROUGHNESS
    if c.sweep == "slope" or rough:
      runs.append(("adaptive", "learning", ADAPTIVE, TRIALS))
    if rough:
      runs.append(("posture", "learning", POSTURE, TRIALS))
    for label, controller, params, count in runs:
      out.append(Experiment(f"{c.name}__{label}", c, label, spec_lib.BatchSpec(
          task=c.task, controller=controller, repeats=repeats, trials=n(count),
          seed=seed, base_distance=BASE_DISTANCE, task_options=_options(c),
          params=params)))
  for r in (0.0,) + FOUR_LEG_ROUGHNESS:
    c = Condition(f"cross_rough_{1000 * r:g}mm", "four_legs", 1000 * r,
                  "cross_random_psl_n6",
                  f"terrain.roughness_m={r:g}" if r else None)
    out.append(Experiment(f"{c.name}__crossing", c, "crossing", spec_lib.BatchSpec(
        task=c.task, controller="crossing", repeats=repeats, trials=n(TRIALS),
        seed=seed, base_distance=BASE_DISTANCE, task_options=_options(c))))
  return out


def select(exps, names):
  """The experiments named in `names` (run directory names), in the study's order.

  Raises:
    ValueError: a name is not one of the study's runs.
  """
  known, wanted = [e.name for e in exps], set(names)
  unknown = sorted(wanted - set(known))
  if unknown:
    raise ValueError(f"--only: unknown runs {unknown}; allowed: {', '.join(known)}.")
  return [e for e in exps if e.name in wanted]


def _options(condition):
  """A condition's task options with the study's time limit."""
  return ",".join(filter(None, [condition.task_options, f"time_limit={TIME_LIMIT:g}"]))


def _read(run_dir, kind="trials"):
  return tables.read(*os.path.split(run_dir), kind=kind)


def false_strides(trials, strides, last=LAST):
  """Per repeat: strides with a detection per 100 strides with no bar in reach, on
  the second half of the opening walk (`walk`: after the forward model's first
  half of training) and in the last `last` obstacle trials before their approach
  (`between`); NaN for a controller without attention."""
  s = strides.merge(trials[["repeat", "trial", "obstacle_height_m"]],
                    on=["repeat", "trial"])
  s = s[s["stride"] >= 1]   # the start from rest detects nothing by design
  rows = []
  for repeat, r in s.groupby("repeat"):
    opening = r[r["trial"] == r["trial"].min()]
    walk = opening[opening["stride"] >= opening["stride"].max() / 2]
    obstacle = r[r["obstacle_height_m"] > 0]
    kept = obstacle["trial"].drop_duplicates().sort_values().tail(last)
    between = obstacle[obstacle["trial"].isin(kept)
                       & ~obstacle["in_approach"].astype(bool)]
    def rate(t):
      seen = t["n_detections"].dropna()   # strides the controller also closed
      return 100 * float((seen > 0).mean()) if len(seen) else float("nan")
    rows.append({"repeat": int(repeat), "walk": rate(walk), "between": rate(between),
                 "walk_strides": len(walk), "between_strides": len(between)})
  return pd.DataFrame(rows)


def _window_clean(trials):
  """The clean share of the obstacle trials whose gap at the reflex fell inside the
  reflex's clean window on the plane (`calibration.reflex_clean_window`): what the
  reflex itself does at gaps that always clear the bar on flat ground."""
  low, high = calibration.reflex_clean_window(timing.DEFAULT_PHYSICS_TIMESTEP)
  gap = trials["gap_at_reflex_m"]
  inside = trials[(gap >= low) & (gap <= high)]
  return float((inside["outcome"] == "clean").mean()) if len(inside) else float("nan")


def _signal_share(trials):
  """The share of clean obstacle trials (all of a repeat's, after the opening walk)
  in which the learner still raised a signal δ: a touch that was not the bar's."""
  clean = trials[trials["outcome"] == "clean"]
  return float((clean["delta"] != 0).mean()) if len(clean) else float("nan")


def summary(run_dir, last=LAST):
  """Per repeat of one run: clean share of the last `last` obstacle trials, falls and
  time-outs there, detections per approach (per obstacle trial, after the opening
  walk), the approach stride and the false-detection strides."""
  trials = _read(run_dir)
  obstacle = tables.obstacle_trials(trials)
  rows = []
  for repeat, t in obstacle.groupby("repeat"):
    block = t.tail(last)
    rows.append({"repeat": int(repeat), "trials": len(block),
                 "clean": float((block["outcome"] == "clean").mean()),
                 "falls": int((block["outcome"] == "fall").sum()),
                 "timeouts": int((block["outcome"] == "timeout").sum()),
                 "detections": float(block["n_detections"].mean()),
                 "stride_m": float(block["approach_stride_m"].mean()),
                 "gap_sd_m": float(block["gap_at_reflex_m"].std()),
                 "clean_signal": _signal_share(t),
                 "window_clean": _window_clean(t)})
  out = pd.DataFrame(rows)
  strides = _read(run_dir, "strides")
  if strides is not None and "n_detections" in strides and len(out):
    out = out.merge(false_strides(trials, strides, last), on="repeat", how="left")
  return out


def study_table(output_dir, repeats=None, seed=None, scale=1.0):
  """One row per run directory found: condition, sweep, level, controller, and the
  mean and range over repeats of `summary`'s columns."""
  rows = []
  for e in experiments(repeats or 1, seed or 0, scale):
    d = os.path.join(output_dir, e.name)
    if not tables.is_run_dir(d):
      continue
    s = summary(d)
    if not len(s):
      continue
    row = {"condition": e.condition.name, "sweep": e.condition.sweep,
           "level": e.condition.level, "controller": e.controller,
           "repeats": len(s), "trials": int(s["trials"].sum())}
    for col in ("clean", "falls", "timeouts", "detections", "stride_m", "gap_sd_m",
                "clean_signal", "window_clean", "walk", "between"):
      if col in s:
        row[col] = float(s[col].mean())
        row[col + "_lo"], row[col + "_hi"] = float(s[col].min()), float(s[col].max())
    rows.append(row)
  return pd.DataFrame(rows)


def crossing(table, threshold):
  """The lowest level at which `table`'s (one sweep, one controller) column
  `between` (false-detection strides per 100 between bars, trained) passes
  `threshold`, or None."""
  over = table[table["between"] > threshold]
  return float(over["level"].min()) if len(over) else None


def below_baseline(table, controller="learning"):
  """The lowest level of one sweep at which `controller`'s clean share falls below
  the no-learning one's (rows of both controllers), or None."""
  both = table.pivot_table(index="level", columns="controller", values="clean")
  if not {controller, "cpg"} <= set(both.columns):
    return None
  worse = both[both[controller] < both["cpg"]]
  return float(worse.index.min()) if len(worse) else None


def _range(row, col, fmt):
  if col not in row or not np.isfinite(row[col]):
    return "–"
  return f"{fmt(row[col])} ({fmt(row[col + '_lo'])}–{fmt(row[col + '_hi'])})"


def report(output_dir):
  """Writes TERRAIN.md and the figures from the tables; returns its text."""
  from stepover_suite.analysis import figures   # pylint: disable=import-outside-toplevel
  table = study_table(output_dir)
  figs = os.path.join(output_dir, "figures")
  os.makedirs(figs, exist_ok=True)
  table.to_csv(os.path.join(output_dir, "terrain_summary.csv"), index=False)
  lines = ["# Off flat ground", "",
           f"Every condition: the last {LAST} obstacle trials of {TRIALS} (learners) or "
           f"all {BASELINE_TRIALS} (`cpg`, no learning), per repeat; the mean over "
           "repeats and, in brackets, their range (min–max). *False strides*: strides "
           "with at least one detection per 100 strides with no bar in the beams' "
           "reach: *walk*, the second half of the opening walk (the forward model "
           "trains on its first half); *between*, the reported trials' strides that "
           f"began more than {100 * FAR_GAP:.0f} cm from the bar. *Detections*: "
           "cells fired per obstacle trial. *SD of the gap*: the spread of the toe's "
           "distance to the bar when the reflex swing lifts it (the clean window is "
           "≈ 1.4 cm wide, 5.3-6.7 cm on the plane). *Clean in the flat window*: "
           "the clean share of the trials (all of a repeat's) whose gap fell in "
           "the window that is always clean on the plane: what the reflex itself "
           "still does. *Clean trials with a δ*: of "
           "all clean obstacle trials, those in which the paw's touch sensors still "
           "gave the learner a signal (the ground's touches, not the bar's). "
           "`posture`: the forward model also given the trunk's height and pitch "
           f"({POSTURE}). `adaptive`: the detector with the "
           f"adaptive threshold ({ADAPTIVE}); `learning`: the paper's.", ""]
  if not len(table):
    lines.append("No run found.")
  pct = lambda v: f"{100 * v:.0f}%"
  num = lambda v: f"{v:.1f}"
  for sweep, unit in (("roughness", "mm RMS"), ("slope", "°"), ("faults", ""),
                      ("bars", ""), ("four_legs", "mm RMS")):
    t = table[table["sweep"] == sweep] if len(table) else table
    if not len(t):
      continue
    lines += [f"## {sweep.replace('_', ' ').capitalize()}", ""]
    lines += tables.markdown_table(
        ["condition", "level", "controller", "repeats", "clean", "false strides, walk",
         "false strides, between", "detections", "falls", "time-outs",
         "approach stride", "SD of the gap at the reflex", "clean in the flat window",
         "clean trials with a δ"],
        [[r["condition"], f"{r['level']:g} {unit}".strip(), r["controller"],
          r["repeats"], _range(r, "clean", pct), _range(r, "walk", num),
          _range(r, "between", num), _range(r, "detections", num),
          _range(r, "falls", num), _range(r, "timeouts", num),
          _range(r, "stride_m", lambda v: f"{100 * v:.2f} cm"),
          _range(r, "gap_sd_m", lambda v: f"{100 * v:.2f} cm"),
          _range(r, "window_clean", pct), _range(r, "clean_signal", pct)]
         for _, r in t.sort_values(["level", "controller"]).iterrows()])
    lines.append("")
    if sweep in ("roughness", "slope"):
      plain = t[t["controller"] == "learning"].sort_values("level")
      if sweep == "roughness":
        level = crossing(plain, 3.0)
        lines.append("The plain detector's false detections pass 3 per 100 strides "
                     "between bars at: "
                     + (f"{level:g} mm RMS." if level is not None
                        else "none of the levels run."))
      else:
        for sign, name in ((1, "uphill"), (-1, "downhill")):
          side = plain[np.sign(plain["level"]) == sign].copy()
          side["level"] = side["level"].abs()
          level = crossing(side, 3.0)
          lines.append(f"The plain detector's false detections pass 3 per 100 strides "
                       f"between bars {name} at: "
                       + (f"{level:g}°." if level is not None
                          else "none of the slopes run."))
      for controller, who in (("learning", "The paper's learner"),
                              ("adaptive", "The adaptive detector's learner"),
                              ("posture", "The posture-input model's learner")):
        lvl = below_baseline(t, controller)
        lines.append(f"{who}'s clean share falls below no learning's at: "
                     + (f"{lvl:g} {unit}." if lvl is not None
                        else "none of the levels run."))
      lines.append("")
      name = f"terrain_{sweep}.png"
      figures.terrain_sweep(t, sweep, unit, os.path.join(figs, name))
      lines += [f"![{sweep}](figures/{name})", ""]
  with open(os.path.join(output_dir, "TERRAIN.md"), "w") as f:
    f.write("\n".join(lines) + "\n")
  return "\n".join(lines)


def define_flags():
  """The command line's flags (defined only when run as a program)."""
  flags.DEFINE_string("output_dir", None, "Where everything goes.")
  flags.DEFINE_integer("workers", os.cpu_count() or 1, "Parallel repeats.",
                       lower_bound=1)
  flags.DEFINE_integer("repeats", 3, "Repeats of every run.", lower_bound=1)
  flags.DEFINE_integer("seed", 2722, "Root seed (2722: the report's; no parameter was "
                       "chosen on it).", lower_bound=0)
  flags.DEFINE_bool("report_only", False, "Only (re)write the report.")
  flags.DEFINE_float("scale", 1.0, "Fraction of every run's trials (a quick look).",
                     lower_bound=0.001, upper_bound=1.0)
  flags.DEFINE_list("only", None, "Only these runs (run directory names, e.g. "
                    "cross_rough_1mm__crossing); the report reads every table.")


def main(argv):
  del argv
  f = flags.FLAGS
  if not f.output_dir:
    raise app.UsageError("--output_dir is required.")
  out = f.output_dir
  exps = experiments(f.repeats, f.seed, f.scale)
  if f.only:
    try:
      exps = select(exps, f.only)
    except ValueError as e:
      raise app.UsageError(str(e)) from None
  if not f.report_only:
    run_lib.run_study(exps, out, f.workers)
  print(report(out))
