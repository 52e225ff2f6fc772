"""The targets a reproduction is held to, as one declarative table, and their metrics.

Each `Target` names the paper's figure or sentence it tests, the claim as the report
states it, what result would make it fail, the metric it reads from a reproduce
directory's tables (`METRICS`: a function returning the value and the text that shows
it, or None where the tables lack the experiment) and the test of that value.
`report.write_report` reads `TARGETS`; nothing else decides what is a target.

The table is pre-registered: it was committed on its own before the confirmatory run
(docs/results/README.md names both commits), and is not changed after it.
"""

import dataclasses
import hashlib
import operator
import os

import numpy as np

from stepover_suite.analysis import extended
from stepover_suite.analysis import interference
from stepover_suite.analysis import tables

RANDOM_NS = (6, 8, 10, 15, 20, 10000)
HEIGHTS_M = extended.HEIGHTS_M
# What the paper reports of each experiment, as REPORT.md quotes it beside ours.
PAPER_CLAIMS = {
    "single_ap": "learns after 2–3 failed trials",
    "single_ap signals": "three δ = −1 signals at psl 0.57",
    "single_ap trace": "w9,11 ≈ −0.1 after three signals; bl of order −1e-3",
    "paired_equivalent": "learning only in the first trials of a",
    "paired_disjoint": "3 signals each, none in the replay",
    "paired_interfering": "re-learning of a after b",
    "psl_sweep": "psl 0.1: 4 (+); 0.8, 0.9: one each, opposite; 0.85: none",
    "random_psl": "rise to a maximum, then a reduced oscillation",
    "gait_change": "fast gait harder, slow easier; recovers after each change",
    "size_change": "0.5 cm easier, 1 cm harder; recovers after each change",
    "size_change_rising": "(not in the paper: 0.5, 0.85, 1 cm)",
    "size_change_falling": "(not in the paper: 1, 0.85, 0.5 cm)",
    "gait_change_duty08": "(the paper's slow gait, at its stated duty factor 0.8)",
}
# Fig. 12's experiments and what changes between their blocks.
CHANGES = (("gait_change", "gait"), ("gait_change_duty08", "gait"),
           ("size_change", "obstacle_height_m"),
           ("size_change_rising", "obstacle_height_m"),
           ("size_change_falling", "obstacle_height_m"))


def block_label(value):
  """A block's gait, or its bar height in cm."""
  return f"{value * 100:g} cm" if isinstance(value, (float, np.floating)) else str(value)


@dataclasses.dataclass(frozen=True)
class Target:
  """One target of the reproduction.

  Attributes:
    source: the paper's figure or sentence it tests.
    claim: the target as the report states it.
    fails_if: the result that would make it fail.
    metric: a key of `METRICS`, with `args`.
    test: the value passes if `test(value, threshold)` (an `operator` function).
    threshold: the value it is compared with.
    args: the metric's arguments (e.g. a task).
  """
  source: str
  claim: str
  fails_if: str
  metric: str
  test: object
  threshold: object
  args: tuple = ()

  def evaluate(self, output_dir):
    """(claim, measured text, met) of this target, or None without its tables."""
    got = METRICS[self.metric](output_dir, *self.args)
    if got is None:
      return None
    value, text = got
    return self.claim, text, bool(np.isfinite(value) and self.test(value, self.threshold))


# -- Metrics: (value, text) from a reproduce directory, or None -------------------------


def _single_ap_median_failed(output_dir):
  t = tables.read(output_dir, "single_ap")
  if t is None:
    return None
  failed = tables.failed_before_clean(t)
  median = float(np.nanmedian(failed)) if np.isfinite(failed).any() else np.nan
  ok_repeats = len(failed) >= 5
  return ((median if ok_repeats else np.nan),
          f"{median:g} over {len(failed)} repeats")


def _single_ap_clean_after(output_dir):
  t = tables.read(output_dir, "single_ap")
  if t is None:
    return None
  after = tables.clean_after_first(t)
  return np.nanmean(after), tables.ci(after, ".0%")


