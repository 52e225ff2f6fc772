"""Cost of a trial off flat ground against one on the plane, per simulated second.

Runs, in this process and interleaved trial by trial (a ratio measured in one run is
what counts on a shared machine), rounds of `--trials` learning trials of each
condition below, each condition's learner going on through its schedule, and prints
the wall time per simulated second and its ratio to its flat twin's: the median of the
rounds' ratios (the target, ≤ 1.3 on a heightfield) and the ratio over all rounds.

  python benchmarks/terrain_cost.py [--trials=3] [--seed=50] [--rounds=6]
      [--only=rough_1mm,slope_+5deg]

Conditions: every condition of the terrain study (`studies/terrain.py`: each
roughness, slope and sensor fault, and the varied bars) with the learning controller,
and the four-leg controller on `cross_random_psl_n6` at the study's roughness levels.
"""

import time

import numpy as np
from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.runner import spec as spec_lib
from stepover_suite.studies import terrain as terrain_study
from stepover_suite.studies import reproduce

_TRIALS = flags.DEFINE_integer("trials", 3, "Learning trials per condition and round.")
_SEED = flags.DEFINE_integer("seed", 50, "Task seed.")
_ROUNDS = flags.DEFINE_integer("rounds", 6, "Interleaved rounds (the ratio is their "
                               "median: the machines are shared).")
_ONLY = flags.DEFINE_list("only", None, "Only these conditions (and their flat twins); "
                          "default: all.")
_BASE = reproduce.default_base_distance()   # m: the reproduce's start



def conditions():
  """(name, task, controller, task options text, flat twin) of every condition of the
  terrain study (`studies/terrain.py`), the flat ones with no twin."""
  out = []
  for c in terrain_study.conditions():
    out.append((c.name, c.task, "learning", c.task_options,
                None if c.name == "flat" else "flat"))
  out.append(("cross_flat", "cross_random_psl_n6", "crossing", None, None))
  for r in terrain_study.FOUR_LEG_ROUGHNESS:
    out.append((f"cross_rough_{1000 * r:g}mm", "cross_random_psl_n6", "crossing",
                f"terrain.roughness_m={r:g}", "cross_flat"))
  return tuple(out)


class Runner:
  """One condition's environment and learner, run on through its schedule."""

  def __init__(self, task, controller, options, seed, trials):
    kwargs = {"random": seed, "num_trials": trials, "base_distance": _BASE,
              **spec_lib.task_kwargs(task, options)}
    self.env = suite.load("stepover", task, task_kwargs=kwargs)
    self.ctrl = controllers.make(controller, self.env)

  def trial(self):
    """(wall s, simulated s) of the schedule's next trial (the opening walk too)."""
    env, ctrl = self.env, self.ctrl
    if env.task.next_trial.reset_learner:
      ctrl.reset_learning()
    start = time.perf_counter()
    ts = env.reset()   # the reset draws the ground: part of the cost
    ctrl.begin_trial()
    while not ts.last():
      ts = env.step(ctrl.step(ts))
    return time.perf_counter() - start, env.task.trial_record()["sim_time_s"]


def main(argv):
  del argv
  total = _ROUNDS.value * _TRIALS.value + 1
  conds = conditions()
  if _ONLY.value:
    known = {c[0] for c in conds}
    unknown = set(_ONLY.value) - known
    if unknown:
      raise app.UsageError(f"--only: unknown conditions {sorted(unknown)}; allowed: "
                           f"{sorted(known)}.")
    keep = set(_ONLY.value) | {c[4] for c in conds if c[0] in _ONLY.value}
    conds = tuple(c for c in conds if c[0] in keep)
  runners = {c[0]: Runner(*c[1:4], _SEED.value, total) for c in conds}
  for runner in runners.values():
    runner.trial()   # the opening walks (and the kernels' compilation)
  costs = {c[0]: [] for c in conds}
  walls = {c[0]: 0.0 for c in conds}
  sims = {c[0]: 0.0 for c in conds}
  for _ in range(_ROUNDS.value):
    wall = {c[0]: 0.0 for c in conds}
    sim = {c[0]: 0.0 for c in conds}
    for _ in range(_TRIALS.value):
      for name in runners:
        w, t = runners[name].trial()
        wall[name], sim[name] = wall[name] + w, sim[name] + t
    for name in runners:
      costs[name].append(1000 * wall[name] / sim[name])
      walls[name], sims[name] = walls[name] + wall[name], sims[name] + sim[name]
  print(f"{'condition':20s} {'task':22s} {'sim s':>7s} {'ms/sim s':>9s} "
        f"{'ratio to flat (median of rounds)':>34s} {'all rounds':>10s}")
  worst = 0.0
  for name, task, _, options, twin in conds:
    c = np.array(costs[name])
    if twin is None:
      print(f"{name:20s} {task:22s} {sims[name]:7.1f} {np.median(c):9.2f}")
      continue
    ratios = c / np.array(costs[twin])
    overall = (walls[name] / sims[name]) / (walls[twin] / sims[twin])
    if options and "roughness_m" in options:
      worst = max(worst, float(np.median(ratios)))
    print(f"{name:20s} {task:22s} {sims[name]:7.1f} {np.median(c):9.2f} "
          f"{np.median(ratios):14.2f} (rounds {ratios.min():.2f}-{ratios.max():.2f}) "
          f"{overall:10.2f}")
  print(f"worst heightfield ratio {worst:.2f} (target <= 1.3): "
        f"{'PASS' if worst <= 1.3 else 'FAIL'}")


if __name__ == "__main__":
  app.run(main)
