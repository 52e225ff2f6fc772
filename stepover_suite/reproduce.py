r"""Every experiment of the paper, then its figures and REPORT.md.

  python -m stepover_suite.reproduce --output_dir=DIR [--workers=2] [--scale=1.0] \
      [--base_distance=2.0]

Runs each task of the paper with `stepover_suite.run` (one sub-directory per task;
`--resume`-able: an interrupted reproduce continues where it stopped), then writes the
figures (`DIR/figures/*.png`) and `DIR/REPORT.md`, which puts each result the paper
reports beside ours, with the spread over repeats. `--scale` < 1 runs that fraction of
the paper's 500 trials in the long experiments (Figs. 11-12; the report says so); the
short ones (Figs. 5-10) always run in full.
"""

from stepover_suite import rendering

rendering.quiet_default()   # before dm_control is imported: no display, no GL warnings

# pylint: disable=g-import-not-at-top,wrong-import-position
import json
import os
import sys
import time

import numpy as np
import pandas as pd
from absl import app
from absl import flags

from stepover_suite import figures
from stepover_suite import batch as run_lib

_OUT = flags.DEFINE_string("output_dir", None, "Where everything goes.")
_WORKERS = flags.DEFINE_integer("workers", os.cpu_count() or 1, "Parallel repeats.",
                                lower_bound=1)
_REPEATS = flags.DEFINE_integer("repeats", 5, "Repeats of every experiment.",
                                lower_bound=1)
_SCALE = flags.DEFINE_float("scale", 1.0, "Fraction of the paper's 500 trials in the "
                            "long experiments (Figs. 11-12).",
                            lower_bound=0.001, upper_bound=1.0)
_SEED = flags.DEFINE_integer("seed", 0, "Root seed.", lower_bound=0)
_BASE = flags.DEFINE_float("base_distance", None, "Start distance at psl = 0, m "
                           "(default: the tasks' 2 m, as the paper).", lower_bound=0.3)

# Task: the paper's trial count (the task's num_trials option).
EXPERIMENTS = {
    "single_ap": 10, "paired_equivalent": 10, "paired_disjoint": 10,
    "paired_interfering": 10, "psl_sweep": 10,
    "random_psl_n6": 500, "random_psl_n8": 500, "random_psl_n10": 500,
    "random_psl_n15": 500, "random_psl_n20": 500, "random_psl_n10000": 500,
    "gait_change": 500, "size_change": 500,
}
TRACED = ("single_ap", "paired_equivalent", "paired_disjoint", "paired_interfering")


def run_all(output_dir, repeats, scale, workers, seed, base_distance=None):
  """Every experiment's repeats on one pool of `workers`, the long ones first (so that
  the short ones fill the workers the last long repeats leave free)."""
  batches = []
  for task, n in sorted(EXPERIMENTS.items(), key=lambda item: -item[1]):
    trials = max(1, int(round(n * scale))) if n >= 100 else n
    spec = run_lib.BatchSpec(task, "learning", repeats, trials, seed,
                             trace_cell="auto" if task in TRACED else None,
                             base_distance=base_distance)
    batches.append((spec, os.path.join(output_dir, task)))
  start = time.time()
  tables = run_lib.run_batches(batches, resume=True, workers=workers)
  print(f"[reproduce] {sum(len(t) for t in tables)} trials of {len(tables)} experiments "
        f"in {(time.time() - start) / 60:.1f} min", file=sys.stderr, flush=True)
  return {spec.task: table for (spec, _), table in zip(batches, tables)}


def _read(output_dir, task, kind):
  path = os.path.join(output_dir, task, f"{kind}.parquet")
  return pd.read_parquet(path) if os.path.exists(path) else None


def is_run_dir(path):
  """A `stepover_suite.run` directory: its run.json and trials table at the top."""
  return (os.path.exists(os.path.join(path, "run.json"))
          and os.path.exists(os.path.join(path, "trials.parquet")))


def run_dirs(output_dir):
  """The tasks with a trials table under `output_dir` (a reproduce directory)."""
  return [t for t in EXPERIMENTS
          if os.path.exists(os.path.join(output_dir, t, "trials.parquet"))]