def _paired_share(output_dir, task, which):
  """Share of repeats with a signal in a′ (`relearn`), none in the replay a′ + b′
  (`quiet_replay`), or a signal in a and none after it (`carried`)."""
  t = tables.read(output_dir, task)
  if t is None:
    return None
  b = tables.block_signals(t)
  hits = {"relearn": b[:, 3] > 0, "quiet_replay": b[:, 3:].sum(axis=1) == 0,
          "carried": (b[:, 0] > 0) & (b[:, 1:].sum(axis=1) == 0)}[which]
  return hits.sum() / len(b), f"{hits.sum()} of {len(b)} repeats"


def _random_tables(output_dir, prefix=""):
  out = {}
  for n in RANDOM_NS:
    t = tables.read(output_dir, os.path.join(prefix, f"random_psl_n{n}"))
    if t is not None:
      out[n] = t
  return out


def _peak_over_final(output_dir):
  """The number of N whose final count exceeds half its first peak (mean over
  repeats)."""
  by_n = _random_tables(output_dir)
  if not by_n:
    return None
  worse = []
  for n, t in by_n.items():
    peak, final = np.mean(tables.first_peak(t)), np.mean(tables.final_count(t))
    if not final <= 0.5 * peak:
      worse.append(f"N = {n}: {final:.1f} of {peak:.1f}")
  return len(worse), (f"{len(by_n) - len(worse)} of {len(by_n)} N" +
                      (f" (not: {'; '.join(worse)})" if worse else ""))


def _final_count(output_dir, n):
  t = tables.read(output_dir, f"random_psl_n{n}")
  if t is None:
    return None
  final = float(np.mean(tables.final_count(t)))
  return final, f"{final:.1f}"


def _last_clean_min(output_dir, prefix=""):
  """The lowest clean share of the last `BLOCK` trials over the random_psl tasks
  (mean over repeats)."""
  by_n = _random_tables(output_dir, prefix)
  if not by_n:
    return None
  shares = {n: float(np.mean(tables.clean_share(t.groupby("repeat").tail(tables.BLOCK))))
            for n, t in by_n.items()}
  low = min(shares, key=shares.get)
  return shares[low], ", ".join(f"N = {n}: {v:.0%}" for n, v in shares.items())


def _block_signal_rates(output_dir, task, key):
  t = tables.read(output_dir, task)
  if t is None:
    return None
  return {value: float(np.mean(block["delta"] != 0))
          for value, block in tables.change_blocks(t, key)}


def _gait_order(output_dir, task, slow):
  """Signal rate of the slow block minus the fast block's (< 0: slow easier)."""
  rates = _block_signal_rates(output_dir, task, "gait")
  if rates is None or "fast" not in rates or slow not in rates:
    return None
  return (rates[slow] - rates["fast"],
          ", ".join(f"{g}: {r:.1%}" for g, r in rates.items()))


def _blocks_falling(output_dir):
  falls = []
  for task, key in CHANGES:
    t = tables.read(output_dir, task)
    if t is None:
      continue
    for value, block in tables.change_blocks(t, key):
      r = tables.block_rates(block)
      falls.append((f"{task} {block_label(value)}", np.mean(r["signals_last"])
                    < np.mean(r["signals_first"])))
  if not falls:
    return None
  missed = [name for name, ok in falls if not ok]
  return len(missed), (f"{len(falls) - len(missed)} of {len(falls)} blocks" +
                       (f" (not: {', '.join(missed)})" if missed else ""))


def _height_gap(output_dir, task):
  """Signal rate at 1 cm minus at 0.5 cm (the rates at the three heights shown)."""
  rates = _block_signal_rates(output_dir, task, "obstacle_height_m")
  if rates is None or len(rates) != 3:
    return None
  r = [rates.get(h, np.nan) for h in HEIGHTS_M]
  return r[2] - r[0], " / ".join(f"{block_label(h)} {v:.1%}" for h, v in zip(HEIGHTS_M, r))


