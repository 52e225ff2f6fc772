"""Cost of a four-leg learning trial against a one-leg one, per simulated second.

Runs, in this process and interleaved (the machines are shared: a ratio measured in
one run is what counts), rounds of `--trials` learning trials of the one-leg
`random_psl_n6` (controller `learning`) and of each four-leg task (controller
`crossing`), each task's learner going on through its schedule from round to round,
and prints the wall time per simulated second of each and its ratio to the one-leg
task's in the same round (median over rounds). The target: ≤ 1.2.

  python benchmarks/crossing_cost.py [--trials=4] [--seed=50] [--rounds=8]
"""

from stepover_suite import rendering

rendering.quiet_default()   # before dm_control is imported: no display, no GL warnings

# pylint: disable=g-import-not-at-top,wrong-import-position
import time

import numpy as np
from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite

_TRIALS = flags.DEFINE_integer("trials", 4, "Learning trials per task and round.")
_SEED = flags.DEFINE_integer("seed", 50, "Task seed.")
_ROUNDS = flags.DEFINE_integer("rounds", 8, "Interleaved rounds (the ratio is their "
                               "median: the machines are shared).")
_BASE = 1.0355   # m: the reproduce's start distance
TASKS = (("random_psl_n6", "learning"), ("cross_random_psl_n6", "crossing"),
         ("cross_random_psl_n10000", "crossing"), ("course", "crossing"),
         ("memory_removed", "crossing"))


class Runner:
  """One task's environment and learner, run on through its schedule."""

  def __init__(self, task, controller, seed, trials):
    self.env = suite.load("stepover", task, task_kwargs={
        "random": seed, "num_trials": trials, "base_distance": _BASE})
    self.ctrl = controllers.make(controller, self.env)

  def trial(self):
    """(wall s, simulated s) of the schedule's next trial (the opening walk: None)."""
    env, ctrl = self.env, self.ctrl
    opening = env.task.next_trial.reset_learner
    if opening:
      ctrl.reset_learning()
    ts = env.reset()
    ctrl.begin_trial()
    start = time.perf_counter()
    while not ts.last():
      ts = env.step(ctrl.step(ts))
    wall = time.perf_counter() - start
    return None if opening else (wall, env.task.trial_record()["sim_time_s"])


def main(argv):
  del argv
  total = _ROUNDS.value * _TRIALS.value
  runners = {task: Runner(task, c, _SEED.value, total) for task, c in TASKS}
  for runner in runners.values():
    runner.trial()   # the opening walks (and the kernels' compilation)
  costs = {task: [] for task, _ in TASKS}   # ms per simulated s, per round
  sims = {task: 0.0 for task, _ in TASKS}
  for _ in range(_ROUNDS.value):
    for task, _ in TASKS:
      wall = sim = 0.0
      for _ in range(_TRIALS.value):
        w, t = runners[task].trial()
        wall, sim = wall + w, sim + t
      costs[task].append(1000 * wall / sim)
      sims[task] += sim
  base = np.array(costs["random_psl_n6"])
  print(f"{'task':26s} {'controller':10s} {'sim s':>8s} {'ms/sim s':>9s} "
        f"{'ratio (median of rounds)':>25s}")
  worst = 0.0
  for task, controller in TASKS:
    c = np.array(costs[task])
    ratios = c / base
    worst = max(worst, float(np.median(ratios))) if task != "random_psl_n6" else worst
    print(f"{task:26s} {controller:10s} {sims[task]:8.1f} {np.median(c):9.2f} "
          f"{np.median(ratios):8.2f} (rounds {ratios.min():.2f}-{ratios.max():.2f})")
  print(f"worst four-leg ratio {worst:.2f} (target <= 1.2): "
        f"{'PASS' if worst <= 1.2 else 'FAIL'}")


if __name__ == "__main__":
  app.run(main)
