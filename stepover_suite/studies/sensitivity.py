r"""One-at-a-time sensitivity sweeps: `python -m stepover_suite.sensitivity`.

  python -m stepover_suite.sensitivity --output_dir=runs/sensitivity \
      [--params=th,alpha_stm,...] [--values=7] [--seeds=40,41] [--metrics=...] \
      [--workers=2] [--resume]

Each parameter of `--params` is swept over `--values` values of its range in `RANGES`
(around its default; log-spaced where marked), every other parameter at its default,
each value on every seed of `--seeds`; a choice parameter (the column rule) takes each
of its values. Every (parameter, value, seed) is one job on the batch executors; its
metrics (`tuning.METRICS`) are a row of `sweeps.parquet`, written as the jobs finish,
so `--resume` runs only the missing rows. `sensitivity.png` has one panel per
parameter and metric: the mean over seeds with its spread, the default marked.
"""

import math
import os
import sys
import time



from absl import app
from absl import flags
import numpy as np
import pandas as pd

from stepover_suite.common import files
from stepover_suite.runner import executors
from stepover_suite.studies import tuning

# name: (low, high, log) around the default; a tuple of values for a choice.
RANGES = {
    "th": (0.0025, 0.04, True),
    "sigma_f_ratio": (0.2, 3.2, True),
    "alpha_stm": (1e3, 1e5, True),
    "gain_a": (200.0, 6000.0, True),
    "lms_step": (0.05, 1.2, True),
    "column_rule": ("cap", "normalize"),
    "reflex_knee_factor": (0.8, 2.0, False),
    "d_trig": (0.07, 0.12, False),
    "hip_rad": (math.radians(0.02), math.radians(0.5), True),
    "actuator_rad": (math.radians(0.02), math.radians(0.5), True),
    "ir_m": (0.00025, 0.004, True),
}
DEFAULT_METRICS = ("single_ap_failed", "single_ap_unclean_after",
                   "paired_replay_signals", "false_per_100")


def sweep_values(name, n):
  """The values of parameter `name` a sweep of `n` values takes (its default among
  them, replacing the nearest grid value)."""
  spec = RANGES[name]
  p = tuning.parameter(name)
  if isinstance(spec[0], str):
    return list(spec)
  low, high, log = spec
  grid = (np.geomspace(low, high, n) if log else np.linspace(low, high, n)).tolist()
  default = float(p.default)
  if low <= default <= high:
    dist = [abs(math.log(g / default)) if log else abs(g - default) for g in grid]
    grid[int(np.argmin(dist))] = default
  return grid


def _job(args):
  name, value, seed, metrics, scale = args
  losses, wall = tuning.evaluate({name: value}, metrics, seed, scale)
  return {"param": name, "value": str(value), "x": _x(value), "seed": seed,
          **losses, "wall_time_s": wall}


def _x(value):
  return float(value) if not isinstance(value, str) else float("nan")


def run_sweeps(output_dir, params, n_values, seeds, metrics, workers=1,
               executor="process", scheduler=None, quick=False):
  """Runs (or completes) the sweeps; returns the table."""
  for name in params:
    if name not in RANGES:
      raise ValueError(f"No sweep range for {name!r}; ranges: {', '.join(RANGES)} "
                       "(sensitivity.RANGES).")
  for m in metrics:
    if m not in tuning.METRICS:
      raise ValueError(f"Unknown metric {m!r}; metrics: {', '.join(tuning.METRICS)}.")
  if n_values < 2:
    raise ValueError("--values must be at least 2.")
  scale = tuning.QUICK if quick else tuning.FULL
  os.makedirs(output_dir, exist_ok=True)
  path = os.path.join(output_dir, "sweeps.parquet")
  table = pd.read_parquet(path) if os.path.exists(path) else pd.DataFrame()
  done = set() if table.empty else set(zip(table["param"], table["value"], table["seed"]))
  jobs = [(name, v, s, tuple(metrics), scale) for name in params
          for v in sweep_values(name, n_values) for s in seeds
          if (name, str(v), s) not in done]
  pool, client = executors.make(executor, workers, scheduler)
  rows = [] if table.empty else table.to_dict("records")
  start = time.time()
  try:
    futures = [pool.submit(_job, j) for j in jobs]
    for k, future in enumerate(futures):
      rows.append(future.result())
      with files.atomic_path(path) as tmp:
        pd.DataFrame(rows).to_parquet(tmp, index=False)
      left = (time.time() - start) / (k + 1) * (len(jobs) - k - 1)
      print(f"[stepover sensitivity] {k + 1}/{len(jobs)} jobs, ~{left / 60:.1f} min left",
            file=sys.stderr, flush=True)
  finally:
    pool.shutdown(wait=True)
    if client is not None:
      client.close()
  return pd.DataFrame(rows)


