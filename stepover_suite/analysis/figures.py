"""The paper's figures from the result tables (matplotlib, Agg; the `figures` extra).

Each `fig*` function takes the tables of `stepover_suite.runner.run` (pandas DataFrames) and a
PNG path, draws one figure with labelled axes and units, and returns the path. The
scripts in `analysis/` call them on a run directory; `stepover_suite.studies.reproduce` calls
them all.
"""

import os

import numpy as np

from stepover_suite.analysis import tables
from stepover_suite.common import metrics



def _plt():
  import matplotlib  # pylint: disable=g-import-not-at-top
  matplotlib.use("Agg")
  import matplotlib.pyplot as plt  # pylint: disable=g-import-not-at-top
  return plt


def _save(fig, path):
  os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
  fig.tight_layout()
  fig.savefig(path, dpi=80)
  _plt().close(fig)
  return path


def fig6_cell_trace(traces, path, trials=None):
  """Fig. 6: one cell through the layers, per stride, with the events (the learning
  signals from `tables.signal_positions`, with the repeat's `trials` if given)."""
  plt = _plt()
  t = traces.reset_index(drop=True)
  x = np.arange(len(t))
  panels = [("r", "range r (m)"), ("h", "prediction h (m)"), ("d", "difference d (m)"),
            ("o", "novelty o (m)"), ("g", "reliability g"), ("x", "STM trace x (m)"),
            ("w", "weight w"), ("bl", "burst length bl"), ("mu", "CPG mu (deg²)")]
  fig, axes = plt.subplots(len(panels), 1, figsize=(8, 11), sharex=True)
  detect = x[np.nan_to_num(t["o"].to_numpy()) != 0]
  signal_at = tables.signal_positions(t, trials)
  reflex = x[t["reflex_state"].to_numpy() >= 2]
  for ax, (key, label) in zip(axes, panels):
    ax.plot(x, t[key], lw=1)
    ax.set_ylabel(label, fontsize=7)
    for s in detect:
      ax.axvspan(s - 0.5, s + 0.5, color="orange", alpha=0.15, lw=0)
  for s in reflex:
    axes[0].axvline(s, color="green", lw=0.8)
  for s in signal_at:
    for ax in axes:
      ax.axvline(s, color="red", lw=0.8, ls="--")
  i, j = int(t["cell_i"].iloc[0]), int(t["cell_j"].iloc[0])
  axes[0].set_title(f"Cell i = {i}, j = {j} through the layers (orange: detection, "
                    "green: reflex, red dashed: learning signal)", fontsize=8)
  axes[-1].set_xlabel("stride (all trials of repeat, in order)")
  return _save(fig, path)


def pattern_matrix(patterns, n_s=10, n_p=16):
  m = np.zeros((n_s, n_p))
  for _, row in patterns.iterrows():
    m[int(row["i"]) - 1, int(row["j"]) - 1] += row["count"]
  return m


def fig7_activation_patterns(patterns, path, repeat=0, max_trials=6):
  """Fig. 7: the activation patterns (cells that fired) of successive approaches."""
  plt = _plt()
  p = patterns[patterns["repeat"] == repeat]
  trials = sorted(p["trial"].unique())[:max_trials]
  fig, axes = plt.subplots(1, max(len(trials), 1), figsize=(2.2 * max(len(trials), 1), 3),
                           squeeze=False)
  for ax, trial in zip(axes[0], trials):
    ax.imshow(pattern_matrix(p[p["trial"] == trial]) > 0, origin="lower", cmap="Greys",
              aspect="auto", extent=(0.5, 16.5, 0.5, 10.5))
    ax.set_title(f"trial {trial}", fontsize=8)
    ax.set_xlabel("phase j")
    ax.set_ylabel("sensor i")
  return _save(fig, path)


def jaccard(a, b):
  a, b = a > 0, b > 0
  union = np.logical_or(a, b).sum()
  return float(np.logical_and(a, b).sum() / union) if union else float("nan")


