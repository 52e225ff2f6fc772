"""REPORT.md's sections on the reproduce's extended part (`reproduce --extended`): the
interference grid, the heights interleaved trial by trial, and Figs. 11-12 at the
paper's 2 m start beside the shortened one. Read from the tables only.
"""

import math
import os

import numpy as np

from stepover_suite.analysis import interference
from stepover_suite.analysis import tables

START_2M_DIR = "start_2m"
INTERLEAVED = "size_interleaved"
HEIGHTS_M = (0.005, 0.0085, 0.01)
INTERLEAVED_SKIP = 100   # trials: the interleaved heights are judged after these
_A_K = 10.0              # deg: the nominal amplitude, √μ at μ = 100


def _cm(h):
  return f"{h * 100:g} cm"


def failure_by_height(trials, skip=0):
  """Per repeat, {height: share of its obstacle trials after `skip` not clean}."""
  t = tables.obstacle_trials(trials)
  t = t[t["trial"] > skip]
  return {h: [float(np.mean(g.loc[g["obstacle_height_m"] == h, "outcome"] != "clean"))
              for _, g in t.groupby("repeat")] for h in HEIGHTS_M}


def modulation_by_height(trials, skip=0):
  """Per repeat, {height: mean |√μ − a_k| of the approach, deg} after `skip`."""
  t = tables.obstacle_trials(trials)
  t = t[t["trial"] > skip]
  dev = (np.sqrt(t["approach_mu"]) - _A_K).abs()
  return {h: [float(dev[(t["obstacle_height_m"] == h) & (t["repeat"] == r)].mean())
              for r in sorted(t["repeat"].unique())] for h in HEIGHTS_M}


_table = tables.markdown_table


def interleaved_section(output_dir):
  t = tables.read(output_dir, INTERLEAVED)
  if t is None:
    return []
  base = tables.read(os.path.join(output_dir, tables.BASELINE_DIR), INTERLEAVED)
  fail, mod = failure_by_height(t, INTERLEAVED_SKIP), modulation_by_height(
      t, INTERLEAVED_SKIP)
  t_ob = tables.obstacle_trials(t)
  t_ob = t_ob[t_ob["trial"] > INTERLEAVED_SKIP]
  base_fail = failure_by_height(base) if base is not None else {}
  rows = []
  for h in HEIGHTS_M:
    det = t_ob.loc[t_ob["obstacle_height_m"] == h].groupby("repeat")["n_detections"]
    rows.append((_cm(h), tables.ci(fail[h], ".0%"),
                 f"{np.mean(base_fail[h]):.0%}" if h in base_fail else "–",
                 tables.ci(mod[h], ".2f"), tables.ci(list(det.mean()), ".1f")))
  return ["", "## The bar heights interleaved trial by trial", "",
          f"`{INTERLEAVED}`: 0.5, 0.85 and 1 cm equally often in a shuffled order, at "
          f"random psl (N = 10000); trials {INTERLEAVED_SKIP + 1}–"
          f"{int(t['trial'].max())} of each repeat. The modulation is the approach's "
          "mean |√μ − a_k| (deg): how far the learned stride departs from the nominal "
          "one. No learning: the `cpg` controller on the same schedule.", ""] + _table(
              ("height", "not clean (learning)", "not clean (no learning)",
               "modulation |√μ − a_k|, deg", "detections / trial"), rows)


def _random_cells(t):
  last = [np.mean(g.tail(tables.BLOCK)["outcome"] == "clean")
          for _, g in tables.obstacle_trials(t).groupby("repeat")]
  return (tables.ci(tables.first_peak(t), ".1f"), tables.ci(tables.final_count(t), ".1f"),
          tables.ci(last, ".0%"))


def start_2m_section(output_dir):
  far = os.path.join(output_dir, START_2M_DIR)
  runs = [task for task in tables.TASKS if tables.read(far, task) is not None]
  if not runs:
    return []
  rows = []
  for task in runs:
    t2 = tables.read(far, task)
    n = int(tables.obstacle_trials(t2).groupby("repeat").size().max())
    near = tables.read(output_dir, task)
    near = None if near is None else near[near["trial"] <= n]
    for label, t in (("2 m", t2), ("shortened", near)):
      if t is None:
        continue
      if task.startswith("random_psl"):
        peak, final, clean = _random_cells(t)
        detail = f"first peak {peak}; final {final} signals / 50; last 50 clean {clean}"
      else:
        key = "gait" if task.startswith("gait") else "obstacle_height_m"
        detail = "; ".join(
            f"{_cm(v) if key != 'gait' else v}: signals {np.mean(b['delta'] != 0):.0%}, "
            f"clean {np.mean(b['outcome'] == 'clean'):.0%}"
            for v, b in tables.change_blocks(t, key))
      rows.append((task, label, n, detail))
  return ["", "## The paper's 2 m start", "",
          "Figs. 11-12's main tasks from the paper's 2 m start (`start_2m/`) beside the "
          "shortened start, over the same first trials of the same repeat seeds.", ""
          ] + _table(("task", "start", "trials", "result"), rows)


def interference_section(output_dir):
  table = interference.summary(output_dir)
  if not len(table):
    return []
  rows = []
  for arm in sorted(table["arm"].unique()):
    t = table[(table["arm"] == arm) & (table["psl_a"] != table["psl_b"])]
    third = np.nanquantile(t["overlap"], [1 / 3, 2 / 3]) if len(t) else (math.nan,) * 2
    low, high = t[t["overlap"] <= third[0]], t[t["overlap"] >= third[1]]
    rows.append((arm, len(t), int(t["repeats"].max()) if len(t) else 0,
                 f"{interference.rank_correlation(table, arm):.2f}",
                 f"{low['signals_a_again'].mean():.2f} (overlap ≤ {third[0]:.2f})",
                 f"{high['signals_a_again'].mean():.2f} (overlap ≥ {third[1]:.2f})",
                 f"{t['relearn_share'].mean():.0%}"))
  return ["", "## Interference grid", "",
          "The paired schedule at every pair of start positions a, b of "
          f"{sorted(set(table['psl_a']))} (a ≠ b), with the start's detections "
          "silenced (the default) and on (`start_strides=0`). The overlap is the "
          "Jaccard index of the two bar-only activation patterns (the cells fired in "
          "blocks a and b's obstacle trials); the figure is "
          "`figures/interference_grid.png`.", ""] + _table(
              ("arm", "pairs", "repeats", "Spearman ρ (overlap, signals in a′)",
               "signals in a′, least overlap third", "signals in a′, most overlap third",
               "repeats re-learning a′"), rows)


def sections(output_dir):
  """The extended part's REPORT.md lines (empty without its tables)."""
  return (interference_section(output_dir) + interleaved_section(output_dir)
          + start_2m_section(output_dir))


def make_figures(output_dir):
  """The extended part's figures; returns the PNG paths."""
  table = interference.summary(output_dir)
  if not len(table):
    return []
  return [interference.figure(table, os.path.join(output_dir, "figures",
                                                  "interference_grid.png"))]
