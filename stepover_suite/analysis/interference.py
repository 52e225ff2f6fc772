"""The interference grid: the paired schedule at many pairs of start positions, and
whether a's re-learning after b grows with how much the two approaches' activation
patterns overlap (the paper's claim for Figs. 8-9).

A reproduce directory's extended part keeps one run directory per pair and arm:

  interference/<arm>/a<psl a>_b<psl b>/   (trials.parquet, patterns.parquet)

A start position's bar-only activation pattern (AP) is the set of cells that fired in
its first block's obstacle trials (a: trials 1-10, b: 11-20; the walks, where the
forward model is untrained or nothing is there, left out). A pair's overlap is the
Jaccard index of the two APs, per repeat, averaged over repeats.
"""

import os

import numpy as np
import pandas as pd

from stepover_suite.analysis import tables

DIR = "interference"


def grid_dir(arm, psl_a, psl_b):
  """One pair's run directory, relative to the reproduce directory."""
  return os.path.join(DIR, arm, f"a{psl_a:g}_b{psl_b:g}")


def _pair(name):
  a, b = name[1:].split("_b")
  return float(a), float(b)


def cells(patterns, trials):
  """The set of (i, j) cells that fired in `trials` (trial indices) of `patterns`."""
  p = patterns[patterns["trial"].isin(list(trials))]
  return set(zip(p["i"], p["j"]))


def jaccard(a, b):
  """|a ∩ b| / |a ∪ b| of two sets of cells (nan if both are empty)."""
  union = len(a | b)
  return len(a & b) / union if union else float("nan")


def _first_blocks(trials):
  """(repeat, trial) of the obstacle trials of blocks a and b."""
  edges = tables.block_edges(trials)
  t = trials[trials["obstacle_height_m"] > 0]
  t = t[t["trial"].between(edges[0][0], edges[1][1], inclusive="left")]
  return set(zip(t["repeat"], t["trial"]))


def bar_only_patterns(patterns, trials):
  """The rows of `patterns` of the obstacle trials of blocks a and b (Fig. 9)."""
  keep = _first_blocks(trials)
  return patterns[[k in keep for k in zip(patterns["repeat"], patterns["trial"])]]


def block_overlap(patterns, trials):
  """Per repeat, the Jaccard overlap of the bar-only APs of blocks a and b."""
  edges = tables.block_edges(trials)
  out = []
  for repeat, p in patterns.groupby("repeat"):
    t = trials[(trials["repeat"] == repeat) & (trials["obstacle_height_m"] > 0)]
    a = cells(p, t["trial"][t["trial"].between(*edges[0], inclusive="left")])
    b = cells(p, t["trial"][t["trial"].between(*edges[1], inclusive="left")])
    out.append(jaccard(a, b))
  return np.array(out)


def summary(output_dir):
  """One row per arm and pair: psl a and b, repeats, the overlap of the bar-only APs,
  the learning signals in b and in a′ (mean over repeats), the share of repeats with
  a signal in a′, the signals in the replay a′ + b′; empty without a grid."""
  rows = []
  root = os.path.join(output_dir, DIR)
  arms = sorted(os.listdir(root)) if os.path.isdir(root) else []
  for arm in arms:
    for name in sorted(os.listdir(os.path.join(root, arm))):
      run = os.path.join(DIR, arm, name)
      t = tables.read(output_dir, run)
      p = tables.read(output_dir, run, "patterns")
      if t is None or p is None or not len(t):
        continue
      a, b = _pair(name)
      s = tables.block_signals(t)
      rows.append({"arm": arm, "psl_a": a, "psl_b": b, "repeats": len(s),
                   "overlap": float(np.nanmean(block_overlap(p, t))),
                   "signals_b": float(s[:, 1].mean()),
                   "signals_a_again": float(s[:, 3].mean()),
                   "relearn_share": float((s[:, 3] > 0).mean()),
                   "replay_signals": float(s[:, 3:].sum(axis=1).mean())})
  return pd.DataFrame(rows, columns=["arm", "psl_a", "psl_b", "repeats", "overlap",
                                     "signals_b", "signals_a_again", "relearn_share",
                                     "replay_signals"])


def rank_correlation(table, arm, x="overlap", y="signals_a_again"):
  """Spearman's ρ of `y` on `x` over the pairs a ≠ b of one arm (nan if < 3 pairs)."""
  t = table[(table["arm"] == arm) & (table["psl_a"] != table["psl_b"])].dropna(
      subset=[x, y])
  if len(t) < 3:
    return float("nan")
  return float(t[x].rank().corr(t[y].rank()))


def figure(table, path):
  """a′'s re-learning signals against the overlap of the two bar-only APs, one point
  per pair a ≠ b, one colour per arm (Spearman's ρ in the legend)."""
  from stepover_suite.analysis import figures  # pylint: disable=g-import-not-at-top
  plt = figures._plt()  # pylint: disable=protected-access
  fig, ax = plt.subplots(figsize=(5.5, 3.8))
  for arm, marker in zip(sorted(table["arm"].unique()), "os^"):
    t = table[(table["arm"] == arm) & (table["psl_a"] != table["psl_b"])]
    rho = rank_correlation(table, arm)
    ax.plot(t["overlap"], t["signals_a_again"], marker, alpha=0.7, ls="none",
            label=f"{arm} (ρ = {rho:.2f}, {len(t)} pairs)")
  ax.set_xlabel("overlap of the bar-only APs of a and b (Jaccard)")
  ax.set_ylabel("learning signals in a′ (mean)")
  ax.set_title("Interference grid: re-learning a after b", fontsize=9)
  ax.legend(fontsize=7)
  return figures._save(fig, path)  # pylint: disable=protected-access
