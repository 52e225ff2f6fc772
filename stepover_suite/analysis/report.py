"""REPORT.md and the figures of a reproduce directory, read from its tables only.

The directory's layout and the per-repeat statistics are `stepover_suite.analysis.tables`'.
REPORT.md puts each result the paper reports beside ours and beside no learning, then
each block of Fig. 12, the ablations, and the targets the reproduction is held to.
"""

import os

import numpy as np
import pandas as pd

from stepover_suite.common import timing
from stepover_suite.common import calibration
from stepover_suite.common import metrics
from stepover_suite.analysis import extended
from stepover_suite.analysis import figures
from stepover_suite.analysis import interference
from stepover_suite.analysis import tables
from stepover_suite.analysis import targets as targets_lib


# -- Figures --------------------------------------------------------------------------


def make_figures(output_dir):
  """Draws what the directory's tables support; returns the PNG paths.

  `output_dir` is a reproduce directory (one run directory per task) or a single
  run's directory. Raises FileNotFoundError or ValueError naming what it needs.
  """
  if not os.path.isdir(output_dir):
    raise FileNotFoundError(f"{output_dir!r} is not a directory.")
  if tables.is_run_dir(output_dir):
    return _run_figures(output_dir)
  if not tables.run_dirs(output_dir):
    raise ValueError(
        f"{output_dir!r} holds no results: expected a run directory (run.json and "
        "trials.parquet, from python -m stepover_suite.run) or a reproduce directory "
        f"(such run directories named after tasks: {', '.join(tables.TASKS)}).")
  out = os.path.join(output_dir, "figures")
  made = []
  single = tables.read(output_dir, "single_ap")
  if single is not None:
    made.append(
        figures.trial_curve(
            single, os.path.join(out, "fig5_gap_at_reflex.png"),
            calibration.reflex_clean_window(timing.DEFAULT_PHYSICS_TIMESTEP) or (None, None)))
  traces = tables.read(output_dir, "single_ap", "traces")
  if traces is not None and len(traces):
    made.append(
        figures.fig6_cell_trace(traces[traces["repeat"] == 0],
                                os.path.join(out, "fig6_cell_trace.png"),
                                None if single is None else single[single["repeat"] == 0]))
  patterns = tables.read(output_dir, "single_ap", "patterns")
  if patterns is not None and len(patterns):
    made.append(
        figures.fig7_activation_patterns(
            patterns, os.path.join(out, "fig7_activation_patterns.png")))
  pairs = ("paired_equivalent", "paired_disjoint", "paired_interfering")
  paired = {t: tables.read(output_dir, t) for t in pairs}
  if all(v is not None for v in paired.values()):
    made.append(
        figures.fig8_paired_signals(paired, os.path.join(out, "fig8_paired_signals.png")))
    pats = {t: tables.read(output_dir, t, "patterns") for t in pairs}
    if all(v is not None and len(v) for v in pats.values()):
      bar_only = {t: interference.bar_only_patterns(pats[t], paired[t]) for t in pairs}
      overlaps = {t: float(np.nanmean(interference.block_overlap(pats[t], paired[t])))
                  for t in pairs}
      made.append(
          figures.fig9_paired_patterns(bar_only, os.path.join(
              out, "fig9_paired_patterns.png"), overlaps))
  sweep = tables.read(output_dir, "psl_sweep")
  if sweep is not None:
    made.append(
        figures.fig10_signals_per_psl(sweep, os.path.join(out,
                                                          "fig10_signals_per_psl.png")))
  by_n = {
      n: tables.read(output_dir, f"random_psl_n{n}") for n in (6, 8, 10, 15, 20, 10000)
  }
  by_n = {n: t for n, t in by_n.items() if t is not None}
  if by_n:
    made.append(figures.fig11_random_psl(by_n, os.path.join(out, "fig11_random_psl.png")))
  gait, size = tables.read(output_dir,
                           "gait_change"), tables.read(output_dir, "size_change")
  if gait is not None and size is not None:
    made.append(figures.fig12_changes(gait, size, os.path.join(out, "fig12_changes.png")))
  orders = {
      t: tables.read(output_dir, t)
      for t in ("size_change", "size_change_rising", "size_change_falling")
  }
  orders = {t: v for t, v in orders.items() if v is not None}
  if len(orders) > 1:
    made.append(figures.fig12b_orders(orders, os.path.join(out, "fig12b_orders.png")))
  return made + extended.make_figures(output_dir)


