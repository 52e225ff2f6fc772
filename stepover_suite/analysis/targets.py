"""The targets a reproduction is held to, as one declarative table, and their metrics.

Each `Target` names the paper's figure or sentence it tests, the claim as the report
states it, the metric it reads from a reproduce directory's tables (`METRICS`: a
function returning the value and the text that shows it, or None where the tables
lack the experiment) and the test of that value. `report.write_report` reads
`TARGETS`; nothing else decides what is a target.
"""

import dataclasses
import operator

import numpy as np

from stepover_suite.analysis import tables

RANDOM_NS = (6, 8, 10, 15, 20, 10000)
HEIGHTS_M = (0.005, 0.0085, 0.01)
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
}
# Fig. 12's experiments and what changes between their blocks.
CHANGES = (("gait_change", "gait"), ("size_change", "obstacle_height_m"),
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
    metric: a key of `METRICS`, with `args`.
    test: the value passes if `test(value, threshold)` (an `operator` function).
    threshold: the value it is compared with.
    args: the metric's arguments (e.g. a task).
  """
  source: str
  claim: str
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
    return self.claim, text, bool(self.test(value, self.threshold))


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


def _single_ap_distinct_sequences(output_dir):
  t = tables.read(output_dir, "single_ap")
  if t is None:
    return None
  seqs = tables.delta_sequences(t)
  return len(set(seqs)), f"{len(set(seqs))} distinct in {len(seqs)}"


def _paired_share(output_dir, task, which):
  """Share of repeats with a signal in a′ (`relearn`), none in the replay a′ + b′
  (`quiet_replay`), or none outside a (`only_a`)."""
  t = tables.read(output_dir, task)
  if t is None:
    return None
  b = tables.block_signals(t)
  hits = {"relearn": b[:, 3] > 0, "quiet_replay": b[:, 3:].sum(axis=1) == 0,
          "only_a": b[:, 1:].sum(axis=1) == 0}[which]
  return hits.sum() / len(b), f"{hits.sum()} of {len(b)} repeats"


def _first_peaks(output_dir):
  peaks = []
  for n in RANDOM_NS:
    t = tables.read(output_dir, f"random_psl_n{n}")
    if t is not None:
      peaks.append(np.mean(tables.first_peak(t)))
  if not peaks:
    return None
  return max(peaks), f"{min(peaks):.1f}–{max(peaks):.1f}"


def _final_count(output_dir, n):
  t = tables.read(output_dir, f"random_psl_n{n}")
  if t is None:
    return None
  final = float(np.mean(tables.final_count(t)))
  return final, f"{final:.1f}"


def _fast_detection_ratio(output_dir):
  t = tables.read(output_dir, "gait_change")
  if t is None:
    return None
  blocks = dict(tables.change_blocks(t, "gait"))
  if "default" not in blocks or "fast" not in blocks:
    return None
  default = np.mean(tables.block_rates(blocks["default"])["detections_all"])
  fast = np.mean(tables.block_rates(blocks["fast"])["detections_first"])
  return fast / default, f"{fast:.1f} against {default:.1f} per trial"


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


def _height_order(output_dir, task):
  """1 if the signal rates rise with the bar's height (0.5 < 0.85 < 1 cm), else 0."""
  t = tables.read(output_dir, task)
  if t is None:
    return None
  rate = {h: np.mean(block["delta"] != 0)
          for h, block in tables.change_blocks(t, "obstacle_height_m")}
  if len(rate) != 3:
    return None
  r = [rate.get(h, np.nan) for h in HEIGHTS_M]
  return int(r[0] < r[1] < r[2]), " < ".join(f"{v:.1%}" for v in r)


METRICS = {
    "single_ap_median_failed": _single_ap_median_failed,
    "single_ap_clean_after": _single_ap_clean_after,
    "single_ap_distinct_sequences": _single_ap_distinct_sequences,
    "paired_share": _paired_share,
    "first_peak_max": _first_peaks,
    "final_count": _final_count,
    "fast_detection_ratio": _fast_detection_ratio,
    "blocks_not_falling": _blocks_falling,
    "height_order": _height_order,
}


def _between(value, bounds):
  return bounds[0] <= value <= bounds[1]


TARGETS = (
    Target("Fig. 5", "single_ap: median failed trials before the first clean one 2–3 "
           "(≥ 5 repeats)", "single_ap_median_failed", _between, (2, 3)),
    Target("Fig. 5", "single_ap: ≥ 80% clean after the first clean trial",
           "single_ap_clean_after", operator.ge, 0.8),
    Target("Figs. 5-7", "single_ap: different δ sequences on different repeats",
           "single_ap_distinct_sequences", operator.gt, 1),
    Target("Fig. 8", "Fig. 8, paired_interfering: re-learns a after b (a signal in a′) "
           "in ≥ 3 of 5 repeats", "paired_share", operator.ge, 3 / 5,
           ("paired_interfering", "relearn")),
    Target("Fig. 8", "Fig. 8, paired_disjoint: no signal in the replay in ≥ 4 of 5 "
           "repeats", "paired_share", operator.ge, 4 / 5,
           ("paired_disjoint", "quiet_replay")),
    Target("Fig. 8", "Fig. 8, paired_equivalent: learns only in a (no signal in b, a′, "
           "b′)", "paired_share", operator.eq, 1.0, ("paired_equivalent", "only_a")),
    Target("Fig. 11", "Fig. 11: the first peak ≤ 15 signals per 50 trials (every N)",
           "first_peak_max", operator.le, 15),
    Target("Fig. 11", "Fig. 11: N = 6 ends at ≤ 2 signals per 50 trials",
           "final_count", operator.le, 2, (6,)),
    Target("Fig. 12a", "Fig. 12a: within 50 trials of the change to fast, detections ≥ "
           "half of the default gait's", "fast_detection_ratio", operator.ge, 0.5),
    Target("Fig. 12", "Fig. 12: every block's last 50 trials have fewer signals than "
           "its first 50", "blocks_not_falling", operator.eq, 0),
    Target("Fig. 12b", "Fig. 12b (size_change): signal rates 0.5 < 0.85 < 1 cm",
           "height_order", operator.eq, 1, ("size_change",)),
    Target("Fig. 12b", "Fig. 12b (size_change_rising): signal rates 0.5 < 0.85 < 1 cm",
           "height_order", operator.eq, 1, ("size_change_rising",)),
    Target("Fig. 12b", "Fig. 12b (size_change_falling): signal rates 0.5 < 0.85 < 1 cm",
           "height_order", operator.eq, 1, ("size_change_falling",)),
)


def evaluate(output_dir, targets=TARGETS):
  """(claim, measured, met) of each target the directory's tables cover."""
  rows = []
  for target in targets:
    row = target.evaluate(output_dir)
    if row is not None:
      rows.append(row)
  return rows
