r"""The four-leg experiments: the whole robot over the bar, and the memory experiment;
then their figures, videos and FOUR_LEGS.md.

  python -m stepover_suite.four_legs --output_dir=DIR [--workers=2] [--repeats=3] \
      [--seed=3391] [--media] [--videos]

Runs with `stepover_suite.runner.batch` (one run directory per experiment, `--resume`-able):
- `cross_random_psl_n6`, `cross_random_psl_n10000` (200 trials) and `course` (200
  courses of 5 bars, reported over the last 50), controller `crossing`;
- a baseline (`BASELINE`): `cross_random_psl_n6` with the one-leg `learning`
  controller (no memory), as many repeats and trials as the `crossing` run of that
  task it is compared with;
- the bar's height (`HEIGHTS`): `cross_random_psl_n6` with bars of 0.5, 0.85 and
  1.5 cm (1 cm is the run above), with the memory's height scaling and, at
  `FIXED_HEIGHTS`, without (`height_ref=0`: the knees chosen at 1 cm for every bar),
  `HEIGHT_TRIALS` trials,
  each repeat's learner starting from the one `cross_random_psl_n6`'s repeat trained
  at 1 cm;
- `memory_removed` in each condition of `MEMORY_CONDITIONS`: the bar lowered before
  the fore legs reached it (seen only) with pauses of 0-10 s, and after they stepped
  over it with pauses of 0 s to 10 min, every trial pausing, each repeat's learner
  starting from the one `cross_random_psl_n10000`'s repeat trained (the same psl
  k/10000).
A run that starts from another's learner waits for its repeat (`BatchSpec.
initial_state`).
Then `report()` writes DIR/FOUR_LEGS.md and DIR/figures/four_legs_*.png, `--media`
(the default) the paw-height figure of one clean crossing, and `--videos` its mp4 and
a memory trial's (`crossing_media.py`).
"""



import dataclasses
import os

import numpy as np
import pandas as pd
from absl import app
from absl import flags

from stepover_suite.runner import batch as run_lib
from stepover_suite.runner import spec as spec_lib
from stepover_suite.runner import store
from stepover_suite.common import constants as names
from stepover_suite.analysis import tables
from stepover_suite.studies import reproduce

BASE_DISTANCE = reproduce.default_base_distance()   # m: the reproduce's start
TRIALS = {"cross_random_psl_n6": 200, "cross_random_psl_n10000": 200, "course": 200}
BASELINE_OF = "cross_random_psl_n6"   # the memory run the no-memory baseline matches
BASELINE = f"baseline_learning_{BASELINE_OF}"
SEEN_PAUSES = (0, 1, 2, 5, 10)          # s: McVea & Pearson's seen-only delays
STEPPED_PAUSES = (0, 10, 60, 600)       # s: up to their 10 min
# name: (lower, pause s)
MEMORY_CONDITIONS = {
    **{f"memory_seen_pause{p}": ("before_fore", float(p)) for p in SEEN_PAUSES},
    **{f"memory_stepped_pause{p}": ("after_fore", float(p)) for p in STEPPED_PAUSES}}
MEMORY_TRIALS = 20
LONG_PAUSE = 60.0          # s: conditions with pauses this long run fewer trials
LONG_PAUSE_TRIALS = 4
HEIGHTS = (0.005, 0.0085, 0.015)   # m: the bars beside the 1 cm of cross_random_psl_n6
# m: the bars with a fixed-knee run too. The IR sightings remember the 0.85 cm bar,
# like the 1 cm one, within `CrossingParams.height_band` of `height_ref`: the scaling
# leaves their knees as chosen at 1 cm.
FIXED_HEIGHTS = (0.005, 0.015)
HEIGHT_TRIALS = 30
FIXED_KNEES = "height_ref=0"       # CrossingParams: no height scaling
LAST = 50   # the block of trials "after learning"
TRIAL_S = 22.0   # s: a one-bar trial's walk, simulated, about (orders the queue only)
HEIGHT_SOURCE = "cross_random_psl_n6"        # the learners the heights start from
MEMORY_SOURCE = "cross_random_psl_n10000"    # the learners the memory starts from
HIND = ("LH", "RH")