def _run_figures(run_dir):
  """The figures of one run: its learning curve, and its traced cell and activation
  patterns if it wrote them."""
  out = os.path.join(run_dir, "figures")
  trials = pd.read_parquet(os.path.join(run_dir, "trials.parquet"))
  made = [figures.trial_curve(trials, os.path.join(out, "trials.png"))]
  traces = tables.read(run_dir, "", "traces")
  if traces is not None and len(traces):
    made.append(
        figures.fig6_cell_trace(traces[traces["repeat"] == traces["repeat"].min()],
                                os.path.join(out, "cell_trace.png"),
                                trials[trials["repeat"] == traces["repeat"].min()]))
  patterns = tables.read(run_dir, "", "patterns")
  if patterns is not None and len(patterns):
    made.append(
        figures.fig7_activation_patterns(patterns,
                                         os.path.join(out, "activation_patterns.png")))
  return made


# -- REPORT.md ------------------------------------------------------------------------


def _header(output_dir):
  """The report's first lines, from the tables: repeats and trials of each task."""
  counts, repeats = [], set()
  for task in tables.run_dirs(output_dir):
    t = tables.read(output_dir, task)
    per_repeat = t.groupby("repeat").size()
    repeats.add(int(per_repeat.size))
    counts.append(
        f"{task} {int(len(tables.obstacle_trials(t)) / max(per_repeat.size, 1))}")
  flags = next((tables.run_flags(output_dir, t) for t in tables.run_dirs(output_dir)), {})
  base_distance = flags.get("base_distance")
  baseline = [
      t for t in tables.TASKS
      if tables.read(os.path.join(output_dir, tables.BASELINE_DIR), t) is not None
  ]
  n = "/".join(str(r) for r in sorted(repeats)) or "0"
  lines = [
      f"Repeats per task: {n}. Obstacle trials per repeat: " + ", ".join(counts) +
      " (the paper: 500 in Figs. 11-12). Start distance " +
      (f"{base_distance:g} m (the paper: 2 m)" if base_distance else "2 m (as the paper)")
      + " + psl · stride. Per-repeat figures are the mean and its bootstrap 95% "
      "interval over repeats, `m [low, high]`; with fewer than 5 repeats (the "
      "ablations) the mean and the repeats' range, `m (range low–high)`. Read from "
      "the tables under this "
      "directory by `python analysis/make_figures.py`."
  ]
  infos = [tables.run_info(output_dir, t) for t in tables.run_dirs(output_dir)]
  revisions = sorted({i.get("git_revision") or "unknown" for i in infos})
  seeds = sorted({i.get("flags", {}).get("seed") for i in infos} - {None})
  if infos:
    lines += ["", f"Root seed {', '.join(str(s) for s in seeds)}; code "
              f"{', '.join(r[:10] for r in revisions)} (run.json's git revision)."]
  if baseline:
    longest = "random_psl_n6" if "random_psl_n6" in baseline else baseline[0]
    b = tables.read(os.path.join(output_dir, tables.BASELINE_DIR), longest)
    lines.append("")
    lines.append(
        f"No learning: the `cpg` controller (the same CPG and reflex, W = 0) on "
        f"the same schedules, {b['repeat'].nunique()} repeat(s), under "
        f"`{tables.BASELINE_DIR}/`; the long experiments' first "
        f"{len(tables.obstacle_trials(b[b['repeat'] == b['repeat'].min()]))} obstacle "
        "trials (without learning, every trial is alike).")
  return lines


