"""Cost of a trial off flat ground against one on the plane, per simulated second.

Runs, in this process and interleaved trial by trial (a ratio measured in one run is
what counts on a shared machine), rounds of `--trials` learning trials of each
condition below, each condition's learner going on through its schedule, and prints
the wall time per simulated second and its ratio to its flat twin's: the median of the
rounds' ratios (the target, ≤ 1.3 on a heightfield) and the ratio over all rounds.

  python benchmarks/terrain_cost.py [--trials=3] [--seed=50] [--rounds=6]

Conditions: every terrain the terrain study uses (roughness 1-8 mm, slopes ±2 and
±5°, sensor faults, varied bars) under `random_psl_n6`, and rough ground under
`cross_random_psl_n6` (the four-leg controller).
"""

import time

import numpy as np
from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite

_TRIALS = flags.DEFINE_integer("trials", 3, "Learning trials per condition and round.")
_SEED = flags.DEFINE_integer("seed", 50, "Task seed.")
_ROUNDS = flags.DEFINE_integer("rounds", 6, "Interleaved rounds (the ratio is their "
                               "median: the machines are shared).")
_BASE = 1.0355   # m: the reproduce's start distance

# (name, task, controller, terrain, sensor faults, flat twin)
CONDITIONS = (
    ("flat", "random_psl_n6", "learning", None, None, None),
    ("rough 1 mm", "random_psl_n6", "learning", {"roughness_m": 0.001}, None, "flat"),
    ("rough 3 mm", "random_psl_n6", "learning", {"roughness_m": 0.003}, None, "flat"),
    ("rough 8 mm", "random_psl_n6", "learning", {"roughness_m": 0.008}, None, "flat"),
    ("slope +5", "random_psl_n6", "learning", {"slope_deg": 5.0}, None, "flat"),
    ("slope -5", "random_psl_n6", "learning", {"slope_deg": -5.0}, None, "flat"),
    ("faults", "random_psl_n6", "learning", None,
     {"gain_sd": 0.05, "offset_m": 0.005, "drift_m": 0.005}, "flat"),
    ("varied bars", "varied_bars", "learning", None, None, "flat"),
    ("cross flat", "cross_random_psl_n6", "crossing", None, None, None),
    ("cross rough 2 mm", "cross_random_psl_n6", "crossing", {"roughness_m": 0.002},
     None, "cross flat"),
)


class Runner:
  """One condition's environment and learner, run on through its schedule."""

  def __init__(self, task, controller, terrain, faults, seed, trials):
    kwargs = {"random": seed, "num_trials": trials, "base_distance": _BASE}
    if terrain is not None:
      kwargs["terrain"] = terrain
    if faults is not None:
      kwargs["sensor_faults"] = faults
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
  runners = {c[0]: Runner(*c[1:5], _SEED.value, total) for c in CONDITIONS}
  for runner in runners.values():
    runner.trial()   # the opening walks (and the kernels' compilation)
  costs = {c[0]: [] for c in CONDITIONS}
  walls = {c[0]: 0.0 for c in CONDITIONS}
  sims = {c[0]: 0.0 for c in CONDITIONS}
  for _ in range(_ROUNDS.value):
    wall = {c[0]: 0.0 for c in CONDITIONS}
    sim = {c[0]: 0.0 for c in CONDITIONS}
    for _ in range(_TRIALS.value):
      for name in runners:
        w, t = runners[name].trial()
        wall[name], sim[name] = wall[name] + w, sim[name] + t
    for name in runners:
      costs[name].append(1000 * wall[name] / sim[name])
      walls[name], sims[name] = walls[name] + wall[name], sims[name] + sim[name]
  print(f"{'condition':18s} {'task':22s} {'sim s':>7s} {'ms/sim s':>9s} "
        f"{'ratio to flat (median of rounds)':>34s} {'all rounds':>10s}")
  worst = 0.0
  for name, task, _, terrain, _, twin in CONDITIONS:
    c = np.array(costs[name])
    if twin is None:
      print(f"{name:18s} {task:22s} {sims[name]:7.1f} {np.median(c):9.2f}")
      continue
    ratios = c / np.array(costs[twin])
    overall = (walls[name] / sims[name]) / (walls[twin] / sims[twin])
    if terrain and terrain.get("roughness_m"):
      worst = max(worst, float(np.median(ratios)))
    print(f"{name:18s} {task:22s} {sims[name]:7.1f} {np.median(c):9.2f} "
          f"{np.median(ratios):14.2f} (rounds {ratios.min():.2f}-{ratios.max():.2f}) "
          f"{overall:10.2f}")
  print(f"worst heightfield ratio {worst:.2f} (target <= 1.3): "
        f"{'PASS' if worst <= 1.3 else 'FAIL'}")


if __name__ == "__main__":
  app.run(main)
