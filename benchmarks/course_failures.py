"""Where a course's bars are lost: per bar, the leading leg's approach and outcome.

Runs `course` with the `crossing` controller on tuning seeds and, per bar k of every
course, prints over the last `--last` courses:
- RF's outcome at bar k and where it first touched it (the legs table's contact),
  and the other legs' clean shares;
- its gap at the reflex swing's lift-off (the simulator's), against the reflex's clean
  window;
- the attention cells fired in bar k's approach (from RF's re-arming, or the trial's
  start, to its reflex swing), split into those fired while the bar was farther than
  the beams reach (`FAR` m ahead of RF's toe: false ones), those fired while a trailing
  leg was in a modified swing, and the rest;
- the learning signals δ raised in RF's reflex at bar k;
- the median hip μ of the CPG over bar k's approach (100: the nominal stride);
- the trunk's yaw (deg, `Quadruped.trunk_yaw`) when RF's reflex swing began at bar k,
  and the most |yaw| and |y| (m) of the course;
- and the δ that RF's sole landings on the bar raised, per bar;
- per trailing leg (LF, LH, RH), its bars lost where RF crossed clean and where RF
  did not, and at the bars RF crossed clean its clean share against the gap its
  planner used for its high swing (the legs table's `memory_gap_m`, 1 cm bins) and
  the simulator's gap at the swing that first took its paw over the bar (that high
  swing, or an ordinary one begun before it);
- then, over every bar, RF's outcome against its gap at the reflex (bins around the
  clean window; "no reflex": no swing took RF's paw over the bar, the reflex not
  begun, a collision before its lift-off, or the course ended first), against the
  far cells of its approach and against the approach's length (RF's toe to the bar
  when the approach began): what a bar's outcome follows.

The simulator's bar places are read here only to judge; the controller sees none.

  python benchmarks/course_failures.py [--seeds=50,51] [--trials=120] [--last=50]
"""

import collections
import math

import numpy as np
import pandas as pd
from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.common import calibration
from stepover_suite.common import constants as names
from stepover_suite.common import overrides
from stepover_suite.common import timing
from stepover_suite.controllers import cpg as cpg_lib
from stepover_suite.controllers import params as params_lib
from stepover_suite.studies import reproduce

_SEEDS = flags.DEFINE_list("seeds", ["50", "51"], "Seeds (50-52: tuning).")
_TASK = flags.DEFINE_string("task", "course", "A four-leg task (course, cross_*).")
_TRIALS = flags.DEFINE_integer("trials", 120, "Courses after the opening walk.")
_LAST = flags.DEFINE_integer("last", 50, "Courses counted, the last ones.")
_PARAMS = flags.DEFINE_list("param", [], "LearningParams overrides, name=value.")
_CROSSING = flags.DEFINE_list("crossing_param", [], "CrossingParams overrides.")
_CPG = flags.DEFINE_list("cpg_param", [], "CPGParams overrides (e.g. the reflex's "
                         "reflex_knee_factor).")
_OUT = flags.DEFINE_string("out", None, "Also write the rows to this CSV.")
FAR = 0.40   # m ahead of RF's toe: past the farthest beam's floor hit (30 cm + bracket)
_RF = names.RIGHT_FORE_INDEX
_OTHERS = tuple(leg for leg in names.LEGS if leg != names.RIGHT_FORE)