_CHANGES = targets_lib.CHANGES
_CLAIMS = targets_lib.PAPER_CLAIMS


def _baseline(output_dir, task, fn, fmt=".0%"):
  t = tables.read(os.path.join(output_dir, tables.BASELINE_DIR), task)
  if t is None:
    return "–"
  m, _, _ = tables.bootstrap_ci(fn(t))
  return f"{m:{fmt}}" if np.isfinite(m) else "n/a"


def _paper_rows(output_dir):
  rows = []
  base = lambda task: _baseline(output_dir, task, tables.clean_share)
  single = tables.read(output_dir, "single_ap")
  if single is not None:
    sequences = tables.delta_sequences(single)
    failed = tables.failed_before_clean(single)
    after = tables.ci(tables.clean_after_first(single), ".0%")
    rows.append((
        "Fig. 5", _CLAIMS["single_ap"],
        f"failed before the first clean trial: {tables.ci(failed)} (median "
        f"{np.nanmedian(failed):g}); clean after it: {after}; {len(set(sequences))} "
        f"δ sequences in {len(sequences)} repeats", f"clean {base('single_ap')}"))
    obstacle = tables.obstacle_trials(single)
    minus = obstacle.groupby("repeat")["delta"].apply(lambda d: (d == -1).sum())
    plus = obstacle.groupby("repeat")["delta"].apply(lambda d: (d == 1).sum())
    rows.append(
        ("Figs. 6–7", _CLAIMS["single_ap signals"],
         f"signals per repeat: −1: {tables.ci(minus)}, +1: {tables.ci(plus)}", "–"))
  traces = tables.read(output_dir, "single_ap", "traces")
  if traces is not None and len(traces):
    last = traces.groupby("repeat").tail(1)
    rows.append(("Fig. 6", _CLAIMS["single_ap trace"],
                 f"traced cell's final w: {tables.ci(last['w'])}; min bl: "
                 f"{tables.ci(traces.groupby('repeat')['bl'].min(), '.1e')}", "–"))
  for task in ("paired_equivalent", "paired_disjoint", "paired_interfering"):
    claim = _CLAIMS[task]
    t = tables.read(output_dir, task)
    if t is None:
      continue
    b = tables.block_signals(t)
    cells = ", ".join(
        f"{name} {tables.ci(b[:, k])}" for k, name in enumerate(("a", "b", "walk", "a′",
                                                                 "b′")))
    clean = tables.block_clean(t)
    replay = (
        f"; repeats with a signal in a′: {int((b[:, 3] > 0).sum())} of {len(b)}, in "
        f"the replay a′ + b′: {int((b[:, 3:].sum(axis=1) > 0).sum())} of {len(b)}")
    bt = tables.read(os.path.join(output_dir, tables.BASELINE_DIR), task)
    base_cells = "–" if bt is None else "clean per block: " + ", ".join(
        f"{name} {tables.block_clean(bt)[:, k].mean():.0%}"
        for k, name in enumerate(("a", "b", "a′", "b′")))
    rows.append(
        (f"Fig. 8 ({task})", claim, f"signals per block: {cells}{replay}; clean "
         f"per block: " + ", ".join(f"{name} {clean[:, k].mean():.0%}"
                                    for k, name in enumerate(("a", "b", "a′", "b′"))),
         base_cells))
  sweep = tables.read(output_dir, "psl_sweep")
  if sweep is not None:
    s = tables.obstacle_trials(sweep)
    per = []
    for psl, g in s.groupby("psl"):
      m = g.groupby("repeat")["delta"].apply(lambda d: (d == -1).sum()).mean()
      p = g.groupby("repeat")["delta"].apply(lambda d: (d == 1).sum()).mean()
      per.append(f"{psl:g}: −{m:.1f}/+{p:.1f}")
    bt = tables.read(os.path.join(output_dir, tables.BASELINE_DIR), "psl_sweep")
    base_cells = "–" if bt is None else "clean: " + "; ".join(
        f"{psl:g}: {np.mean(g['outcome'] == 'clean'):.0%}"
        for psl, g in tables.obstacle_trials(bt).groupby("psl"))
    rows.append(("Fig. 10", _CLAIMS["psl_sweep"],
                 "; ".join(per), base_cells))
  for n in (6, 8, 10, 15, 20, 10000):
    t = tables.read(output_dir, f"random_psl_n{n}")
    if t is None:
      continue
    last = [
        np.mean(g.tail(tables.BLOCK)["outcome"] == "clean")
        for _, g in tables.obstacle_trials(t).groupby("repeat")
    ]
    rows.append((
        f"Fig. 11 (N = {n})", _CLAIMS["random_psl"],
        f"first peak (trials ≤ 150) {tables.ci(tables.first_peak(t))}, final "
        f"{tables.ci(tables.final_count(t))} signals per {metrics.WINDOW} trials; last "
        f"{tables.BLOCK} trials clean {tables.ci(last, '.0%')}", f"clean {base(f'random_psl_n{n}')}"))
  for task, key in _CHANGES:
    claim = _CLAIMS[task]
    t = tables.read(output_dir, task)
    if t is None:
      continue
    per = t[t["obstacle_height_m"] > 0].groupby(key).apply(lambda g:
                                                           (g["delta"] != 0).mean() * 100,
                                                           include_groups=False)
    cells = ", ".join(f"{_label(k)}: {v:.0f}%" for k, v in per.items())
    rows.append((f"Fig. 12 ({task})", claim, f"trials with a signal: {cells}",
                 f"clean {base(task)}"))
  return rows