@dataclasses.dataclass(frozen=True)
class Experiment:
  """One run directory of the four-leg experiments (`start_from`: the experiment
  whose learners its repeats start from; None: fresh learners)."""
  name: str
  spec: spec_lib.BatchSpec
  start_from: str = None


def experiments(repeats, seed, scale=1.0):
  """The run directories' names and specs (`scale`: a fraction of every count): the
  fresh learners' runs, then the runs that start from them, the longest first (the
  batch queues their repeats in this order: the short ones fill the last free
  workers)."""
  n = lambda count: max(2, int(round(scale * count)))
  out = [Experiment(task, spec_lib.BatchSpec(
      task=task, controller="crossing", repeats=repeats, trials=n(count), seed=seed,
      base_distance=BASE_DISTANCE)) for task, count in TRIALS.items()]
  memory_run = next(e.spec for e in out if e.name == BASELINE_OF)
  out.append(Experiment(BASELINE, dataclasses.replace(memory_run,
                                                      controller="learning")))
  started = []   # (a repeat's simulated time, about, s; the experiment)
  for h in HEIGHTS:
    runs = [(height_name(h), None)]
    if h in FIXED_HEIGHTS:
      runs.append((height_name(h, fixed=True), FIXED_KNEES))
    for name, crossing in runs:
      started.append((n(HEIGHT_TRIALS) * TRIAL_S, Experiment(name, spec_lib.BatchSpec(
          task="cross_random_psl_n6", controller="crossing", repeats=repeats,
          trials=n(HEIGHT_TRIALS), seed=seed, base_distance=BASE_DISTANCE,
          task_options=f"obstacle_height={h:g}", crossing_params=crossing),
          start_from=HEIGHT_SOURCE)))
  for name, (lower, pause) in MEMORY_CONDITIONS.items():
    count = n(LONG_PAUSE_TRIALS if pause >= LONG_PAUSE else MEMORY_TRIALS)
    started.append((count * (TRIAL_S + pause), Experiment(name, spec_lib.BatchSpec(
        task="memory_removed", controller="crossing", repeats=repeats,
        trials=count, seed=seed, base_distance=BASE_DISTANCE,
        task_options=f"lower={lower},pause={pause:g},pause_from=1"),
        start_from=MEMORY_SOURCE)))
  started.sort(key=lambda item: -item[0])   # stable: ties keep their order
  return out + [e for _, e in started]


def height_name(height, fixed=False):
  """The run directory of the height experiment at `height` (m)."""
  return f"height_{1000 * height:g}mm" + ("_fixed" if fixed else "")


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


def _last_block(run_dir, last):
  """The last `last` obstacle trials of every repeat, and the legs rows of those
  trials."""
  kept = _obstacle_trials(run_dir).groupby("repeat").tail(last)
  return kept, _legs(run_dir).merge(kept[["repeat", "trial"]], on=["repeat", "trial"])


