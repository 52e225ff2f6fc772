"""The baselines' reference table, learning curves and BASELINES.md, from the tables
of `studies.baselines` (`<controller>/<task>/trials.parquet`,
`ppo/<task>/seed<r>/{train/episodes.parquet, train/timing.json, eval/trials.parquet}`).

Per task and controller, over the seeds (the obstacle trials only, in the order they
ran; for PPO, its training trials):
- `trials_to_90`: trials until the clean share of the last `window` trials first
  reaches 90% (`metrics.trials_to_rate`; window 50; 5 for single_ap, whose schedule
  has 10 trials: there, 5 clean in a row), and the simulated time of those trials;
- `failed_before_clean`: failed trials before the first clean one;
- `final_clean`: the learners' clean share over their last `window` trials; PPO's:
  its final policy (deterministic) on held-out schedules;
- `recovery`: after each gait or size change, the trials until the clean share of the
  last `RECOVERY_WINDOW` trials of the block reaches 90% (PPO: in its last complete
  pass through the schedule);
- the wall time per trial on this machine.
"""

import json
import os

import numpy as np
import pandas as pd

from stepover_suite.common import files
from stepover_suite.common import metrics

CONTROLLERS = ("cpg", "oracle", "learning", "ppo")
LABELS = {"cpg": "no learning (cpg)", "oracle": "oracle planner",
          "learning": "paper's learner", "ppo": "PPO (drive)"}
TASKS = ("single_ap", "random_psl_n10000", "gait_change", "size_change")
RECOVERY_WINDOW = 20
RATE = 0.9
_CHANGE_KEY = {"gait_change": "gait", "size_change": "obstacle_height_m"}


def window(task):
  """Trials of the moving clean share for `task`."""
  return 5 if task == "single_ap" else metrics.WINDOW


def _obstacle(t):
  return t[t["obstacle_height_m"] > 0]


def _ppo_dirs(directory, task):
  root = os.path.join(directory, "ppo", task)
  if not os.path.isdir(root):
    return []
  return [os.path.join(root, d) for d in sorted(os.listdir(root)) if d.startswith("seed")]


def streams(directory, task, controller):
  """Per seed, its obstacle trials in the order they ran (DataFrames)."""
  if controller == "ppo":
    out = []
    for d in _ppo_dirs(directory, task):
      path = os.path.join(d, "train", "episodes.parquet")
      if os.path.exists(path):
        out.append(_obstacle(pd.read_parquet(path).sort_values("episode")))
    return out
  path = os.path.join(directory, controller, task, "trials.parquet")
  if not os.path.exists(path):
    return []
  trials = pd.read_parquet(path)
  return [_obstacle(t.sort_values("trial")) for _, t in trials.groupby("repeat")]


def _ppo_eval(directory, task):
  out = []
  for d in _ppo_dirs(directory, task):
    path = os.path.join(d, "eval", "trials.parquet")
    if os.path.exists(path):
      out.append(_obstacle(pd.read_parquet(path)))
  return out


def _ppo_wall_per_trial(directory, task):
  walls = []
  for d in _ppo_dirs(directory, task):
    path = os.path.join(d, "train", "timing.json")
    episodes = os.path.join(d, "train", "episodes.parquet")
    if os.path.exists(path) and os.path.exists(episodes):
      with open(path) as f:
        wall = json.load(f)["wall_s"]
      walls.append(wall / len(pd.read_parquet(episodes)))
  return float(np.mean(walls)) if walls else np.nan


def schedule_length(directory, task):
  """The length of `task`'s schedule in the comparison (the walks included): the
  learner's trials per repeat (PPO cycles the same schedule)."""
  path = os.path.join(directory, "learning", task, "trials.parquet")
  if not os.path.exists(path):
    return None
  trials = pd.read_parquet(path, columns=["repeat", "trial"])
  return int(trials.groupby("repeat")["trial"].count().max())


def recoveries(stream, task, length=None):
  """Trials to recover after each change of `stream`'s blocks (None: never), in
  order. A PPO stream (it cycles the schedule of `length` trials): its last complete
  pass."""
  key = _CHANGE_KEY.get(task)
  if key is None or stream.empty:
    return []
  if "episode" in stream and length:
    passes = stream["trial"].to_numpy() // length
    last = passes.max()
    if (passes == last).sum() < (passes == 0).sum():   # the last pass is cut short
      last -= 1
    stream = stream[passes == last]
  values = stream[key].to_numpy()
  outcomes = stream["outcome"].to_numpy()
  starts = [0] + [i for i in range(1, len(values)) if values[i] != values[i - 1]]
  ends = starts[1:] + [len(values)]
  return [metrics.trials_to_rate(outcomes[a:b], RATE, RECOVERY_WINDOW)
          for a, b in zip(starts[1:], ends[1:])]


def _range(values, fmt="{:.0f}"):
  values = [v for v in values if v is not None and not (isinstance(v, float)
                                                         and np.isnan(v))]
  if not values:
    return "—"
  if len(values) == 1:
    return fmt.format(values[0])
  return f"{fmt.format(np.median(values))} [{fmt.format(min(values))}–" \
         f"{fmt.format(max(values))}]"