def fig8_paired_signals(trials_by_task, path):
  """Fig. 8: learning signals over trials for the three pairs of start positions."""
  plt = _plt()
  fig, axes = plt.subplots(len(trials_by_task), 1, figsize=(8, 2.2 * len(trials_by_task)),
                           squeeze=False)
  for ax, (task, trials) in zip(axes[:, 0], trials_by_task.items()):
    for repeat, t in trials.groupby("repeat"):
      t = t.sort_values("trial")
      ax.plot(t["trial"], t["delta"] + 0.08 * repeat, ".", ms=4,
              label=f"repeat {repeat}")
    ax.set_ylabel("signal delta")
    ax.set_yticks([-1, 0, 1])
    ax.set_title(task, fontsize=9)
    for edge in (1, 11, 21, 26, 36):
      ax.axvline(edge - 0.5, color="grey", lw=0.6)
  axes[-1, 0].set_xlabel("trial (blocks: a, b, no obstacle, a, b)")
  return _save(fig, path)


def fig9_paired_patterns(patterns_by_task, path, overlaps=None):
  """Fig. 9: the two start positions' activation patterns (cells fired, summed over
  the trials given), with the overlap `overlaps[task]` (default: the Jaccard index of
  the two summed patterns)."""
  plt = _plt()
  fig, axes = plt.subplots(len(patterns_by_task), 2, figsize=(6, 2.5 * len(patterns_by_task)),
                           squeeze=False)
  for row, (task, p) in zip(axes, patterns_by_task.items()):
    psls = sorted(p["psl"].unique())
    mats = [pattern_matrix(p[p["psl"] == psl]) for psl in psls[:2]]
    for ax, m, psl in zip(row, mats, psls):
      ax.imshow(m, origin="lower", cmap="viridis", aspect="auto",
                extent=(0.5, 16.5, 0.5, 10.5))
      ax.set_title(f"{task}: psl {psl:g}", fontsize=8)
      ax.set_xlabel("phase j")
      ax.set_ylabel("sensor i")
    if len(mats) == 2:
      value = (overlaps or {}).get(task, jaccard(*mats))
      row[1].text(1, 9.5, f"Jaccard {value:.2f}", color="white", fontsize=8)
  return _save(fig, path)


def fig10_signals_per_psl(trials, path):
  """Fig. 10: learning signals per start position, by sign (mean over repeats)."""
  plt = _plt()
  t = trials[trials["obstacle_height_m"] > 0]
  repeats = max(t["repeat"].nunique(), 1)
  g = t.groupby("psl")["delta"]
  minus = g.apply(lambda d: (d == -1).sum() / repeats)
  plus = g.apply(lambda d: (d == 1).sum() / repeats)
  x = np.arange(len(minus))
  fig, ax = plt.subplots(figsize=(7, 3))
  ax.bar(x - 0.2, minus.to_numpy(), 0.4, label="delta = -1 (shorten)")
  ax.bar(x + 0.2, plus.to_numpy(), 0.4, label="delta = +1 (lengthen)")
  ax.set_xticks(x, [f"{v:g}" for v in minus.index])
  ax.set_xlabel("start position psl (fraction of a stride)")
  ax.set_ylabel("learning signals per learner")
  ax.legend(fontsize=8)
  return _save(fig, path)


def _band(ax, trials, label):
  counts = tables.moving_signal_count(trials)
  stats = counts.groupby("trial")["count"].agg(["mean", "std"]).fillna(0.0)
  ax.plot(stats.index, stats["mean"], lw=1, label=label)
  ax.fill_between(stats.index, stats["mean"] - stats["std"],
                  stats["mean"] + stats["std"], alpha=0.2)