def _interleaved_height_gap(output_dir):
  """Failure share at 1 cm minus at 0.5 cm, learning, after the first 100 trials."""
  t = tables.read(output_dir, extended.INTERLEAVED)
  if t is None:
    return None
  f = {h: float(np.mean(v)) for h, v in
       extended.failure_by_height(t, extended.INTERLEAVED_SKIP).items()}
  return (f[HEIGHTS_M[2]] - f[HEIGHTS_M[0]],
          " / ".join(f"{block_label(h)} {v:.0%}" for h, v in f.items()))


def _interleaved_learning_helps(output_dir):
  """The number of heights at which learning fails as often as no learning or more."""
  t = tables.read(output_dir, extended.INTERLEAVED)
  base = tables.read(os.path.join(output_dir, tables.BASELINE_DIR), extended.INTERLEAVED)
  if t is None or base is None:
    return None
  mean = lambda f: {h: float(np.mean(v)) for h, v in f.items()}
  learned = mean(extended.failure_by_height(t, extended.INTERLEAVED_SKIP))
  none = mean(extended.failure_by_height(base))
  worse = [h for h in HEIGHTS_M if not learned[h] < none[h]]
  return len(worse), "; ".join(f"{block_label(h)}: {learned[h]:.0%} against "
                               f"{none[h]:.0%}" for h in HEIGHTS_M)


def _interference_rho(output_dir, arm):
  table = interference.summary(output_dir)
  if not len(table) or arm not in set(table["arm"]):
    return None
  rho = interference.rank_correlation(table, arm)
  n = int(((table["arm"] == arm) & (table["psl_a"] != table["psl_b"])).sum())
  return rho, f"ρ = {rho:.2f} over {n} pairs"


def _delta_zero_share(output_dir):
  """Share of the collisions with δ = 0, over every one-leg learning run."""
  zero = total = 0
  for task in tables.run_dirs(output_dir):
    t = tables.read(output_dir, task)
    c = t[t["outcome"] == "collision"]
    zero += int((c["delta"] == 0).sum())
    total += len(c)
  if not total:
    return None
  return zero / total, f"{zero} of {total} collisions"


METRICS = {
    "single_ap_median_failed": _single_ap_median_failed,
    "single_ap_clean_after": _single_ap_clean_after,
    "paired_share": _paired_share,
    "peak_over_final": _peak_over_final,
    "final_count": _final_count,
    "last_clean_min": _last_clean_min,
    "gait_order": _gait_order,
    "blocks_not_falling": _blocks_falling,
    "height_gap": _height_gap,
    "interleaved_height_gap": _interleaved_height_gap,
    "interleaved_learning_helps": _interleaved_learning_helps,
    "interference_rho": _interference_rho,
    "delta_zero_share": _delta_zero_share,
}


def _between(value, bounds):
  return bounds[0] <= value <= bounds[1]


