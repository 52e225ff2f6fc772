"""Trials per second of batch runs with 1 and with 2 workers (its target below).

Runs the same small batch (`--task`, `--repeats` repeats of `--trials` trials each)
with `--workers=1` and `--workers=2` (process executor) into temporary directories and
prints trials per second and the speed-up, then what the paper-scale `reproduce` would
take at the 2-worker rate (its trial count below). The batch rate includes each
repeat's start-up (processes, model compilation, the nominal-stride walk), which a
500-trial repeat amortises: the steady-state figure uses the trials' own wall times.

  python benchmarks/batch_throughput.py [--task=random_psl_n6] [--repeats=4] \
      [--trials=10] [--base_distance=2.0]
"""



import os
import tempfile
import time

from absl import app
from absl import flags

from stepover_suite.runner import batch
from stepover_suite.runner import spec as spec_lib

_TASK = flags.DEFINE_string("task", "random_psl_n6", "Task.")
_REPEATS = flags.DEFINE_integer("repeats", 4, "Repeats per batch.")
_TRIALS = flags.DEFINE_integer("trials", 10, "num_trials per repeat.")
_BASE = flags.DEFINE_float("base_distance", None, "The tasks' base_distance, m "
                           "(default: 2 m, the paper's).")

# Trials of the paper-scale reproduce (5 repeats): schedules with their opening walks.
PAPER_TRIALS = 5 * (11 + 3 * 46 + 121 + 6 * 501 + 2 * 501)


def _rate(workers):
  with tempfile.TemporaryDirectory() as tmp:
    spec = spec_lib.BatchSpec(_TASK.value, "learning", _REPEATS.value, _TRIALS.value, seed=0,
                           base_distance=_BASE.value)
    start = time.perf_counter()
    trials = batch.run_batch(spec, os.path.join(tmp, "run"), workers=workers)
    elapsed = time.perf_counter() - start
    # Steady state: obstacle trials only (the opening walk is one per repeat).
    per_trial = trials.loc[trials["obstacle_height_m"] > 0, "wall_time_s"].mean()
    return len(trials) / elapsed, per_trial


def main(argv):
  del argv
  one, one_trial = _rate(1)
  two, two_trial = _rate(2)
  base = _BASE.value or 2.0
  print(f"{_TASK.value}: {_REPEATS.value} repeats x ({_TRIALS.value} + 1) trials, base "
        f"distance {base:g} m")
  print(f"  1 worker : {one:.2f} trials/s; a trial takes {one_trial:.2f} s")
  print(f"  2 workers: {two:.2f} trials/s (speed-up {two / one:.2f}x); a trial takes "
        f"{two_trial:.2f} s in each worker")
  print(f"  paper-scale reproduce: {PAPER_TRIALS} trials -> "
        f"{PAPER_TRIALS / two / 60:.0f} min at the 2-worker batch rate, "
        f"{PAPER_TRIALS * two_trial / 2 / 60:.0f} min at its steady state "
        "(target < 90 min)")


if __name__ == "__main__":
  app.run(main)