def fig11_random_psl(trials_by_n, path):
  """Fig. 11: 50-trial moving count of learning signals per N (mean ± sd over repeats)."""
  plt = _plt()
  fig, ax = plt.subplots(figsize=(8, 3.5))
  for n, trials in trials_by_n.items():
    _band(ax, trials, f"N = {n}")
  ax.set_xlabel("trial")
  ax.set_ylabel(f"signals in the last {metrics.WINDOW} trials")
  ax.legend(fontsize=7, ncol=3)
  return _save(fig, path)


def _changes(trials, key):
  """Trials (of the first repeat) where `key` changes between obstacle trials."""
  first = trials[(trials["repeat"] == trials["repeat"].min())
                 & (trials["outcome"] != "none")].sort_values("trial")
  return first["trial"][first[key] != first[key].shift()].iloc[1:]


def fig12_changes(gait_trials, size_trials, path):
  """Fig. 12: the moving count through the gait (a) and obstacle size (b) changes, and
  the detections per trial around each gait change."""
  plt = _plt()
  fig, axes = plt.subplots(3, 1, figsize=(8, 7.5))
  for ax, trials, key, title in ((axes[0], gait_trials, "gait", "a: gait change"),
                                 (axes[1], size_trials, "obstacle_height_m",
                                  "b: obstacle size change")):
    _band(ax, trials, "all repeats")
    changes = _changes(trials, key)
    for trial in changes:
      ax.axvline(trial, color="grey", lw=0.8)
    ax.set_title(title, fontsize=9)
    ax.set_ylabel(f"signals / {metrics.WINDOW} trials")
  # The opening walk without obstacle is where the FIM learns the ground from scratch
  # (hundreds of detections); it would flatten the rest of the panel.
  walking = gait_trials[gait_trials["outcome"] != "none"]
  per_trial = walking.groupby("trial")["n_detections"].mean()
  axes[2].plot(per_trial.index, per_trial.to_numpy(), lw=0.8)
  for trial in _changes(gait_trials, "gait"):
    axes[2].axvline(trial, color="grey", lw=0.8)
  axes[2].set_ylabel("detections per trial")
  axes[2].set_title("detections per trial (mean over repeats; the bar's and false ones) "
                    "through the gait changes; opening walk left out", fontsize=9)
  axes[2].set_xlabel("trial")
  return _save(fig, path)


def fig12b_orders(trials_by_task, path):
  """Fig. 12b in several orders of the bar heights: the moving count of signals per
  task (mean ± sd over repeats), each height change marked."""
  plt = _plt()
  fig, axes = plt.subplots(len(trials_by_task), 1, figsize=(8, 2.4 * len(trials_by_task)),
                           squeeze=False)
  for ax, (task, trials) in zip(axes[:, 0], trials_by_task.items()):
    _band(ax, trials, "all repeats")
    first = trials[(trials["repeat"] == trials["repeat"].min())
                   & (trials["obstacle_height_m"] > 0)].sort_values("trial")
    order = first["obstacle_height_m"].drop_duplicates().tolist()
    for trial in _changes(trials, "obstacle_height_m"):
      ax.axvline(trial, color="grey", lw=0.8)
    ax.set_title(f"{task}: " + " → ".join(f"{100 * h:g} cm" for h in order), fontsize=9)
    ax.set_ylabel(f"signals / {metrics.WINDOW} trials")
  axes[-1, 0].set_xlabel("trial")
  return _save(fig, path)


_OUTCOME_STYLE = {"clean": ("tab:green", "o"), "collision": ("tab:red", "x"),
                  "short": ("tab:orange", "v"), "fall": ("black", "s"),
                  "timeout": ("gray", "d")}


def _integer_ticks():
  from matplotlib import ticker  # pylint: disable=g-import-not-at-top
  return ticker.MaxNLocator(integer=True)


