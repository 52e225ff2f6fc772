"""Progress of a batch run on stderr: trials done, clean rate, time left.

Workers append one JSON record per finished trial to their repeat's progress file
(`note`); `Progress` reads them (and the tables of finished repeats) every few seconds.
The time left weighs the trials still to run by what trials have cost so far, filmed
ones apart: a filmed trial costs tens of times an unfilmed one (software rendering;
`benchmarks/video_cost.py`), so filmed trials are weighed by what the first one cost.
"""

import json
import sys
import time

import numpy as np

from stepover_suite.common import records


def note(path, record=None):
  """Appends a record (a dict) as a JSON line to a repeat's progress file, or empties
  it (`record` None) when the repeat starts. Best effort: a cluster worker may not see
  the run's directory; progress is then reported per repeat only."""
  if not path:
    return
  try:
    with open(path, "w" if record is None else "a") as f:
      if record is not None:
        f.write(json.dumps(record) + "\n")
  except OSError:
    pass


def read(path):
  """The complete records of a progress file (a partial last line is skipped)."""
  try:
    with open(path) as f:
      lines = f.read().split("\n")
  except OSError:
    return []
  out = []
  for line in lines:
    try:
      record = json.loads(line)
    except ValueError:
      continue
    if isinstance(record, dict) and "outcome" in record:
      out.append(record)
  return out


class Progress:
  """Trials done, clean rate so far and time left, printed to stderr."""

  def __init__(self, repeats, progress_path, interval=10.0, stream=sys.stderr):
    """Args:
      repeats: {key: (number of trials, set of filmed trial indices)} of the repeats
        this invocation runs (on --resume, the missing ones).
      progress_path: key -> the repeat's progress file.
      interval: s between lines.
      stream: where the lines go.
    """
    self._repeats, self._path = dict(repeats), progress_path
    self._interval, self._stream = interval, stream
    self._start = time.time()
    self._finished = {}   # key -> that repeat's records
    self._last_print = 0.0
    self._last_done = -1

  def finish(self, key, trials):
    """A repeat is written: its trials table replaces its progress file."""
    self._finished[key] = [{"trial": int(t), "outcome": o, "wall_s": float(w)}
                           for t, o, w in zip(trials["trial"], trials["outcome"],
                                              trials["wall_time_s"])]
    self.poll(force=True)

  def _records(self, key):
    return self._finished[key] if key in self._finished else read(self._path(key))

  def poll(self, force=False):
    now = time.time()
    if not force and now - self._last_print < self._interval:
      return
    done = {key: self._records(key) for key in self._repeats}
    n_done = sum(len(r) for r in done.values())
    if n_done == self._last_done and not force:
      return
    self._last_print, self._last_done = now, n_done
    self._stream.write(self.line(done, now) + "\n")
    self._stream.flush()

  def line(self, done, now):
    """The progress line for `done` = {key: records of its finished trials}."""
    total = sum(n for n, _ in self._repeats.values())
    n_done = sum(len(r) for r in done.values())
    outcomes = [r["outcome"] for rs in done.values() for r in rs]
    obstacle = sum(o != records.Outcome.NONE.value for o in outcomes)
    clean = sum(o == records.Outcome.CLEAN.value for o in outcomes)
    rate = (f"clean {100.0 * clean / obstacle:.1f}% of {obstacle} obstacle trials"
            if obstacle else "no obstacle trials yet")
    return (f"[stepover run] {n_done}/{total} trials of this start "
            f"({len(self._finished)}/{len(self._repeats)} repeats written), {rate}, "
            f"{self._time_left(done, now - self._start)}")

  def _time_left(self, done, elapsed):
    walls = {True: [], False: []}
    for key, rs in done.items():
      filmed = self._repeats[key][1]
      for r in rs:
        if "wall_s" in r:
          walls[r["trial"] in filmed].append(r["wall_s"])
    if not walls[False] and not walls[True]:
      return "time left: after the first trials"
    plain = float(np.mean(walls[False] or walls[True]))
    film = float(np.mean(walls[True])) if walls[True] else None
    left_plain = left_film = 0
    for key, (n, filmed) in self._repeats.items():
      seen = {r["trial"] for r in done[key]}
      todo = [k for k in range(n) if k not in seen]
      left_film += sum(k in filmed for k in todo)
      left_plain += sum(k not in filmed for k in todo)
    done_work = sum(walls[False]) + sum(walls[True])
    work = left_plain * plain + left_film * (film if film is not None else plain)
    text = f"~{elapsed * work / done_work / 60:.1f} min left"
    if left_film:
      text += (f" (filming {left_film} trials)" if film is not None
               else f" (+ filming {left_film} trials, not yet timed)")
    return text