def course_by_bar(run_dir, last=LAST):
  """Per bar of the course, over the last `last` courses of every repeat: the share
  with all four legs clean, each leg's clean share, where the leading leg first
  touched the bar when it did (counts by contact), and the share of the courses in
  which a trailing leg did not cross it clean (touched it or never passed it), among
  those where RF crossed it clean (`trailing_lost_rf_clean`) and those where it did
  not (`trailing_lost_rf_lost`; NaN: none)."""
  _, legs = _last_block(run_dir, last)
  rows = []
  for bar, b in legs.groupby("bar"):
    per_course = b.assign(clean=b["outcome"] == "clean").pivot_table(
        index=["repeat", "trial"], columns="leg", values="clean", aggfunc="all")
    rf_clean = per_course[names.RIGHT_FORE]
    trailing_lost = ~per_course[[leg for leg in names.LEGS
                                 if leg != names.RIGHT_FORE]].all(axis=1)
    rf = b[(b["leg"] == names.RIGHT_FORE) & (b["outcome"] != "clean")]
    rows.append({"bar": int(bar), "all_four": float(per_course.all(axis=1).mean()),
                 **{leg: float((b.loc[b["leg"] == leg, "outcome"] == "clean").mean())
                    for leg in names.LEGS},
                 "rf_contacts": rf["contact"].value_counts().to_dict(),
                 "trailing_lost_rf_clean": float(trailing_lost[rf_clean].mean()),
                 "trailing_lost_rf_lost": float(trailing_lost[~rf_clean].mean())})
  return pd.DataFrame(rows)


def pause_from(run_dir):
  """The first trial of a `memory_removed` run that paused (its `pause_from`)."""
  text = tables.run_flags(*os.path.split(run_dir)).get("task_options")
  return int(spec_lib.task_kwargs("memory_removed", text).get("pause_from", 0))


def started_trained(run_dir):
  """Whether a run's learners started from another run's (`initial_state`)."""
  return tables.run_flags(*os.path.split(run_dir)).get("initial_state") is not None


def memory_summary(run_dir, skip=None, legs_kept=HIND):
  """The paws of `legs_kept` over the bar's old place, per trial after the first
  `skip` (None: the trials before the run's `pause_from`): height over it, the leg's
  ordinary swing height and their ratio."""
  skip = pause_from(run_dir) - 1 if skip is None else skip
  legs = _legs(run_dir)
  legs = legs[legs["leg"].isin(legs_kept) & (legs["trial"] > skip)].copy()
  legs["ratio"] = legs["height_over_bar_m"] / legs["swing_height_m"]
  return legs


def height_summary(output_dir, last=LAST):
  """Per bar height and knee rule: the hind legs' clearance over the bar and peak
  height over it (medians, m), their clean share, and the memory's height estimate,
  over the last `last` trials of every repeat."""
  runs = [(0.01, False, "cross_random_psl_n6")]
  for h in HEIGHTS:
    runs += [(h, False, height_name(h)), (h, True, height_name(h, fixed=True))]
  rows = []
  for h, fixed, name in runs:
    run_dir = os.path.join(output_dir, name)
    if not tables.is_run_dir(run_dir):
      continue
    kept, legs = _last_block(run_dir, last)
    hind = legs[legs["leg"].isin(HIND)]
    rows.append({
        "height_m": h, "knees": "fixed" if fixed else "scaled", "run": name,
        "hind_steps": len(hind),
        "hind_clearance_m": float(hind["clearance_m"].median()),
        "hind_over_bar_m": float(hind["height_over_bar_m"].median()),
        "hind_clean": float((hind["outcome"] == "clean").mean()),
        "hind_knee": float(hind["knee_factor"].median()),
        "all_clean": float((kept["outcome"] == "clean").mean()),
        "memory_height_m": float(legs.loc[legs["leg"] == "RH",
                                          "memory_height_m"].median())})
  return pd.DataFrame(rows)


