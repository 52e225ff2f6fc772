r"""Where the memory puts the bar when RF's reflex begins, and when a hind leg nears it.

From a trained `crossing` controller's state (by default the committed four-leg
report's first `cross_random_psl_n6` learner), runs `--trials` trials of
`cross_random_psl_n6` at each of `--heights` and, at the control step where RF's
reflex commits the bar to the memory, compares the memory's gap (the remembered near
face minus RF's odometric toe) with the simulator's (`task.gap`). Prints per height
the medians of both, the error's median and quartiles, the share of bars committed
from a sighting, and the remembered height.

A second table, at the first control step on which a hind toe is within
`HIND_NEAR` of the bar (the simulator's): the memory's error in that leg's gap and
its parts, medians and quartiles, mm. The odometry's drift is its travel since the
commit minus the trunk's; the toe's error is the error in the toe's x relative to the
trunk, from the leg's readings in the trunk frame, against the simulator's along the
floor's x. Then the trunk's yaw (the simulator's), the heading keeper's ψ, and the
share of these steps on which a fore paw's front touches the bar.

A third table, per trailing leg (LF, LH, RH), at the first loaded step of its last
stance that begins within `STANCE_NEAR` of the bar (where the planner measures its
gap): the memory's error in that gap, and its parts: the bar's (the remembered near
face against the simulator's, in the odometry's frame now) and the toe's (as above).
The report's `legs.parquet` has the gap the planner used for the high swing
(`memory_gap_m`) and the simulator's where the paw left the floor (`gap_at_swing_m`).

  python benchmarks/memory_error.py [--heights=0.01,0.015] [--trials=15] [--seed=50] \
      [--state=PATH] [--crossing_params=heading_frame=true]

`--crossing_params` (`CrossingParams` overrides, name=value,...) runs the state's
learner under other trailing-leg parameters (its arrays taken as they are).
"""

import os

import numpy as np
from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.common import constants as names
from stepover_suite.common import overrides
from stepover_suite.controllers import learning
from stepover_suite.controllers import params as params_lib
from stepover_suite.controllers import trailing as trailing_lib
from stepover_suite.studies import four_legs

HIND_NEAR = 0.06   # m: a hind toe this near the bar's near face (the second table)
STANCE_NEAR = 0.12  # m: a stance that begins this near the bar (the third table)
_FORE_NEAR = 0.03  # m: a fore toe this near the bar's near face touches it (front)
_FORE = tuple(names.LEGS.index(leg) for leg in names.FORE_LEGS)
_HIND = tuple(k for k in range(len(names.LEGS)) if k not in _FORE)

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_DEFAULT_STATE = os.path.join(_ROOT, "docs", "results", "four_legs",
                              "cross_random_psl_n6", "states", "repeat_00000.npz")
_HEIGHTS = flags.DEFINE_list("heights", ["0.01", "0.015"], "Bar heights, m.")
_TRIALS = flags.DEFINE_integer("trials", 15, "Trials per height.", lower_bound=1)
_SEED = flags.DEFINE_integer("seed", 50, "Task seed (50-59: tuning).", lower_bound=0)
_STATE = flags.DEFINE_string("state", _DEFAULT_STATE, "A trained crossing "
                             "controller's state (.npz).")
_CROSSING = flags.DEFINE_list("crossing_params", [], "CrossingParams overrides, "
                              "name=value (default: the state's own).")


def run(height, trials, seed, state, crossing_params=None):
  """Per trial: the row at RF's commit (simulator's gap, memory's gap, sighted,
  remembered height, m), the row at the hind approach (the memory's error in the
  hind toe's gap, the odometry's drift, the toe's error, m; the trunk's yaw, ψ, rad;
  a fore paw's front on the bar) and per trailing leg the row at its last stance
  near the bar (the memory's error in its gap, the bar's, the toe's, m), each NaN if
  it did not happen."""
  env = suite.load("stepover", "cross_random_psl_n6", task_kwargs={
      "random": seed, "num_trials": trials + 1,
      "base_distance": four_legs.BASE_DISTANCE, "obstacle_height": height})
  ctrl = controllers.make("crossing", env, crossing_params=crossing_params)
  ctrl.reset_learning()
  ctrl.load_state_dict(learning.read_state(state), state,
                       check_crossing_params=crossing_params is None)
  env.reset()   # the schedule's opening walk: skipped, the learner is trained
  walker, odometry, memory = env.task.walker, ctrl.odometry, ctrl.memory
  trailing = ctrl.trailing
  commits, hinds, stances = [], [], []
  for _ in range(trials):
    ts = env.reset()
    ctrl.begin_trial()
    physics = env.physics
    bar = float(env.task.arena.obstacles[0]["x"])
    commit = hind = None
    measured = {leg: False for leg in trailing_lib.TRAILING}
    last = {}
    while not ts.last():   # each trial to its end: the learner's as in a run
      ts = env.step(ctrl.step(ts))
      if commit is not None:
        for leg in trailing_lib.TRAILING:
          now = trailing.measured(leg)
          if now and not measured[leg]:   # the stance's first loaded step
            toe_x = walker.toe_x(physics, leg)
            if 0 < bar - toe_x < STANCE_NEAR:
              trunk_x = float(walker.trunk_position(physics)[0])
              toe_error = _toe_error(odometry, leg, toe_x, trunk_x)
              last[leg] = (memory.bars[0] - odometry.toe_world(leg) - (bar - toe_x),
                           memory.bars[0] - (bar + odometry.x - trunk_x), toe_error)
          measured[leg] = now
      if hind is not None:
        continue
      if commit is None and memory.stepped and memory.stepped[0]:
        toe = odometry.toe_world(names.RIGHT_FORE_INDEX)
        commit = (env.task.gap(physics), memory.bars[0] - toe, ctrl.trailing.sighted,
                  memory.heights[0])
        start = (odometry.x, float(walker.trunk_position(physics)[0]))
      if commit is None:
        continue
      for leg in _HIND:
        toe_x = walker.toe_x(physics, leg)
        if bar - toe_x < HIND_NEAR:
          trunk_x = float(walker.trunk_position(physics)[0])
          gap = memory.bars[0] - odometry.toe_world(leg)
          drift = (odometry.x - start[0]) - (trunk_x - start[1])
          toe_error = _toe_error(odometry, leg, toe_x, trunk_x)
          yaw = walker.trunk_yaw(physics)
          fore = ts.observation[names.OBS_PAW_FORE_TOUCH]
          blocked = any(fore[f] > 0 and abs(walker.toe_x(physics, f) - bar) < _FORE_NEAR
                        for f in _FORE)
          hind = (gap - (bar - toe_x), drift, toe_error, yaw, ctrl.heading.psi, blocked)
          break
    nan = float("nan")
    commits.append(commit or (nan,) * 4)
    hinds.append(hind or (nan,) * 6)
    stances.append([last.get(leg, (nan,) * 3) for leg in trailing_lib.TRAILING])
  return (np.array(commits, dtype=float), np.array(hinds, dtype=float),
          np.array(stances, dtype=float).reshape(-1, len(trailing_lib.TRAILING), 3))