_label = targets_lib.block_label


def _block_rows(output_dir):
  rows = []
  for task, key in _CHANGES:
    t = tables.read(output_dir, task)
    if t is None:
      continue
    bt = tables.read(os.path.join(output_dir, tables.BASELINE_DIR), task)
    base_blocks = dict(
        (v, b) for v, b in tables.change_blocks(bt, key)) if bt is not None else {}
    for value, block in tables.change_blocks(t, key):
      r = tables.block_rates(block)
      base = base_blocks.get(value)
      rows.append(
          (task, _label(value), tables.ci(r["signals_first"],
                                          ".0%"), tables.ci(r["signals_last"], ".0%"),
           tables.ci(r["clean_last"], ".0%"), tables.ci(r["detections_all"], ".1f"),
           "–" if base is None else f"{np.mean(base['outcome'] == 'clean'):.0%}"))
  return rows


_ABLATION_TASKS = ("single_ap", "paired_interfering", "random_psl_n6")


def _ablation_row(label, output_dir, window, repeats=None):
  single, inter, rnd = (tables.read(output_dir, t) for t in _ABLATION_TASKS)
  if repeats is not None:  # the main run's repeats that the ablations also ran
    single, inter, rnd = (
        None if t is None else t[t["repeat"].isin(repeats)] for t in (single, inter, rnd))
  cells = [label]
  if single is None:
    cells.append("–")
  else:
    failed = tables.ci(tables.failed_before_clean(single))
    cells.append(f"{failed} / {tables.ci(tables.clean_after_first(single), '.0%')}")
  if inter is None:
    cells.append("–")
  else:
    b = tables.block_signals(inter)
    replay = tables.ci(b[:, 3:].sum(axis=1))
    cells.append(f"{int((b[:, 3] > 0).sum())} of {len(b)}; replay signals {replay}")
  if rnd is None or window is None:
    cells.append("–")
  else:
    shares = [
        np.mean(g[(g["trial"] > window[0]) &
                  (g["trial"] <= window[1])]["outcome"] == "clean")
        for _, g in tables.obstacle_trials(rnd).groupby("repeat")
    ]
    cells.append(tables.ci(shares, ".0%"))
  return cells