def trial_curve(trials, path, window=(None, None)):
  """Any task: the gap at the reflex per obstacle trial (one line per repeat), each
  point marked by its outcome, learning signals δ as arrows; the clean window shaded
  if given as `window` = (low, high), m."""
  plt = _plt()
  fig, ax = plt.subplots(figsize=(8, 3.6))
  obstacle = trials[trials["obstacle_height_m"] > 0].sort_values(["repeat", "trial"])
  if window[0] is not None:
    ax.axhspan(100 * window[0], 100 * window[1], color="tab:green", alpha=0.12, lw=0,
               label="clean window")
  for repeat, t in obstacle.groupby("repeat"):
    ax.plot(t["trial"], 100 * t["gap_at_reflex_m"], color="0.6", lw=0.8, zorder=1)
    for outcome, (color, marker) in _OUTCOME_STYLE.items():
      o = t[t["outcome"] == outcome]
      if len(o):
        ax.scatter(o["trial"], 100 * o["gap_at_reflex_m"], c=color, marker=marker, s=22,
                   zorder=2, label=outcome if repeat == obstacle["repeat"].min() else None)
    signals = t[t["delta"] != 0]
    # δ = −1 shortens the approach's strides, so the next gap is larger: the arrow
    # points where the gap is sent.
    ax.quiver(signals["trial"], 100 * signals["gap_at_reflex_m"],
              np.zeros(len(signals)), -0.4 * signals["delta"], angles="xy",
              scale_units="xy", scale=1, color="tab:blue", width=0.004, zorder=3,
              label="δ (arrow: where it sends the gap)"
              if repeat == obstacle["repeat"].min() and len(signals) else None)
  gaps = 100 * obstacle["gap_at_reflex_m"]
  if len(gaps.dropna()):
    ax.set_ylim(gaps.min() - 0.6, gaps.max() + 0.6)
  ax.set_xlabel("trial")
  ax.xaxis.set_major_locator(_integer_ticks())
  ax.set_ylabel("gap at the reflex (cm)")
  task = trials["task"].iloc[0] if len(trials) else ""
  ax.set_title(f"{task}: toe-to-bar gap when the right fore paw lifted for the step-over",
               fontsize=9)
  ax.legend(fontsize=7, loc="best")
  return _save(fig, path)


# -- The four-leg tasks ---------------------------------------------------------------


def four_leg_learning_curves(trials_by_task, path, window=metrics.WINDOW):
  """The share of trials with all four legs clean, moving over `window` trials, per
  four-leg task (mean over repeats, a band from the lowest to the highest)."""
  plt = _plt()
  fig, ax = plt.subplots(figsize=(7, 3.5))
  for name, trials in trials_by_task.items():
    curves = []
    for _, t in trials.sort_values("trial").groupby("repeat"):
      curves.append(metrics.moving_clean(t["outcome"].to_numpy(), window))
    length = min(len(c) for c in curves)
    c = np.array([c[:length] for c in curves])
    x = np.arange(1, length + 1)
    ax.plot(x, 100 * c.mean(axis=0), label=name)
    ax.fill_between(x, 100 * c.min(axis=0), 100 * c.max(axis=0), alpha=0.2)
  ax.axhline(85, color="k", lw=0.8, ls=":")
  ax.set_xlabel("obstacle trial")
  ax.set_ylabel(f"all four legs clean, last {window} (%)")
  ax.set_ylim(0, 100)
  ax.legend(fontsize=7)
  return _save(fig, path)


def memory_height_scaling(heights, path):
  """The hind legs' clearance over the bar and peak height over it against the bar's
  height, with the knees scaled by the remembered height and fixed
  (`four_legs.height_summary`'s table)."""
  plt = _plt()
  fig, ax = plt.subplots(figsize=(7, 3.5))
  for knees, t in heights.sort_values("height_m").groupby("knees"):
    style = "-o" if knees == "scaled" else "--s"
    h = 100 * t["height_m"]
    ax.plot(h, 1000 * t["hind_over_bar_m"], style, color="tab:orange",
            label=f"peak over the bar, {knees}")
    ax.plot(h, 1000 * t["hind_clearance_m"], style, color="tab:blue",
            label=f"clearance, {knees}")
  ax.set_xlabel("bar height (cm)")
  ax.set_ylabel("hind paw (mm)")
  ax.axhline(0, color="k", lw=0.8)
  ax.legend(fontsize=7)
  return _save(fig, path)