def make_figures(output_dir):
  """Draws what the directory's tables support; returns the PNG paths.

  `output_dir` is a reproduce directory (one run directory per task) or a single
  run's directory. Raises FileNotFoundError or ValueError naming what it needs.
  """
  if not os.path.isdir(output_dir):
    raise FileNotFoundError(f"{output_dir!r} is not a directory.")
  if is_run_dir(output_dir):
    return _run_figures(output_dir)
  if not run_dirs(output_dir):
    raise ValueError(
        f"{output_dir!r} holds no results: expected a run directory (run.json and "
        "trials.parquet, from python -m stepover_suite.run) or a reproduce directory "
        f"(such run directories named after tasks: {', '.join(EXPERIMENTS)}).")
  out = os.path.join(output_dir, "figures")
  made = []
  traces = _read(output_dir, "single_ap", "traces")
  if traces is not None and len(traces):
    made.append(figures.fig6_cell_trace(traces[traces["repeat"] == 0],
                                        os.path.join(out, "fig6_cell_trace.png")))
  patterns = _read(output_dir, "single_ap", "patterns")
  if patterns is not None and len(patterns):
    made.append(figures.fig7_activation_patterns(
        patterns, os.path.join(out, "fig7_activation_patterns.png")))
  pairs = ("paired_equivalent", "paired_disjoint", "paired_interfering")
  paired = {t: _read(output_dir, t, "trials") for t in pairs}
  if all(v is not None for v in paired.values()):
    made.append(figures.fig8_paired_signals(paired, os.path.join(
        out, "fig8_paired_signals.png")))
    pats = {t: _read(output_dir, t, "patterns") for t in pairs}
    if all(v is not None and len(v) for v in pats.values()):
      made.append(figures.fig9_paired_patterns(pats, os.path.join(
          out, "fig9_paired_patterns.png")))
  sweep = _read(output_dir, "psl_sweep", "trials")
  if sweep is not None:
    made.append(figures.fig10_signals_per_psl(sweep, os.path.join(
        out, "fig10_signals_per_psl.png")))
  by_n = {n: _read(output_dir, f"random_psl_n{n}", "trials")
          for n in (6, 8, 10, 15, 20, 10000)}
  by_n = {n: t for n, t in by_n.items() if t is not None}
  if by_n:
    made.append(figures.fig11_random_psl(by_n, os.path.join(out, "fig11_random_psl.png")))
  gait, size = _read(output_dir, "gait_change", "trials"), _read(output_dir,
                                                                  "size_change", "trials")
  if gait is not None and size is not None:
    made.append(figures.fig12_changes(gait, size, os.path.join(out, "fig12_changes.png")))
  return made


def _run_figures(run_dir):
  """The figures of one run: its learning curve, and its traced cell and activation
  patterns if it wrote them."""
  out = os.path.join(run_dir, "figures")
  trials = pd.read_parquet(os.path.join(run_dir, "trials.parquet"))
  made = [figures.trial_curve(trials, os.path.join(out, "trials.png"))]
  traces = _read(run_dir, "", "traces")
  if traces is not None and len(traces):
    made.append(figures.fig6_cell_trace(traces[traces["repeat"] == traces["repeat"].min()],
                                        os.path.join(out, "cell_trace.png")))
  patterns = _read(run_dir, "", "patterns")
  if patterns is not None and len(patterns):
    made.append(figures.fig7_activation_patterns(
        patterns, os.path.join(out, "activation_patterns.png")))
  return made


def _ms(values, fmt=".2f"):
  values = np.asarray(list(values), dtype=float)
  values = values[np.isfinite(values)]
  if not values.size:
    return "n/a"
  return f"{values.mean():{fmt}} ± {values.std():{fmt}}"


def _failed_before_clean(trials):
  out = []
  for _, t in trials[trials["obstacle_height_m"] > 0].groupby("repeat"):
    clean = np.flatnonzero(t.sort_values("trial")["outcome"].to_numpy() == "clean")
    out.append(clean[0] if clean.size else np.nan)
  return out


def _block_signals(trials):
  """Signals per block (a, b, walk, a, b) of a paired schedule, per repeat."""
  rows = []
  for _, t in trials.groupby("repeat"):
    d = (t.sort_values("trial")["delta"].to_numpy()[1:] != 0)
    n = (len(d) - 5) // 4
    edges = np.cumsum([0, n, n, 5, n, n])
    rows.append([int(d[a:b].sum()) for a, b in zip(edges[:-1], edges[1:])])
  return np.array(rows)


def _recorded_base_distance(output_dir):
  """The base_distance flag the runs under `output_dir` were made with (None: 2 m)."""
  for task in EXPERIMENTS:
    path = os.path.join(output_dir, task, "run.json")
    if os.path.exists(path):
      with open(path) as f:
        return json.load(f)["flags"].get("base_distance")
  return None


def _header(output_dir):
  """The report's first lines, from the tables: repeats and trials of each task."""
  counts, repeats = [], set()
  for task in run_dirs(output_dir):
    t = _read(output_dir, task, "trials")
    per_repeat = t.groupby("repeat").size()
    repeats.add(int(per_repeat.size))
    obstacle = int((t["obstacle_height_m"] > 0).sum() / max(per_repeat.size, 1))
    counts.append(f"{task} {obstacle}")
  base_distance = _recorded_base_distance(output_dir)
  n = "/".join(str(r) for r in sorted(repeats)) or "0"
  return [f"Repeats per task: {n}. Obstacle trials per repeat: " + ", ".join(counts)
          + " (the paper: 500 in Figs. 11-12). Start distance "
          + (f"{base_distance:g} m (the paper: 2 m)" if base_distance else "2 m, as the paper")
          + " + psl · stride. Values are mean ± sd over repeats. Read from the tables "
          "under this directory by `python analysis/make_figures.py`."]


