"""Per-repeat figures of result tables, and where a reproduce directory keeps them.

A reproduce directory (`stepover_suite.studies.reproduce`) holds one run directory
(`stepover_suite.runner.run`: run.json, trials.parquet, …) per experiment:

  <task>/                   the learning controller, every repeat
  baseline/<task>/          the `cpg` controller (no learning) on the same schedule
  ablation_<name>/<task>/   the learning controller with one mechanism changed

Per-repeat figures are summarised by their mean and a bootstrap 95% interval over
repeats (`bootstrap_ci`, seeded: the same tables give the same numbers), or by their
range when there are fewer than 5 repeats.
"""

import json
import os

import numpy as np
import pandas as pd

from stepover_suite.common import metrics

TASKS = ("single_ap", "paired_equivalent", "paired_disjoint", "paired_interfering",
         "psl_sweep", "random_psl_n6", "random_psl_n8", "random_psl_n10",
         "random_psl_n15", "random_psl_n20", "random_psl_n10000", "gait_change",
         "size_change", "size_change_rising", "size_change_falling", "size_interleaved",
         "gait_change_duty08")
BASELINE_DIR = "baseline"
ABLATION_PREFIX = "ablation_"
BLOCK = 50  # trials: the first and last of each block of Figs. 11-12

# -- Reading --------------------------------------------------------------------------


def read(output_dir, task, kind="trials"):
  """A table (`kind`.parquet) of `output_dir`/`task`, or None if it is not there."""
  path = os.path.join(output_dir, task, f"{kind}.parquet")
  return pd.read_parquet(path) if os.path.exists(path) else None


def is_run_dir(path):
  """A `stepover_suite.runner.run` directory: its run.json and trials table at the top."""
  return (os.path.exists(os.path.join(path, "run.json")) and
          os.path.exists(os.path.join(path, "trials.parquet")))


def run_dirs(output_dir):
  """The tasks with a trials table under `output_dir` (a reproduce directory)."""
  return [
      t for t in TASKS if os.path.exists(os.path.join(output_dir, t, "trials.parquet"))
  ]


def ablation_names(output_dir):
  """The ablations under `output_dir` (directories `ablation_<name>`), sorted."""
  if not os.path.isdir(output_dir):
    return []
  return sorted(
      d[len(ABLATION_PREFIX):]
      for d in os.listdir(output_dir)
      if d.startswith(ABLATION_PREFIX) and os.path.isdir(os.path.join(output_dir, d)))


def run_info(output_dir, task):
  """A run directory's run.json (flags, versions, git_revision, …); {} if absent."""
  path = os.path.join(output_dir, task, "run.json")
  if not os.path.exists(path):
    return {}
  with open(path) as f:
    return json.load(f)


def run_flags(output_dir, task):
  return run_info(output_dir, task).get("flags", {})


def markdown_table(header, rows):
  """A Markdown table's lines: the header, its rule, one line per row."""
  lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
  return lines + ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]


def percent(share):
  """A share in [0, 1] as a whole percentage, '–' if it is not finite (no cases)."""
  return "–" if not np.isfinite(share) else f"{100 * share:.0f}%"


# -- Statistics -----------------------------------------------------------------------


MIN_BOOTSTRAP = 5   # repeats: fewer get their range (lowest–highest), not an interval


def bootstrap_ci(values, level=0.95, resamples=2000, seed=0):
  """(mean, low, high): the mean of the finite `values` and its bootstrap interval
  (percentiles of `resamples` resampled means); with fewer than `MIN_BOOTSTRAP`
  values their range (lowest, highest) instead (`interval_kind`); (nan, nan, nan) if
  there are none."""
  v = np.asarray(list(values), dtype=float)
  v = v[np.isfinite(v)]
  if not v.size:
    return float("nan"), float("nan"), float("nan")
  if v.size < MIN_BOOTSTRAP:
    return float(v.mean()), float(v.min()), float(v.max())
  rng = np.random.default_rng(seed)
  means = v[rng.integers(0, v.size, size=(resamples, v.size))].mean(axis=1)
  tail = 100 * (1 - level) / 2
  return float(v.mean()), float(np.percentile(means, tail)), float(
      np.percentile(means, 100 - tail))


def interval_kind(values):
  """What `bootstrap_ci` gives for `values`: 'bootstrap 95%' or 'range'."""
  n = int(np.isfinite(np.asarray(list(values), dtype=float)).sum())
  return "bootstrap 95%" if n >= MIN_BOOTSTRAP else "range"


def ci(values, fmt=".2f"):
  """'mean [low, high]' of `bootstrap_ci` (a bootstrap 95% interval), or 'mean
  (range low–high)' with fewer than `MIN_BOOTSTRAP` values; 'n/a' without finite
  values."""
  values = list(values)
  m, lo, hi = bootstrap_ci(values)
  if not np.isfinite(m):
    return "n/a"
  if lo == hi:
    return f"{m:{fmt}}"
  if interval_kind(values) == "range":
    return f"{m:{fmt}} (range {lo:{fmt}}–{hi:{fmt}})"
  return f"{m:{fmt}} [{lo:{fmt}}, {hi:{fmt}}]"


def obstacle_trials(trials):
  return trials[trials["obstacle_height_m"] > 0].sort_values(["repeat", "trial"])


