"""Learning metrics over one learner's sequence of trials, written once.

Each takes plain sequences in trial order (the obstacle trials' outcomes, or the
trials' δ) and returns a number; `analysis.tables` applies them per repeat, the
tuning objective, the demo and the benchmarks call them directly.
"""

import numpy as np

WINDOW = 50   # trials of the moving count of learning signals (Figs. 11-12)
CLEAN = "clean"


def first_clean(outcomes):
  """Index of the first clean trial in `outcomes` (0-based), or None if none is."""
  clean = np.flatnonzero(np.asarray(outcomes) == CLEAN)
  return int(clean[0]) if clean.size else None


def failed_before_clean(outcomes, if_none=np.nan):
  """Failed trials before the first clean one; `if_none` when none is clean."""
  first = first_clean(outcomes)
  return if_none if first is None else first


def clean_after_first(outcomes):
  """Share of the trials after the first clean one that are clean (nan if none)."""
  outcomes = np.asarray(outcomes)
  first = first_clean(outcomes)
  after = outcomes[first + 1:] if first is not None else outcomes[:0]
  return float(np.mean(after == CLEAN)) if after.size else np.nan


def clean_share(outcomes):
  """Share of `outcomes` that are clean (nan for none)."""
  outcomes = np.asarray(outcomes)
  return float(np.mean(outcomes == CLEAN)) if outcomes.size else np.nan


def clean_last(outcomes, n=WINDOW):
  """Share of the last `n` outcomes that are clean."""
  return clean_share(np.asarray(outcomes)[-n:])


def moving_clean(outcomes, window=WINDOW):
  """At each trial, the clean share of the (up to) `window` trials ending there."""
  clean = (np.asarray(outcomes) == CLEAN).astype(float)
  n = np.minimum(np.arange(1, len(clean) + 1), window)
  return np.convolve(clean, np.ones(window))[:len(clean)] / n


def trials_to_rate(outcomes, rate=0.9, window=WINDOW):
  """Trials until the clean share of the last `window` trials first reaches `rate`
  (counting the trial where it does; a full window is needed), or None."""
  if len(outcomes) < window:
    return None
  reached = np.flatnonzero(moving_clean(outcomes, window)[window - 1:] >= rate - 1e-12)
  return int(reached[0]) + window if reached.size else None


def moving_signal_count(deltas, window=WINDOW):
  """At each trial, the learning signals (δ ≠ 0) in the `window` trials ending there."""
  signals = (np.asarray(deltas) != 0).astype(float)
  return np.convolve(signals, np.ones(window))[:len(signals)]
