"""Memory over a long run in one process: RSS must stay flat after the first trials.

Runs `--trials` trials of `--task` (default: random_psl_n6, 500 obstacle trials) with
the `learning` controller in this process through `experiment.run_trials`, as a batch
worker does, and prints the resident set size (RSS, from /proc/self/status) every 50
trials, then the growth from trial 50 to the end. Target: ≤ 5%.

  python benchmarks/soak.py [--task=random_psl_n6] [--trials=500] [--seed=0]
"""



import time

from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite.runner import experiment
from stepover_suite import suite

_TASK = flags.DEFINE_string("task", "random_psl_n6", "Task.")
_TRIALS = flags.DEFINE_integer("trials", 500, "Obstacle trials (the task's num_trials).")
_SEED = flags.DEFINE_integer("seed", 0, "Seed.")
_EVERY = 50


def rss_mib():
  with open("/proc/self/status") as f:
    for line in f:
      if line.startswith("VmRSS:"):
        return int(line.split()[1]) / 1024.0
  raise RuntimeError("no VmRSS in /proc/self/status")


def main(argv):
  del argv
  env = suite.load("stepover", _TASK.value, task_kwargs={"random": _SEED.value,
                                                        "num_trials": _TRIALS.value})
  ctrl = controllers.make("learning", env)
  marks = {}
  start = time.time()

  def note(row):
    k = row["trial"]
    if k % _EVERY == 0 and k:
      marks[k] = rss_mib()
      print(f"trial {k:4d}: RSS {marks[k]:7.1f} MiB  ({time.time() - start:5.0f} s)",
            flush=True)

  print(f"{_TASK.value}, {env.task.num_trials} trials, one process; RSS at start "
        f"{rss_mib():.1f} MiB", flush=True)
  experiment.run_trials(env, ctrl, task_name=_TASK.value, on_trial=note)
  end = rss_mib()
  growth = end / marks[_EVERY] - 1.0
  print(f"RSS growth from trial {_EVERY} to the end: {100 * growth:+.2f}% "
        f"({marks[_EVERY]:.1f} -> {end:.1f} MiB); target <= 5%: "
        f"{'PASS' if growth <= 0.05 else 'FAIL'}")


if __name__ == "__main__":
  app.run(main)