def figure(table, path, metrics):
  """One panel per parameter (rows) and metric (columns): mean ± sd over seeds."""
  from stepover_suite.analysis import figures  # pylint: disable=g-import-not-at-top
  plt = figures._plt()  # pylint: disable=protected-access
  params = list(dict.fromkeys(table["param"]))
  fig, axes = plt.subplots(len(params), len(metrics), squeeze=False,
                           figsize=(3.2 * len(metrics), 2.1 * len(params)))
  for i, name in enumerate(params):
    t = table[table["param"] == name]
    p = tuning.parameter(name)
    choice = isinstance(RANGES[name][0], str)
    order = list(dict.fromkeys(t["value"]))
    for j, m in enumerate(metrics):
      ax = axes[i][j]
      g = t.groupby("value", sort=False)[m]
      mean, sd = g.mean().reindex(order), g.std(ddof=0).reindex(order)
      if choice:
        xs = np.arange(len(order))
        ax.bar(xs, mean.to_numpy(), yerr=sd.to_numpy(), color="0.7", capsize=3)
        ax.set_xticks(xs, order, fontsize=7)
        default_x = order.index(getattr(p.default, "value", str(p.default)))
        ax.get_children()[default_x].set_color("tab:blue")
      else:
        xs = np.array([float(v) for v in order])
        ax.errorbar(xs, mean.to_numpy(), yerr=sd.to_numpy(), marker="o", ms=3, lw=1)
        ax.axvline(float(p.default), color="tab:red", lw=0.8, ls="--")
        if RANGES[name][2]:
          ax.set_xscale("log")
          ax.xaxis.set_minor_formatter(plt.NullFormatter())
      if i == 0:
        ax.set_title(m, fontsize=8)
      if j == 0:
        ax.set_ylabel(name, fontsize=8)
      ax.tick_params(labelsize=6)
  return figures._save(fig, path)  # pylint: disable=protected-access


def summary(table, metrics):
  """Per parameter and metric: the mean at the default, the range of the means over
  the sweep, the seed spread (mean sd), and a verdict: `steep` when the means span
  more than twice the seed spread and more than 10% of the metric's largest value in
  any sweep, else `flat`. Returns a DataFrame."""
  rows = []
  for name in dict.fromkeys(table["param"]):
    t = table[table["param"] == name]
    p = tuning.parameter(name)
    default = str(getattr(p.default, "value", p.default))
    for m in metrics:
      g = t.groupby("value", sort=False)[m]
      means, sds = g.mean(), g.std(ddof=0).fillna(0.0)
      at_default = means.get(default, np.nan)
      if np.isnan(at_default):   # the default as the grid has it (a float's repr)
        close = [v for v in means.index if _same(v, p.default)]
        at_default = means[close[0]] if close else np.nan
      span = float(means.max() - means.min())
      scale = max(float(table[m].abs().max()), 1e-12)   # over every sweep
      steep = span > 2 * float(sds.mean()) and span > 0.1 * scale
      rows.append({"param": name, "metric": m, "at_default": float(at_default),
                   "min": float(means.min()), "max": float(means.max()),
                   "best_value": means.idxmin(), "seed_sd": float(sds.mean()),
                   "verdict": "steep" if steep else "flat"})
  return pd.DataFrame(rows)


def _same(text, default):
  try:
    return math.isclose(float(text), float(default), rel_tol=1e-9)
  except (TypeError, ValueError):
    return False


FLAGS = flags.FLAGS
def define_flags():
  """Defines the command line's flags (only when it runs: importing the module defines
  none, so that modules with flags of the same names can be imported together)."""
  flags.DEFINE_list("params", list(RANGES), "Parameters to sweep.")
  flags.DEFINE_integer("values", 7, "Values per numeric parameter.", lower_bound=2)
  flags.DEFINE_list("seeds", ["40", "41"], "Seeds of every value.")
  flags.DEFINE_list("metrics", list(DEFAULT_METRICS), "Metrics (tuning.METRICS).")
  flags.DEFINE_integer("workers", os.cpu_count() or 1, "Parallel jobs.", lower_bound=1)
  flags.DEFINE_enum("executor", "process", ["process", "dask"], "Where jobs run.")
  flags.DEFINE_string("scheduler", None, "dask scheduler address (with --executor=dask).")
  flags.DEFINE_string("output_dir", None, "Directory of the sweeps.")
  flags.DEFINE_bool("quick", False, "Smoke-test scale (tuning.QUICK); not for results.")



def main(argv):
  if len(argv) > 1:
    raise app.UsageError(f"Unexpected arguments: {argv[1:]}")
  if not FLAGS.output_dir:
    raise app.UsageError("--output_dir is required.")
  try:
    table = run_sweeps(FLAGS.output_dir, FLAGS.params, FLAGS.values,
                       [int(s) for s in FLAGS.seeds], FLAGS.metrics, FLAGS.workers,
                       FLAGS.executor, FLAGS.scheduler, FLAGS.quick)
  except ValueError as e:
    raise app.UsageError(str(e)) from None
  with pd.option_context("display.width", 200, "display.max_rows", 200):
    print(summary(table, FLAGS.metrics).to_string(index=False))
  try:
    path = figure(table, os.path.join(FLAGS.output_dir, "sensitivity.png"),
                  FLAGS.metrics)
    print(f"{len(table)} rows in {FLAGS.output_dir}/sweeps.parquet; figure {path}")
  except ImportError:
    print(f"{len(table)} rows; no figure (pip install \".[figures]\")")