def write_report(output_dir):
  """Writes REPORT.md of a reproduce directory from its tables; returns its path."""
  if not run_dirs(output_dir):
    raise ValueError(f"{output_dir!r} has no run directories to report on "
                     "(REPORT.md is for a reproduce directory).")
  lines = ["# stepover_suite: the paper's results beside ours", ""] + _header(output_dir) + [
      "", "| paper | result reported | ours |", "|---|---|---|"]
  single = _read(output_dir, "single_ap", "trials")
  if single is not None:
    lines.append("| Fig. 5 | learns after 2–3 failed trials | failed trials before the "
                 f"first clean one: {_ms(_failed_before_clean(single))} |")
    obstacle = single[single["obstacle_height_m"] > 0]
    lines.append("| Figs. 6–7 | three δ = −1 signals at psl 0.57 | signals per repeat: "
                 f"−1: {_ms(obstacle.groupby('repeat')['delta'].apply(lambda d: (d == -1).sum()))}, "
                 f"+1: {_ms(obstacle.groupby('repeat')['delta'].apply(lambda d: (d == 1).sum()))} |")
  traces = _read(output_dir, "single_ap", "traces")
  if traces is not None and len(traces):
    last = traces.groupby("repeat").tail(1)
    lines.append("| Fig. 6 | w9,11 ≈ −0.1 after three signals; bl of order −1e-3 | "
                 f"traced cell's final w: {_ms(last['w'])}; min bl: "
                 f"{_ms(traces.groupby('repeat')['bl'].min(), '.1e')} |")
  for task, claim in (("paired_equivalent", "learning only in the first trials of a"),
                      ("paired_disjoint", "3 signals each, none in the replay"),
                      ("paired_interfering", "re-learning of a after b")):
    t = _read(output_dir, task, "trials")
    if t is not None:
      b = _block_signals(t)
      cells = ", ".join(f"{name} {_ms(b[:, k])}" for k, name in
                        enumerate(("a", "b", "walk", "a'", "b'")))
      lines.append(f"| Fig. 8 ({task}) | {claim} | signals per block: {cells} |")
  sweep = _read(output_dir, "psl_sweep", "trials")
  if sweep is not None:
    s = sweep[sweep["obstacle_height_m"] > 0]
    per = []
    for psl, g in s.groupby("psl"):
      m = g.groupby("repeat")["delta"].apply(lambda d: (d == -1).sum()).mean()
      p = g.groupby("repeat")["delta"].apply(lambda d: (d == 1).sum()).mean()
      per.append(f"{psl:g}: −{m:.1f}/+{p:.1f}")
    lines.append("| Fig. 10 | psl 0.1: 4 (+); 0.8, 0.9: one each, opposite; 0.85: none | "
                 + "; ".join(per) + " |")
  for n in (6, 8, 10, 15, 20, 10000):
    t = _read(output_dir, f"random_psl_n{n}", "trials")
    if t is not None:
      c = figures.moving_signal_count(t)
      peak = c.groupby("repeat")["count"].max()
      final = c.groupby("repeat")["count"].last()
      lines.append(f"| Fig. 11 (N = {n}) | rise to a maximum, then a reduced oscillation "
                   f"| peak {_ms(peak)}, final {_ms(final)} signals per "
                   f"{figures.WINDOW} trials |")
  for task, key, claim in (
      ("gait_change", "gait", "fast gait harder, slow easier; recovers after each change"),
      ("size_change", "obstacle_height_m",
       "0.5 cm easier, 1 cm harder; recovers after each change")):
    t = _read(output_dir, task, "trials")
    if t is not None:
      per = t[t["obstacle_height_m"] > 0].groupby(key).apply(
          lambda g: (g["delta"] != 0).mean() * 100, include_groups=False)
      cells = ", ".join(f"{k}: {v:.0f}%" for k, v in per.items())
      lines.append(f"| Fig. 12 ({task}) | {claim} | trials with a signal: {cells} |")
  path = os.path.join(output_dir, "REPORT.md")
  with open(path, "w") as f:
    f.write("\n".join(lines) + "\n")
  return path


def main(argv):
  del argv
  if _OUT.value is None:
    raise app.UsageError("--output_dir is required.")
  start = time.time()
  run_all(_OUT.value, _REPEATS.value, _SCALE.value, _WORKERS.value, _SEED.value,
          _BASE.value)
  made = make_figures(_OUT.value)
  report = write_report(_OUT.value)
  print(f"{len(made)} figures and {report} in {(time.time() - start) / 60:.1f} min")


if __name__ == "__main__":
  app.run(main)