def pause_summary(output_dir, skip=None):
  """Per memory condition: the pause, the paws' step height over the bar's old
  place (median, m; LF, RF, and the hind legs), the share of hind steps ≥ 2× their
  ordinary swing, the trunk's and the odometry's travel over the pause, and the hind
  legs' error in where they stepped (memory's gap − the simulator's, median, m)."""
  rows = []
  for name, (lower, pause) in MEMORY_CONDITIONS.items():
    run_dir = os.path.join(output_dir, name)
    if not tables.is_run_dir(run_dir):
      continue
    legs = memory_summary(run_dir, skip, legs_kept=names.LEGS)
    hind = legs[legs["leg"].isin(HIND)]
    by_leg = {leg: legs.loc[legs["leg"] == leg, "height_over_bar_m"].median()
              for leg in ("LF", "RF")}
    gap_error = hind["memory_gap_m"] - hind["gap_at_swing_m"]
    rows.append({
        "condition": name, "lower": lower, "pause_s": pause,
        "hind_steps": int(hind["ratio"].notna().sum()),
        "LF_over_m": float(by_leg["LF"]), "RF_over_m": float(by_leg["RF"]),
        "hind_over_m": float(hind["height_over_bar_m"].median()),
        "hind_swing_m": float(hind["swing_height_m"].median()),
        "hind_ratio": float(hind["ratio"].median()),
        "hind_twice": float((hind["ratio"].dropna() >= 2).mean()),
        "trunk_pause_m": float(legs["pause_travel_m"].median()),
        "odometry_pause_m": float(legs["pause_odometry_m"].median()),
        "hind_gap_error_m": float(gap_error.median()),
        "hind_high_share": float(hind["memory_gap_m"].notna().mean()),
        "hind_strength": float(hind["memory_strength"].median()),
        "LF_strength": float(legs.loc[legs["leg"] == "LF", "memory_strength"].median()),
        "LF_swing_m": float(legs.loc[legs["leg"] == "LF", "swing_height_m"].median())})
  return pd.DataFrame(rows)


def mm_text(v):
  """A length in m as mm text, "–" for NaN."""
  return "–" if not np.isfinite(v) else f"{1000 * v:.1f} mm"