def run(seed, trials, params=None, crossing_params=None, task_name="course",
        cpg_params=None):
  """Rows per (course, bar): RF's outcome, gap at reflex and the approach's cells."""
  env = suite.load("stepover", task_name, task_kwargs={
      "random": seed, "num_trials": trials,
      "base_distance": reproduce.default_base_distance()})
  ctrl = controllers.make("crossing", env, params=params,
                          crossing_params=crossing_params, cpg_params=cpg_params)
  lead, task = ctrl.lead, env.task
  walker = task.walker
  counts = collections.Counter()
  state = {"bar": 0}
  end_phase = lead.attention.end_phase

  def counting_end_phase(j, learn=True):
    result = end_phase(j, learn)
    # Not while gated (the reflex) nor in the start from rest: cells that fire.
    if (result is not None and learn
        and not lead._stride < lead.params.start_strides):   # pylint: disable=protected-access
      fired = int(np.count_nonzero(result[3]))
      if fired and state["bar"] is not None and state["x"] is not None:
        gap = state["x"] - state["toe"]
        modified = any(s != cpg_lib.SWING_IDLE for k, s in
                       enumerate(lead.cpg.swing_states()) if k != _RF)
        kind = "far" if gap > FAR else ("trailing_swing" if modified else "near")
        counts[(state["trial"], state["bar"], kind)] += fired
    return result

  lead.attention.end_phase = counting_end_phase
  rearm = lead.rearm_reflex

  def recording_rearm(*args, **kwargs):
    state["rearmed"] = True
    return rearm(*args, **kwargs)

  lead.rearm_reflex = recording_rearm
  rows = []
  ctrl.reset_learning()
  for trial in range(trials + 1):
    ts = env.reset()
    ctrl.begin_trial()
    state.update(trial=trial, bar=None, x=None, toe=0.0, rearmed=False)
    # RF's toe to each bar when its approach began (the trial's start, a re-arm), m.
    approach = {}
    deltas = collections.Counter()
    mus = collections.defaultdict(list)
    yaws = {}
    most_yaw = most_y = 0.0
    while not ts.last():
      rf_bar = task._rf_bar   # pylint: disable=protected-access
      state["bar"] = rf_bar
      state["x"] = (task._bars[rf_bar]["x"] if rf_bar is not None else None)   # pylint: disable=protected-access
      state["toe"] = walker.toe_x(env.physics, _RF)
      before = lead.signal.delta
      ts = env.step(ctrl.step(ts))
      if lead.signal.delta and not before and rf_bar is not None:
        deltas[rf_bar] = lead.signal.delta   # raised in bar rf_bar's reflex
      yaw = math.degrees(walker.trunk_yaw(env.physics))
      most_yaw = max(most_yaw, abs(yaw))
      most_y = max(most_y, abs(float(env.physics.data.qpos[1])))
      if lead.last_events & cpg_lib.EVENT_REFLEX_START and rf_bar is not None:
        yaws[rf_bar] = yaw
      if rf_bar is not None:
        mus[rf_bar].append(lead.cpg.mu)
      start = state["rearmed"] or (rf_bar == 0 and 0 not in approach)
      ahead = task._rf_bar   # pylint: disable=protected-access
      if start and ahead is not None:
        bar_x = task._bars[ahead]["x"]   # pylint: disable=protected-access
        approach[ahead] = bar_x - walker.toe_x(env.physics, _RF)
      state["rearmed"] = False
    if not task.current_trial.has_obstacle:
      continue
    legs = task.leg_records()
    all_clean = {k: all(r["outcome"] == "clean" for r in legs if r["bar"] == k)
                 for k in {r["bar"] for r in legs}}
    leg_row = {(r["bar"], r["leg"]): r for r in legs}
    planned = {(r["bar"], r["leg"]): r["memory_gap_m"] for r in ctrl.leg_records()}
    for r in legs:
      if r["leg"] != names.RIGHT_FORE:
        continue
      k = r["bar"]
      rows.append({"seed": seed, "trial": trial, "bar": k, "outcome": r["outcome"],
                   "contact": r["contact"], "gap_at_swing_m": r["gap_at_swing_m"],
                   "delta": deltas.get(k, 0), "approach_m": approach.get(k, math.nan),
                   "all_four_clean": all_clean[k],
                   **{f"{leg}_clean": leg_row[(k, leg)]["outcome"] == "clean"
                      for leg in _OTHERS if (k, leg) in leg_row},
                   **{f"{leg}_contact": leg_row[(k, leg)]["contact"]
                      for leg in _OTHERS if (k, leg) in leg_row},
                   **{f"{leg}_planned_gap_m": planned.get((k, leg), math.nan)
                      for leg in _OTHERS},
                   **{f"{leg}_gap_m": leg_row[(k, leg)]["gap_at_swing_m"]
                      for leg in _OTHERS if (k, leg) in leg_row},
                   "mu_median": float(np.median(mus[k])) if mus[k] else float("nan"),
                   "yaw_at_reflex_deg": yaws.get(k, float("nan")),
                   "course_most_yaw_deg": most_yaw, "course_most_y_m": most_y,
                   **{f"cells_{kind}": counts[(trial, k, kind)]
                      for kind in ("far", "trailing_swing", "near")}})
  return pd.DataFrame(rows)


