r"""Where the memory puts the bar when RF's reflex begins, at each bar height.

From a trained `crossing` controller's state (by default the committed four-leg
report's first `cross_random_psl_n6` learner), runs `--trials` trials of
`cross_random_psl_n6` at each of `--heights` and, at the control step where RF's
reflex commits the bar to the memory, compares the memory's gap (the remembered near
face minus RF's odometric toe) with the simulator's (`task.gap`). Prints per height
the medians of both, the error's median and quartiles, the share of bars committed
from a sighting, and the remembered height. The hind legs' error at their high
swings is in the report's `legs.parquet` (`memory_gap_m` against `gap_at_swing_m`).

  python benchmarks/memory_error.py [--heights=0.01,0.015] [--trials=15] [--seed=50] \
      [--state=PATH]
"""

import os

import numpy as np
from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.common import constants as names
from stepover_suite.studies import four_legs

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_DEFAULT_STATE = os.path.join(_ROOT, "docs", "results", "four_legs",
                              "cross_random_psl_n6", "states", "repeat_00000.npz")
_HEIGHTS = flags.DEFINE_list("heights", ["0.01", "0.015"], "Bar heights, m.")
_TRIALS = flags.DEFINE_integer("trials", 15, "Trials per height.", lower_bound=1)
_SEED = flags.DEFINE_integer("seed", 50, "Task seed (50-59: tuning).", lower_bound=0)
_STATE = flags.DEFINE_string("state", _DEFAULT_STATE, "A trained crossing "
                             "controller's state (.npz).")


def at_commit(height, trials, seed, state):
  """Per trial whose RF reflex committed a bar: (simulator's gap, memory's gap,
  sighted, remembered height), m."""
  env = suite.load("stepover", "cross_random_psl_n6", task_kwargs={
      "random": seed, "num_trials": trials + 1,
      "base_distance": four_legs.BASE_DISTANCE, "obstacle_height": height})
  ctrl = controllers.make("crossing", env)
  ctrl.reset_learning()
  ctrl.load(state)
  env.reset()   # the schedule's opening walk: skipped, the learner is trained
  rows = []
  for _ in range(trials):
    ts = env.reset()
    ctrl.begin_trial()
    committed = False
    while not ts.last():
      ts = env.step(ctrl.step(ts))
      memory = ctrl.memory
      if not committed and memory.stepped and memory.stepped[0]:
        committed = True
        toe = ctrl.odometry.toe_world(names.RIGHT_FORE_INDEX)
        rows.append((env.task.gap(env.physics), memory.bars[0] - toe,
                     ctrl.trailing.sighted, memory.heights[0]))
  return np.array(rows, dtype=float).reshape(-1, 4)


def main(argv):
  del argv
  try:
    heights = [float(h) for h in _HEIGHTS.value]
  except ValueError:
    raise app.UsageError(f"--heights takes bar heights in m, got "
                         f"{','.join(_HEIGHTS.value)!r}.") from None
  if not all(h > 0 for h in heights):
    raise app.UsageError(f"--heights takes bar heights in m > 0, got {heights}.")
  print("height   n   simulator's gap   memory's gap   error (quartiles)        "
        "sighted   remembered height")
  for h in heights:
    r = at_commit(h, _TRIALS.value, _SEED.value, _STATE.value)
    if not len(r):
      print(f"{100 * h:5.2g} cm   0   (no reflex committed a bar)")
      continue
    err = 1000 * (r[:, 1] - r[:, 0])
    print(f"{100 * h:5.2g} cm {len(r):3d}   {1000 * np.median(r[:, 0]):8.1f} mm"
          f"   {1000 * np.median(r[:, 1]):9.1f} mm   {np.median(err):5.1f} mm "
          f"({np.percentile(err, 25):.1f} to {np.percentile(err, 75):.1f})"
          f"   {100 * r[:, 2].mean():5.0f}%   {1000 * np.nanmedian(r[:, 3]):8.1f} mm")


if __name__ == "__main__":
  app.run(main)