def summary(directory):
  """The reference table: one row per task and controller (text cells)."""
  rows = []
  for task in TASKS:
    w = window(task)
    length = schedule_length(directory, task)
    for controller in CONTROLLERS:
      seeds = streams(directory, task, controller)
      if not seeds:
        continue
      to_90 = [metrics.trials_to_rate(s["outcome"].to_numpy(), RATE, w) for s in seeds]
      reached = [n for n in to_90 if n is not None]
      sim = [s["sim_time_s"].to_numpy()[:n].sum() / 60 for s, n in zip(seeds, to_90)
             if n is not None]
      failed = [metrics.failed_before_clean(s["outcome"].to_numpy()) for s in seeds]
      if controller == "ppo":
        final = [metrics.clean_share(e["outcome"].to_numpy())
                 for e in _ppo_eval(directory, task)]
        wall = _ppo_wall_per_trial(directory, task)
      else:
        final = [metrics.clean_last(s["outcome"].to_numpy(), w) for s in seeds]
        trials = pd.read_parquet(os.path.join(directory, controller, task,
                                              "trials.parquet"))
        wall = float(_obstacle(trials)["wall_time_s"].mean())
      rec = [recoveries(s, task, length) for s in seeds]
      rec_cells = []
      for k in range(max((len(r) for r in rec), default=0)):
        values = [r[k] for r in rec if len(r) > k]
        never = sum(v is None for v in values)
        cell = _range(values)
        rec_cells.append(cell + (f" ({never} never)" if never else ""))
      rows.append({
          "task": task, "controller": LABELS[controller], "seeds": len(seeds),
          "trials": _range([len(s) for s in seeds]),
          f"trials to {RATE:.0%}": _range(to_90) + (
              f" ({len(seeds) - len(reached)} never)" if len(reached) < len(seeds)
              else ""),
          "sim. min to 90%": _range(sim, "{:.1f}"),
          "failed before first clean": _range(failed),
          "final clean %": _range([100 * f for f in final]),
          "recovery after changes": "; ".join(rec_cells) if rec_cells else "—",
          "wall s / trial": f"{wall:.2f}"})
  return pd.DataFrame(rows)


def curves_figure(directory, task, path):
  """Clean share over the last `window(task)` trials against trials (log x), every
  controller: the mean over seeds and a band from the lowest to the highest."""
  from stepover_suite.analysis import figures  # pylint: disable=g-import-not-at-top
  plt = figures._plt()  # pylint: disable=protected-access
  fig, ax = plt.subplots(figsize=(7, 3.5))
  w = window(task)
  for controller in CONTROLLERS:
    seeds = streams(directory, task, controller)
    if not seeds:
      continue
    curves = [metrics.moving_clean(s["outcome"].to_numpy(), w) for s in seeds]
    length = min(len(c) for c in curves)
    c = 100 * np.array([c[:length] for c in curves])
    x = np.arange(1, length + 1)
    line, = ax.plot(x, c.mean(axis=0), label=f"{LABELS[controller]} ({len(seeds)} seeds)")
    ax.fill_between(x, c.min(axis=0), c.max(axis=0), alpha=0.15, color=line.get_color())
    if controller == "ppo":
      final = [100 * metrics.clean_share(e["outcome"].to_numpy())
               for e in _ppo_eval(directory, task)]
      if final:
        ax.errorbar([length], [np.mean(final)], yerr=[[np.mean(final) - min(final)],
                                                      [max(final) - np.mean(final)]],
                    fmt="s", color=line.get_color(), ms=4, capsize=2,
                    label="PPO final policy, held-out seeds")
  if task == "single_ap":   # the paper's claim for one start position
    ax.axvspan(2, 3, color="k", alpha=0.08, label="the paper: learns in 2–3 trials")
  ax.axhline(100 * RATE, color="k", lw=0.8, ls=":")
  ax.set_xscale("log")
  ax.set_xlabel("obstacle trial (training trials for PPO)")
  ax.set_ylabel(f"clean, last {w} trials (%)")
  ax.set_ylim(0, 102)
  ax.set_title(task)
  ax.legend(fontsize=6, loc="lower right")
  return figures._save(fig, path)  # pylint: disable=protected-access


def _markdown(table):
  cols = list(table.columns)
  lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
  for _, row in table.iterrows():
    lines.append("| " + " | ".join(str(row[c]) for c in cols) + " |")
  return "\n".join(lines)


def write(directory, preamble=""):
  """Writes `table.csv`, `figures/curves_<task>.png` and `BASELINES.md` in
  `directory`; returns BASELINES.md's path."""
  table = summary(directory)
  table.to_csv(os.path.join(directory, "table.csv"), index=False)
  figs = []
  for task in TASKS:
    if any(streams(directory, task, c) for c in CONTROLLERS):
      figs.append(curves_figure(directory, task, os.path.join(
          directory, "figures", f"curves_{task}.png")))
  text = ["# Baselines: what the paper's learner buys", "",
          "Generated by `stepover_suite.analysis.baselines` from the tables in this "
          "directory; do not edit by hand.", "", preamble, "",
          "## The reference table", "",
          "Cells: the median over seeds [lowest–highest]. Trials count obstacle trials "
          "(for PPO, its training trials); “never”: seeds that did not reach the "
          f"rate. Trials to 90%: until the clean share of the last {metrics.WINDOW} "
          "trials first reaches 90% (single_ap: of the last 5, i.e. 5 clean in a row), "
          "with the simulated time of those trials. Final clean: the last "
          f"{metrics.WINDOW} trials (single_ap: 5); for PPO, its final policy on held-out "
          "schedules. Recovery: after each gait or size change, the trials until the "
          f"clean share of the block's last {RECOVERY_WINDOW} reaches 90% (PPO: in its "
          "last complete pass through the schedule). Wall time: this machine.",
          "", _markdown(table), "", "## Learning curves", ""]
  text += [f"![{os.path.basename(f)}](figures/{os.path.basename(f)})" for f in figs]
  path = os.path.join(directory, "BASELINES.md")
  files.write_text(path, "\n".join(text) + "\n")
  return path
