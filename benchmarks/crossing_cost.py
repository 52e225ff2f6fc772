"""Cost of a four-leg learning trial against a one-leg one, per simulated second.

Runs, in this process and interleaved (the machines are shared: a ratio measured in
one run is what counts), `--trials` learning trials of the one-leg `random_psl_n6`
(controller `learning`) and of each four-leg task (controller `crossing`), after each
one's opening walk, and prints the wall time per simulated second of each and the
ratio to the one-leg task. The target: ≤ 1.2.

  python benchmarks/crossing_cost.py [--trials=20] [--seed=50] [--rounds=2]
"""

from stepover_suite import rendering

rendering.quiet_default()   # before dm_control is imported: no display, no GL warnings

# pylint: disable=g-import-not-at-top,wrong-import-position
import time

from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite

_TRIALS = flags.DEFINE_integer("trials", 20, "Learning trials per task and round.")
_SEED = flags.DEFINE_integer("seed", 50, "Task seed.")
_ROUNDS = flags.DEFINE_integer("rounds", 2, "Interleaved rounds.")
_BASE = 1.0355   # m: the reproduce's start distance
TASKS = (("random_psl_n6", "learning"), ("cross_random_psl_n6", "crossing"),
         ("cross_random_psl_n10000", "crossing"), ("course", "crossing"),
         ("memory_removed", "crossing"))


def measure(task, controller, trials, seed):
  """(wall s, simulated s) of `trials` learning trials after the opening walk."""
  env = suite.load("stepover", task, task_kwargs={
      "random": seed, "num_trials": trials, "base_distance": _BASE})
  ctrl = controllers.make(controller, env)
  wall = sim = 0.0
  for k in range(trials + 1):
    if env.task.next_trial.reset_learner:
      ctrl.reset_learning()
    ts = env.reset()
    ctrl.begin_trial()
    start = time.perf_counter()
    while not ts.last():
      ts = env.step(ctrl.step(ts))
    if k:   # the opening walk is not a learning trial
      wall += time.perf_counter() - start
      sim += env.task.trial_record()["sim_time_s"]
  return wall, sim


def main(argv):
  del argv
  totals = {task: [0.0, 0.0] for task, _ in TASKS}
  measure("cross_single_ap", "crossing", 1, _SEED.value)   # compile the kernels first
  for _ in range(_ROUNDS.value):
    for task, controller in TASKS:
      wall, sim = measure(task, controller, _TRIALS.value, _SEED.value)
      totals[task][0] += wall
      totals[task][1] += sim
  base = totals["random_psl_n6"][0] / totals["random_psl_n6"][1]
  print(f"{'task':26s} {'controller':10s} {'sim s':>8s} {'ms/sim s':>9s} {'ratio':>6s}")
  for task, controller in TASKS:
    wall, sim = totals[task]
    cost = wall / sim
    print(f"{task:26s} {controller:10s} {sim:8.1f} {1000 * cost:9.2f} {cost / base:6.2f}")
  worst = max(totals[t][0] / totals[t][1] for t, _ in TASKS[1:]) / base
  print(f"worst four-leg ratio {worst:.2f} (target <= 1.2): "
        f"{'PASS' if worst <= 1.2 else 'FAIL'}")


if __name__ == "__main__":
  app.run(main)