def num_text(v):
  """A number as text with two decimals, "–" for NaN."""
  return "–" if not np.isfinite(v) else f"{v:.2f}"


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
  for name in [*TRIALS, BASELINE]:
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
  course_dir = os.path.join(output_dir, "course")
  if tables.is_run_dir(course_dir):
    lines += ["## The course, bar by bar", "",
              f"The last {LAST} courses of every repeat: per bar, the share of "
              "courses with all four legs clean there, each leg's clean share, "
              "where the leading leg (RF) first touched the bar when it did, and "
              "the share of the courses in which a trailing leg (LF, LH, RH) did "
              "not cross it clean, where RF crossed it clean and where it did not.",
              ""]
    lines += tables.markdown_table(
        ["bar", "all four clean", *names.LEGS, "RF's touches",
         "a trailing leg not clean: RF clean", "RF not"],
        [[r.bar + 1, f"{100 * r.all_four:.0f}%",
          *(f"{100 * getattr(r, leg):.0f}%" for leg in names.LEGS),
          ", ".join(f"{k} {v}" for k, v in r.rf_contacts.items()) or "–",
          tables.percent(r.trailing_lost_rf_clean),
          tables.percent(r.trailing_lost_rf_lost)]
         for r in course_by_bar(course_dir).itertuples()])
    lines.append("")
  if curves:
    figures.four_leg_learning_curves(curves, os.path.join(figs,
                                                          "four_legs_learning.png"))
    lines += ["![learning](figures/four_legs_learning.png)", ""]
  heights = height_summary(output_dir)
  if len(heights):
    trained = started_trained(os.path.join(output_dir, heights["run"].iloc[-1]))
    which = (f"every trial of every repeat, each repeat's learner starting from the "
             f"one the same repeat of `{HEIGHT_SOURCE}` trained at 1 cm (the 1 cm "
             f"rows: that run's last {LAST} trials)" if trained
             else f"the last {LAST} trials of every repeat")
    lines += ["## The bar's height in the memory", "",
              f"`cross_random_psl_n6` at each bar height, {which}; `scaled`: the "
              "trailing legs' high-swing knee flexion scales with the height the IR "
              "sightings gave (the default); `fixed`: "
              "the knees chosen at 1 cm for every bar (`height_ref=0`). Medians over "
              "the hind legs' (LH, RH) steps over the bar.", ""]
    lines += tables.markdown_table(
        ["bar", "knees", "hind steps", "remembered height (RH)", "hind knee (θ_sw)",
         "hind clearance", "hind peak over the bar", "hind clean", "all four clean"],
        [[f"{100 * r.height_m:g} cm", r.knees, r.hind_steps,
          f"{1000 * r.memory_height_m:.1f} mm", f"{r.hind_knee:.2f}",
          f"{1000 * r.hind_clearance_m:.1f} mm", f"{1000 * r.hind_over_bar_m:.1f} mm",
          f"{100 * r.hind_clean:.0f}%", f"{100 * r.all_clean:.0f}%"]
         for r in heights.itertuples()])
    figures.memory_height_scaling(heights, os.path.join(figs, "four_legs_height.png"))
    lines += ["", "![height](figures/four_legs_height.png)", ""]
  pauses = pause_summary(output_dir)
  if len(pauses):
    first = os.path.join(output_dir, pauses["condition"].iloc[0])
    which = (f"every trial, each repeat's learner starting from the one the same "
             f"repeat of `{MEMORY_SOURCE}` trained" if started_trained(first) else
             f"trials after the first {pause_from(first) - 1} of each repeat (a "
             "trained learner)")
    lines += ["## The memory experiment: seen only, and stepped over", "",
              f"`memory_removed`, {which}. *Seen*: the bar sunk when RF's toe is "
              "15 cm from it, before any fore leg reached it, the robot standing for "
              "the pause. *Stepped*: sunk once both fore paws stood past it. Heights "
              "are of the paw's lowest corner over the bar's place (medians); the "
              "trunk's and the odometry's travel are over the pause; the hind legs' "
              "error is the gap they estimated at their high swing's stance minus "
              "the simulator's. Hind high swings: the share of hind steps over the "
              "place that the memory made high swings, and the bar's median strength "
              "exp(−age/τ) when they were chosen (LF's: the same for LF); the "
              "memory's decay, measured where it acts.", ""]
    lines += tables.markdown_table(
        ["condition", "pause", "hind steps", "LF over the place (its ordinary swing)",
         "RF over the place", "hind over the place", "hind ordinary swing",
         "hind ratio", "hind ≥ 2×", "hind high swings (their strength)",
         "LF's strength", "trunk in the pause", "odometry in the pause",
         "hind gap error"],
        [[r.condition, f"{r.pause_s:g} s", r.hind_steps,
          f"{mm_text(r.LF_over_m)} ({mm_text(r.LF_swing_m)})", mm_text(r.RF_over_m),
          mm_text(r.hind_over_m), mm_text(r.hind_swing_m), f"{r.hind_ratio:.2f}",
          f"{100 * r.hind_twice:.0f}%",
          f"{100 * r.hind_high_share:.0f}% ({num_text(r.hind_strength)})",
          num_text(r.LF_strength), mm_text(r.trunk_pause_m),
          mm_text(r.odometry_pause_m),
          mm_text(r.hind_gap_error_m)]
         for r in pauses.itertuples()])
    figures.memory_decay(pauses, os.path.join(figs, "four_legs_memory.png"))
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
  flags.DEFINE_integer("seed", 3391, "Root seed (3391: the report's; no parameter "
                       "was chosen on it).",
                       lower_bound=0)
  flags.DEFINE_bool("media", True, "Also the paw-height figure of one clean "
                    "crossing.")
  flags.DEFINE_bool("videos", False, "Also film that crossing and a memory trial "
                    "(mp4s; the `video` extra and an offscreen OpenGL; implies "
                    "--media).")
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
    run_lib.run_study(experiments(f.repeats, f.seed, f.scale), out, f.workers)
    if f.media or f.videos:   # the videos film the media's clean crossing
      from stepover_suite.studies import crossing_media   # pylint: disable=import-outside-toplevel
      crossing_media.make(out, seed=f.seed, initial_state=store.state_path(
          os.path.join(out, HEIGHT_SOURCE), 0), videos=f.videos)
  print(report(out))