_FAR_EDGES = (0, 1, 6, 21, 51, math.inf)   # far cells: 0, 1-5, 6-20, 21-50, > 50
_PLANNED_EDGES = (-math.inf,) + tuple(k / 100 for k in range(0, 11)) + (math.inf,)   # m
_APPROACH_EDGES = (-math.inf, 0.3, 0.4, 0.5, 0.6, 0.8, math.inf)   # m


def _gap_edges(low, high):
  """Gap bins (m) around the reflex's clean window [low, high]."""
  return (-math.inf, 0.04, 0.05, low, high, 0.075, 0.085, math.inf)


def by_bins(rows, column, edges):
  """(label, rows) per bin [edges[k], edges[k+1]) of `column`, empty bins left out;
  a length (`*_m`) is labelled in cm, a count by its first and last value."""
  for lo, hi in zip(edges[:-1], edges[1:]):
    b = rows[rows[column].between(lo, hi, inclusive="left")]
    if not len(b):
      continue
    if column.endswith("_m"):
      label = (f"< {100 * hi:.1f}" if lo == -math.inf else f"≥ {100 * lo:.1f}"
               if hi == math.inf else f"{100 * lo:.1f}-{100 * hi:.1f}")
    else:
      label = (f"> {lo - 1:g}" if hi == math.inf else f"{lo:g}" if hi == lo + 1
               else f"{lo:g}-{hi - 1:g}")
    yield label, b