TARGETS = (
    Target("Fig. 5", "single_ap: median failed trials before the first clean one 2–3 "
           "(≥ 5 repeats)", "a median below 2 or above 3, or fewer than 5 repeats",
           "single_ap_median_failed", _between, (2, 3)),
    Target("Fig. 5", "single_ap: ≥ 80% clean after the first clean trial",
           "the mean over repeats below 80%", "single_ap_clean_after", operator.ge, 0.8),
    Target("§4.2.2", "Every stumble teaches: ≤ 3% of the one-leg collisions give no "
           "learning signal (δ = 0)", "more than 3% of the collisions, over every "
           "one-leg experiment, with δ = 0", "delta_zero_share", operator.le, 0.03),
    Target("Fig. 8", "paired_equivalent: a is learned and carries to b: a signal in a, "
           "none in b, a′, b′, in ≥ 4 of 5 repeats", "two repeats need no signal in a "
           "or a signal after it", "paired_share", operator.ge, 4 / 5,
           ("paired_equivalent", "carried")),
    Target("Fig. 8", "paired_interfering: re-learns a after b (a signal in a′) in ≥ 3 "
           "of 5 repeats", "a′ learns nothing in 3 repeats", "paired_share",
           operator.ge, 3 / 5, ("paired_interfering", "relearn")),
    Target("Fig. 8", "paired_disjoint: no signal in the replay a′ + b′ in ≥ 4 of 5 "
           "repeats", "two repeats with a signal in the replay", "paired_share",
           operator.ge, 4 / 5, ("paired_disjoint", "quiet_replay")),
    Target("§5.2, Figs. 8-9", "Overlapping APs interfere: over the 6 × 6 grid, a′'s "
           "re-learning signals rise with the overlap of the bar-only APs (Spearman "
           "ρ ≥ 0.3, the start's detections silenced)", "ρ below 0.3",
           "interference_rho", operator.ge, 0.3, ("start_silent",)),
    Target("Fig. 11", "Every N: the final count is at most half the first peak (a rise, "
           "then a reduced oscillation)", "one N ending above half its peak",
           "peak_over_final", operator.eq, 0),
    Target("Fig. 11", "N = 6 ends at ≤ 2 signals per 50 trials", "more than 2",
           "final_count", operator.le, 2, (6,)),
    Target("Fig. 11", "Every N: ≥ 90% clean in the last 50 trials", "one N below 90%",
           "last_clean_min", operator.ge, 0.9),
    Target("Fig. 11", "At the paper's 2 m start, every N run: ≥ 85% clean in the last "
           "50 of 200 trials", "one N below 85%", "last_clean_min", operator.ge, 0.85,
           (extended.START_2M_DIR,)),
    Target("Fig. 12a", "gait_change: the slow gait is easier than the fast: fewer "
           "trials with a signal", "the slow block's signal rate ≥ the fast block's",
           "gait_order", operator.lt, 0, ("gait_change", "slow")),
    Target("Fig. 12a", "gait_change_duty08 (the paper's slow duty factor 0.8): the slow "
           "gait is easier than the fast", "the slow_d08 block's signal rate ≥ the "
           "fast block's", "gait_order", operator.lt, 0,
           ("gait_change_duty08", "slow_d08")),
    Target("Fig. 12", "Every block's last 50 trials have fewer signals than its first "
           "50", "one block whose last 50 have as many or more",
           "blocks_not_falling", operator.eq, 0),
    Target("Fig. 12b", "size_change: the 1 cm bar gives ≥ 5 points more trials with a "
           "signal than the 0.5 cm bar", "a gap below 5 points", "height_gap",
           operator.ge, 0.05, ("size_change",)),
    Target("Fig. 12b", "size_change_rising: the same, ≥ 5 points", "a gap below 5 "
           "points", "height_gap", operator.ge, 0.05, ("size_change_rising",)),
    Target("Fig. 12b", "size_change_falling: the same, ≥ 5 points", "a gap below 5 "
           "points", "height_gap", operator.ge, 0.05, ("size_change_falling",)),
    Target("Fig. 12b", "size_interleaved: the 1 cm bar fails ≥ 5 points more often than "
           "the 0.5 cm bar (trials 101-500)", "a gap below 5 points",
           "interleaved_height_gap", operator.ge, 0.05),
    Target("Fig. 12b", "size_interleaved: learning fails less often than no learning at "
           "every height", "one height where learning fails as often or more",
           "interleaved_learning_helps", operator.eq, 0),
)


def digest(targets=TARGETS):
  """A short hash of the targets' text (source, claim, failure, metric, threshold)."""
  text = "\n".join(f"{t.source}|{t.claim}|{t.fails_if}|{t.metric}|{t.test.__name__}|"
                   f"{t.threshold}|{t.args}" for t in targets)
  return hashlib.sha256(text.encode()).hexdigest()[:12]


def evaluate(output_dir, targets=TARGETS):
  """(claim, measured, met) of each target the directory's tables cover."""
  rows = []
  for target in targets:
    row = target.evaluate(output_dir)
    if row is not None:
      rows.append(row)
  return rows