def _per_repeat_outcomes(trials, metric):
  return [metric(t["outcome"].to_numpy())
          for _, t in obstacle_trials(trials).groupby("repeat")]


def failed_before_clean(trials):
  """Per repeat: obstacle trials before the first clean one (nan if none is clean)."""
  return _per_repeat_outcomes(trials, metrics.failed_before_clean)


def clean_after_first(trials):
  """Per repeat: the share of obstacle trials after the first clean one that are clean."""
  return _per_repeat_outcomes(trials, metrics.clean_after_first)


def clean_share(trials):
  """Per repeat: the share of obstacle trials that are clean."""
  return _per_repeat_outcomes(trials, metrics.clean_share)


def moving_signal_count(trials, window=metrics.WINDOW):
  """Per repeat: the number of learning signals in the last `window` trials, a table
  of repeat, trial, count."""
  out = []
  for repeat, t in trials.sort_values("trial").groupby("repeat"):
    out.append(pd.DataFrame({"repeat": repeat, "trial": t["trial"].to_numpy(),
                             "count": metrics.moving_signal_count(t["delta"], window)}))
  return pd.concat(out, ignore_index=True)


def signal_positions(traces, trials=None):
  """Where a per-stride trace (one repeat, rows in order) has its learning signals, as
  row positions: a trial's first stride row with δ ≠ 0; for a trial whose trials row
  has δ ≠ 0 but whose signal came after its last complete stride (no stride row has
  it), half a stride after its last row, where the weight steps."""
  t = traces.reset_index(drop=True)
  signalled = set() if trials is None else set(trials.loc[trials["delta"] != 0, "trial"])
  out = []
  for trial, rows in t.groupby("trial", sort=False):
    hit = rows.index[rows["delta"].to_numpy() != 0]
    if len(hit):
      out.append(float(hit[0]))
    elif trial in signalled:
      out.append(float(rows.index[-1]) + 0.5)
  return out


def delta_sequences(trials):
  """Per repeat: the tuple of δ over its obstacle trials."""
  return [
      tuple(t["delta"].astype(int)) for _, t in obstacle_trials(trials).groupby("repeat")
  ]


def block_edges(trials):
  """(start, stop) trial numbers of a paired schedule's blocks a, b, walk, a', b'."""
  t = trials[trials["repeat"] == trials["repeat"].min()].sort_values("trial")
  n = (len(t) - 1 - 5) // 4
  edges = 1 + np.cumsum([0, n, n, 5, n, n])
  return list(zip(edges[:-1], edges[1:]))


def block_signals(trials):
  """(repeats, 5) learning signals per block (a, b, walk, a′, b′) of a paired
  schedule."""
  rows = []
  for _, t in trials.groupby("repeat"):
    d = t.set_index("trial")["delta"]
    rows.append([int((d.loc[a:b - 1] != 0).sum()) for a, b in block_edges(trials)])
  return np.array(rows)


def block_clean(trials):
  """(repeats, 4) clean shares of the obstacle blocks a, b, a′, b′ of a paired
  schedule."""
  rows = []
  for _, t in trials.groupby("repeat"):
    o = t.set_index("trial")["outcome"]
    rows.append([
        np.mean(o.loc[a:b - 1] == "clean")
        for k, (a, b) in enumerate(block_edges(trials))
        if k != 2
    ])
  return np.array(rows)


def change_blocks(trials, key):
  """[(value, obstacle trials of that block)] in schedule order, per the first repeat's
  order of `key` (gait or obstacle height), all repeats together."""
  obstacle = obstacle_trials(trials)
  first = obstacle[obstacle["repeat"] == obstacle["repeat"].min()]
  change = (first[key] != first[key].shift()).cumsum().to_numpy()
  starts = first["trial"].to_numpy()[np.r_[0, np.flatnonzero(np.diff(change)) + 1]]
  stops = list(starts[1:]) + [first["trial"].max() + 1]
  return [(first.loc[first["trial"] == a, key].iloc[0],
           obstacle[(obstacle["trial"] >= a) & (obstacle["trial"] < b)])
          for a, b in zip(starts, stops)]


def _per_repeat(block, fn):
  return [fn(t) for _, t in block.groupby("repeat")]


def block_rates(block):
  """Per repeat, for one block: signal share of its first and last `BLOCK` trials,
  clean share of its last `BLOCK`, and mean detections per trial of its first `BLOCK`."""
  first = lambda t: t.sort_values("trial").head(BLOCK)
  last = lambda t: t.sort_values("trial").tail(BLOCK)
  return {
      "signals_first": _per_repeat(block, lambda t: np.mean(first(t)["delta"] != 0)),
      "signals_last": _per_repeat(block, lambda t: np.mean(last(t)["delta"] != 0)),
      "clean_last": _per_repeat(block, lambda t: np.mean(last(t)["outcome"] == "clean")),
      "detections_first": _per_repeat(block, lambda t: first(t)["n_detections"].mean()),
      "detections_all": _per_repeat(block, lambda t: t["n_detections"].mean())
  }


def first_peak(trials, within=150):
  """Per repeat: the largest moving count of signals in the first `within` trials."""
  counts = moving_signal_count(trials)
  early = counts[counts["trial"] <= within]
  return list(early.groupby("repeat")["count"].max())


def final_count(trials):
  counts = moving_signal_count(trials)
  return list(counts.groupby("repeat")["count"].last())