def main(argv):
  del argv
  try:   # a bad override: one line that names the allowed fields
    params, crossing, cpg = (
        overrides.dataclass_from_text(cls, flag.value, f"--{flag.name}")
        if flag.value else None for cls, flag in (
            (params_lib.LearningParams, _PARAMS), (params_lib.CrossingParams, _CROSSING),
            (cpg_lib.CPGParams, _CPG)))
  except ValueError as e:
    raise app.UsageError(str(e)) from None
  low, high = calibration.reflex_clean_window(timing.DEFAULT_PHYSICS_TIMESTEP)
  frames = [run(int(s), _TRIALS.value, params, crossing, _TASK.value, cpg)
            for s in _SEEDS.value]
  df = pd.concat(frames)
  last = df[df["trial"] > df.groupby("seed")["trial"].transform("max") - _LAST.value]
  print(f"{_TASK.value}, seeds {','.join(_SEEDS.value)}, last {_LAST.value} courses; reflex "
        f"clean window {100 * low:.1f}-{100 * high:.1f} cm")
  courses = last.groupby(["seed", "trial"])["all_four_clean"].all()
  print(f"courses all four clean at every bar: {100 * courses.mean():.0f}%; (course, "
        f"bar) pairs all four clean: {100 * last['all_four_clean'].mean():.0f}%")
  per_course = last.groupby(["seed", "trial"])[["course_most_yaw_deg",
                                                 "course_most_y_m"]].first()
  print(f"the trunk in a course, median (90th percentile) of the most: |yaw| "
        f"{per_course['course_most_yaw_deg'].median():.1f}° "
        f"({per_course['course_most_yaw_deg'].quantile(0.9):.1f}°), |y| "
        f"{per_course['course_most_y_m'].median():.2f} m "
        f"({per_course['course_most_y_m'].quantile(0.9):.2f} m)")
  print("bar | all four clean | RF clean | RF contacts | LF / LH / RH clean | gap at "
        "reflex (median, in window) | cells per approach: far / during trailing "
        "swings / near | δ −1 / +1 | median μ in the approach | median |yaw| at the "
        "reflex")
  if _OUT.value:
    df.to_csv(_OUT.value, index=False)
  for k, b in last.groupby("bar"):
    contacts = b.loc[b["outcome"] != "clean", "contact"].value_counts().to_dict()
    others = " / ".join(f"{100 * b[leg + '_clean'].mean():.0f}%" for leg in _OTHERS)
    gap = b["gap_at_swing_m"]
    inside = gap.between(low, high).mean()
    print(f"{k} | {100 * b['all_four_clean'].mean():.0f}% | "
          f"{100 * (b['outcome'] == 'clean').mean():.0f}% | {contacts} | "
          f"{others} | "
          f"{100 * gap.median():.1f} cm, {100 * inside:.0f}% | "
          f"{b['cells_far'].mean():.1f} / {b['cells_trailing_swing'].mean():.1f} / "
          f"{b['cells_near'].mean():.1f} | {(b['delta'] < 0).mean():.2f} / "
          f"{(b['delta'] > 0).mean():.2f} | μ {b['mu_median'].median():.0f} | "
          f"{b['yaw_at_reflex_deg'].abs().median():.1f}°")
  print("RF's gap at the reflex (cm) | share of approaches | RF clean | all four clean "
        "| RF's contacts")
  bins = list(by_bins(last, "gap_at_swing_m", _gap_edges(low, high)))
  no_reflex = last[last["gap_at_swing_m"].isna()]
  if len(no_reflex):
    bins.append(("no reflex", no_reflex))
  for edges, b in bins:
    print(f"{edges} | {100 * len(b) / len(last):.0f}% | "
          f"{100 * (b['outcome'] == 'clean').mean():.0f}% | "
          f"{100 * b['all_four_clean'].mean():.0f}% | "
          f"{b.loc[b['outcome'] != 'clean', 'contact'].value_counts().to_dict()}")
  print("far cells in the approach | share of approaches | RF clean | gap in the "
        "window")
  for edges, b in by_bins(last, "cells_far", _FAR_EDGES):
    print(f"{edges} | {100 * len(b) / len(last):.0f}% | "
          f"{100 * (b['outcome'] == 'clean').mean():.0f}% | "
          f"{100 * b['gap_at_swing_m'].between(low, high).mean():.0f}%")
  print("RF's toe to the bar as its approach began (cm) | share of approaches | RF "
        "clean | gap in the window | median gap at the reflex")
  for edges, b in by_bins(last, "approach_m", _APPROACH_EDGES):
    print(f"{edges} | {100 * len(b) / len(last):.0f}% | "
          f"{100 * (b['outcome'] == 'clean').mean():.0f}% | "
          f"{100 * b['gap_at_swing_m'].between(low, high).mean():.0f}% | "
          f"{100 * b['gap_at_swing_m'].median():.1f}")
  sole = last[last["contact"] == "sole"]
  print("RF's sole landings: δ per bar (−1 / 0 / +1):", {
      int(k): tuple(int((b["delta"] == d).sum()) for d in (-1, 0, 1))
      for k, b in sole.groupby("bar")})
  trailing_legs(last)


def trailing_legs(last):
  """Prints where the trailing legs lose their bars: with RF clean there or not, and
  at RF's clean bars against the gap each leg's planner used for its high swing."""
  rf_clean = last["outcome"] == "clean"
  print("trailing leg | bars lost where RF was clean (of them, by contact) | bars "
        "lost where RF was not")
  for leg in _OTHERS:
    lost = ~last[f"{leg}_clean"]
    print(f"{leg} | {100 * lost[rf_clean].mean():.1f}% of {int(rf_clean.sum())} "
          f"{last.loc[lost & rf_clean, f'{leg}_contact'].value_counts().to_dict()} | "
          f"{100 * lost[~rf_clean].mean():.1f}% of {int((~rf_clean).sum())}")
  print("at bars RF crossed clean: trailing leg | planned gap at its high swing (cm) "
        "| its high swings | clean | the simulator's gap at the swing that first "
        "took its paw over the bar (median, cm)")
  clean_bars = last[rf_clean]
  for leg in _OTHERS:
    for edges, b in by_bins(clean_bars, f"{leg}_planned_gap_m", _PLANNED_EDGES):
      print(f"{leg} | {edges} | {len(b)} | {100 * b[f'{leg}_clean'].mean():.0f}% | "
            f"{100 * b[f'{leg}_gap_m'].median():.1f}")


if __name__ == "__main__":
  app.run(main)