def memory_decay(pauses, path):
  """The paws' step height over the bar's place against the pause, seen only and
  stepped over (`four_legs.pause_summary`'s table), with the hind legs' ordinary
  swing."""
  plt = _plt()
  fig, ax = plt.subplots(figsize=(7, 3.5))
  for lower, t in pauses.sort_values("pause_s").groupby("lower"):
    label = "seen only" if lower == "before_fore" else "stepped over"
    x = t["pause_s"].clip(lower=0.1)   # a log axis: 0 s drawn at 0.1 s
    ax.plot(x, 1000 * t["hind_over_m"], "-o", label=f"hind, {label}")
    if lower == "before_fore":
      ax.plot(x, 1000 * t["LF_over_m"], "--^", label="LF, seen only")
  swing = pauses["hind_swing_m"].median()
  if np.isfinite(swing):
    ax.axhline(1000 * swing, color="tab:gray", ls=":", label="hind ordinary swing")
  ax.set_xscale("log")
  ax.set_xlim(0.05, 2 * max(1.0, float(pauses["pause_s"].max())))   # also with no data
  ax.set_xlabel("pause (s; 0 drawn at 0.1)")
  ax.set_ylabel("paw height over the place (mm)")
  ax.legend(fontsize=7)
  return _save(fig, path)


def paw_heights(trace, path):
  """Each paw's lowest height against its toe's distance to the bar over one
  crossing (`trace`: columns leg, toe_past_bar_m, height_m)."""
  plt = _plt()
  fig, ax = plt.subplots(figsize=(7, 3.5))
  for leg, t in trace.groupby("leg", sort=False):
    ax.plot(100 * t["toe_past_bar_m"], 1000 * t["height_m"], label=leg, lw=1)
  ax.axvspan(0.0, 0.3, color="tab:red", alpha=0.3, label="bar (0.3 cm deep)")
  ax.axhline(8.5, color="tab:red", lw=0.8, ls=":")
  ax.set_xlabel("toe past the bar's near face (cm)")
  ax.set_ylabel("paw's lowest point (mm)")
  ax.legend(fontsize=7)
  return _save(fig, path)


def terrain_sweep(table, sweep, unit, path):
  """One sweep of the terrain study (`terrain.study_table`'s rows of `sweep`): the
  clean share of each controller (and no learning's at the gaps always clean on the
  plane), and the detectors' false-detection strides, against the level."""
  plt = _plt()
  fig, (ax, bx) = plt.subplots(1, 2, figsize=(9, 3.5))
  for controller, t in table.sort_values("level").groupby("controller"):
    yerr = [100 * (t["clean"] - t["clean_lo"]), 100 * (t["clean_hi"] - t["clean"])]
    ax.errorbar(t["level"], 100 * t["clean"], yerr=yerr, fmt="-o", capsize=3,
                label=controller)
    if controller == "cpg" and "window_clean" in t:
      ax.plot(t["level"], 100 * t["window_clean"], ":s", color="tab:gray",
              label="cpg at gaps always clean on the plane")
    if controller != "cpg" and "walk" in t and t["walk"].notna().any():
      bx.plot(t["level"], t["walk"], "-o", label=f"{controller}, opening walk")
      bx.plot(t["level"], t["between"], "--^", label=f"{controller}, between bars")
  for a in (ax, bx):
    a.set_xlabel(f"{sweep} ({unit})" if unit else sweep)
    a.legend(fontsize=7)
  ax.set_ylabel("clean, last trials (%; bars: range over repeats)")
  bx.axhline(3.0, color="tab:gray", ls=":", lw=0.8)
  bx.set_ylabel("strides with a false detection per 100")
  return _save(fig, path)