def _ablation_rows(output_dir):
  names = tables.ablation_names(output_dir)
  if not names:
    return [], None
  rnd = tables.read(os.path.join(output_dir, tables.ABLATION_PREFIX + names[0]),
                    "random_psl_n6")
  window = None
  if rnd is not None:
    last = int(rnd["trial"].max())
    window = (last - tables.BLOCK, last)
  repeats = sorted(rnd["repeat"].unique()) if rnd is not None else None
  rows = [
      _ablation_row("defaults (the main run, the same repeats)", output_dir, window,
                    repeats)
  ]
  for name in names:
    directory = os.path.join(output_dir, tables.ABLATION_PREFIX + name)
    flags = next((tables.run_flags(directory, t)
                  for t in _ABLATION_TASKS
                  if tables.run_flags(directory, t)), {})
    change = ", ".join(v for v in (flags.get("params"), flags.get("task_options")) if v)
    rows.append(_ablation_row(f"{name} (`{change}`)", directory, window))
  return rows, window


def _yes(ok):
  return "yes" if ok else "**no**"


def _target_rows(output_dir):
  """(source, target, fails if, measured, met) of each of `targets.TARGETS` the tables
  cover."""
  rows = []
  for target in targets_lib.TARGETS:
    got = target.evaluate(output_dir)
    if got is not None:
      claim, measured, met = got
      rows.append((target.source, claim, target.fails_if, measured, _yes(met)))
  return rows


_table = tables.markdown_table


def write_report(output_dir):
  """Writes REPORT.md of a reproduce directory from its tables; returns its path."""
  if not tables.run_dirs(output_dir):
    raise ValueError(f"{output_dir!r} has no run directories to report on "
                     "(REPORT.md is for a reproduce directory).")
  lines = ["# stepover_suite: the paper's results beside ours", ""] + _header(output_dir)
  lines += ["", "## The paper's figures", ""]
  lines += _table(("paper", "result reported", "ours (learning)", "no learning (cpg)"),
                  _paper_rows(output_dir))
  blocks = _block_rows(output_dir)
  if blocks:
    lines += [
        "", "## Fig. 12: each block of trials", "",
        f"Signals in the first and the last {tables.BLOCK} trials of each block (the "
        "paper: a rise after each change, then a fall), the clean share of its "
        "last trials, and detections per trial.", ""
    ]
    lines += _table(("task", "block", f"signals, first {tables.BLOCK}",
                     f"signals, last {tables.BLOCK}", f"clean, last {tables.BLOCK}",
                     "detections / trial", "no learning: clean"), blocks)
  ablations, window = _ablation_rows(output_dir)
  if ablations:
    lines += [
        "", "## Ablations", "",
        "What each mechanism contributes: the learning controller with one thing "
        "changed, on the same seeds as the main run (its first repeats)." +
        (f" random_psl_n6 is compared over trials {window[0] + 1}–{window[1]}."
         if window else ""), ""
    ]
    lines += _table(
        ("run", "single_ap: failed before clean / clean after",
         "paired_interfering: repeats re-learning a′", "random_psl_n6: clean"), ablations)
  lines += extended.sections(output_dir)
  targets = _target_rows(output_dir)
  if targets:
    lines += [
        "", "## Targets", "",
        f"The pre-registered targets (`stepover_suite/analysis/targets.py`, digest "
        f"{targets_lib.digest()}; docs/results/README.md gives the commit that "
        "registered them before this run), computed from the tables above. Each "
        "says what would make it fail.", ""
    ]
    lines += _table(("source", "target", "fails if", "measured", "met"), targets)
  path = os.path.join(output_dir, "REPORT.md")
  with open(path, "w") as f:
    f.write("\n".join(lines) + "\n")
  return path