def _toe_error(odometry, leg, toe_x, trunk_x):
  """The error in toe `leg`'s x relative to the trunk: the odometry's (its frame)
  against the simulator's toe and trunk x `toe_x`, `trunk_x` (m)."""
  return (odometry.toe_world(leg) - odometry.x) - (toe_x - trunk_x)


def _median_quartiles(values):
  v = values[np.isfinite(values)]
  return (f"{np.median(v):6.1f} ({np.percentile(v, 25):.1f} to "
          f"{np.percentile(v, 75):.1f})")


def main(argv):
  del argv
  try:
    heights = [float(h) for h in _HEIGHTS.value]
  except ValueError:
    raise app.UsageError(f"--heights takes bar heights in m, got "
                         f"{','.join(_HEIGHTS.value)!r}.") from None
  if not all(h > 0 for h in heights):
    raise app.UsageError(f"--heights takes bar heights in m > 0, got {heights}.")
  try:
    crossing = (overrides.dataclass_from_text(params_lib.CrossingParams,
                                              _CROSSING.value, "--crossing_params")
                if _CROSSING.value else None)
  except ValueError as e:
    raise app.UsageError(str(e)) from None
  results = {h: run(h, _TRIALS.value, _SEED.value, _STATE.value, crossing)
             for h in heights}
  print("At RF's commit:")
  print("height   n   simulator's gap   memory's gap   error (quartiles)        "
        "sighted   remembered height")
  for h, r in _happened(results, 0, "no reflex committed a bar"):
    err = 1000 * (r[:, 1] - r[:, 0])
    print(f"{100 * h:5.2g} cm {len(r):3d}   {1000 * np.median(r[:, 0]):8.1f} mm"
          f"   {1000 * np.median(r[:, 1]):9.1f} mm   {np.median(err):5.1f} mm "
          f"({np.percentile(err, 25):.1f} to {np.percentile(err, 75):.1f})"
          f"   {100 * r[:, 2].mean():5.0f}%   {1000 * np.nanmedian(r[:, 3]):8.1f} mm")
  print(f"\nAt the first hind toe within {100 * HIND_NEAR:g} cm of the bar (mm; deg):")
  print("height   n   memory's error          odometry's drift        toe's error"
        "             trunk's yaw             heading's psi          fore paw at the bar")
  for h, r in _happened(results, 1, "no hind toe neared a committed bar"):
    cells = [_median_quartiles(1000 * r[:, k]) for k in range(3)]
    cells += [_median_quartiles(np.degrees(r[:, k])) for k in (3, 4)]
    print(f"{100 * h:5.2g} cm {len(r):3d}   " + "   ".join(f"{c:21s}" for c in cells)
          + f"   {100 * r[:, 5].mean():4.0f}%")
  print(f"\nAt each trailing leg's last stance within {100 * STANCE_NEAR:g} cm of the bar, "
        "its first loaded step (mm):")
  print("height   leg   n   memory's error          bar's error             toe's error")
  for h, (_, _, r) in results.items():
    for k, leg in enumerate(trailing_lib.TRAILING):
      rows = r[:, k][np.isfinite(r[:, k, 0])]
      if len(rows):
        cells = [_median_quartiles(1000 * rows[:, c]) for c in range(3)]
        print(f"{100 * h:5.2g} cm  {names.LEGS[leg]}  {len(rows):3d}   "
              + "   ".join(f"{c:21s}" for c in cells))


def _happened(results, table, none):
  """(height, the rows of `run`'s table `table` whose event happened) per height; for
  a height with none, prints a row saying `none`."""
  for h, tables in results.items():
    r = tables[table]
    r = r[np.isfinite(r[:, 0])]
    if len(r):
      yield h, r
    else:
      print(f"{100 * h:5.2g} cm   0   ({none})")


if __name__ == "__main__":
  app.run(main)
