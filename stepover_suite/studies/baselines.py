r"""The benchmark's reference table: four controllers on the same tasks.

  python -m stepover_suite.baselines --output_dir=runs/baselines [--workers=2]

Runs, on `TASKS` (single_ap, random_psl_n10000, gait_change, size_change), with the
reproduce's start distance (`reproduce.default_base_distance`, 1.036 m):
- `cpg` (no learning), `oracle` (the bar's exact distance plans the stride) and
  `learning` (the paper's learner): `--repeats` repeats of the task's schedule from
  root seed `--seed`, as `run` does (`TRIALS` trials each for the learner; the
  first `FIXED_TRIALS` for the two that do not learn);
- `ppo`: one training run per repeat (`studies.ppo_train`, seed
  `repeat_seeds(--seed, repeats)[r]`, `PPO_BUDGET` environment steps, one environment
  per run, two runs at a time on two workers), on the same schedule (cycled); then its
  final policy on `EVAL_TRIALS` trials of the schedule drawn from root seed
  `--eval_seed` + r, which no training run used.

Everything resumes: rerun the same command after a kill. Outputs under
`--output_dir`: `<controller>/<task>/` (batch runs: `trials.parquet`, `run.json`),
`ppo/<task>/seed<r>/train/` (`episodes.parquet`, `final.zip`, ...) and
`ppo/<task>/seed<r>/eval/`. `analysis.baselines` turns them into the table, the
curves and BASELINES.md (`--write_to`, default `docs/results/baselines`).
"""

import concurrent.futures
import dataclasses
import os
import shutil
import sys
import time

import numpy as np
import pandas as pd

from stepover_suite.analysis import baselines as analysis
from stepover_suite.common import files
from stepover_suite.common import metrics
from stepover_suite.runner import batch as batch_lib
from stepover_suite.runner import spec as spec_lib
from stepover_suite.studies import ppo_train
from stepover_suite.studies import reproduce

TASKS = ("single_ap", "random_psl_n10000", "gait_change", "size_change")
BATCH_CONTROLLERS = ("cpg", "oracle", "learning")
# Obstacle trials per repeat (gait_change and size_change: split 1:2:2 over their
# blocks, 60/120/120).
TRIALS = {"single_ap": 10, "random_psl_n10000": 300, "gait_change": 300,
          "size_change": 300}
# The controllers that do not learn (cpg, oracle) and PPO's evaluation: the first
# trials of the schedule (gait_change, size_change: 20/40/40).
FIXED_TRIALS = {"single_ap": 10, "random_psl_n10000": 100, "gait_change": 100,
                "size_change": 100}
EVAL_TRIALS = FIXED_TRIALS
# Environment steps (drive decisions) per PPO run: 96 rollouts of 2048, ≈ 730
# random_psl_n10000 trials.
PPO_BUDGET = 196608
CHECKPOINT_ROLLOUTS = 8
SEED = 2512        # the comparison's root seed (no earlier run used it)
# PPO's hyperparameter budget: these candidates (`PPOOptions` overrides), each trained
# on `TUNING_TASK` from `TUNING_REPEATS` seeds of root `TUNING_SEED` for
# `TUNING_BUDGET` steps and scored by the clean share of its last `TUNING_LAST`
# training trials (docs/decisions.md, "PPO on the drive").
PPO_CANDIDATES = (None, "learning_rate=0.001", "n_steps=512", "ent_coef=0.01",
                  "gamma=0.995,gae_lambda=0.98")
TUNING_TASK = "random_psl_n10000"
TUNING_SEED = 2511
TUNING_REPEATS = 2
TUNING_BUDGET = 49152
TUNING_LAST = 100
# The candidate the search chose (docs/decisions.md, "PPO on the drive").
PPO_CHOSEN = "learning_rate=0.001"
EVAL_SEED = 2612   # + r: the held-out schedules of PPO policy r


@dataclasses.dataclass(frozen=True)
class Plan:
  """What the comparison runs."""
  output_dir: str
  repeats: int = 5
  seed: int = SEED
  eval_seed: int = EVAL_SEED
  budget: int = PPO_BUDGET
  ppo: str = PPO_CHOSEN
  tasks: tuple = TASKS
  trials_scale: float = 1.0   # tests: fewer trials

  def trials(self, task, table=None):
    n = (table or TRIALS)[task]
    return max(1, int(round(n * self.trials_scale))) if n >= 100 else n

  def batches(self):
    base = reproduce.default_base_distance()
    return [(spec_lib.BatchSpec(task, controller, repeats=self.repeats,
                                trials=self.trials(task, None if controller == "learning"
                                                   else FIXED_TRIALS),
                                seed=self.seed, base_distance=base),
             os.path.join(self.output_dir, controller, task))
            for task in self.tasks for controller in BATCH_CONTROLLERS]

  def ppo_dir(self, task, repeat):
    return os.path.join(self.output_dir, "ppo", task, f"seed{repeat}")

  def trainings(self):
    seeds = spec_lib.repeat_seeds(self.seed, self.repeats)
    base = reproduce.default_base_distance()
    return [(ppo_train.TrainSpec(task, seed=seeds[r], budget=self.budget, n_envs=1,
                                 rollouts_per_checkpoint=CHECKPOINT_ROLLOUTS,
                                 trials=self.trials(task), base_distance=base,
                                 ppo=self.ppo),
             os.path.join(self.ppo_dir(task, r), "train"))
            for task in self.tasks for r in range(self.repeats)]

  def evaluations(self):
    base = reproduce.default_base_distance()
    return [(spec_lib.BatchSpec(task, "ppo", repeats=1,
                                trials=self.trials(task, EVAL_TRIALS),
                                seed=self.eval_seed + r, base_distance=base,
                                policy=os.path.join(self.ppo_dir(task, r), "train",
                                                    "final.zip")),
             os.path.join(self.ppo_dir(task, r), "eval"))
            for task in self.tasks for r in range(self.repeats)]


def tuning_runs(output_dir):
  """(candidate, spec, dir) of the hyperparameter search."""
  seeds = spec_lib.repeat_seeds(TUNING_SEED, TUNING_REPEATS)
  base = reproduce.default_base_distance()
  out = []
  for k, ppo in enumerate(PPO_CANDIDATES):
    for r, seed in enumerate(seeds):
      spec = ppo_train.TrainSpec(TUNING_TASK, seed=seed, budget=TUNING_BUDGET, n_envs=1,
                                 rollouts_per_checkpoint=CHECKPOINT_ROLLOUTS
                                 if ppo is None or "n_steps" not in ppo else 32,
                                 trials=TRIALS[TUNING_TASK], base_distance=base, ppo=ppo)
      out.append((ppo, spec, os.path.join(output_dir, "tuning", f"candidate{k}",
                                           f"seed{r}")))
  return out


def tune(output_dir, workers=2):
  """Runs the hyperparameter search; returns {candidate: score} (clean share of the
  last `TUNING_LAST` training trials, mean over the tuning seeds)."""
  runs = tuning_runs(output_dir)
  run_trainings([(spec, d) for _, spec, d in runs], workers)
  scores = {}
  for ppo, _, d in runs:
    episodes = pd.read_parquet(os.path.join(d, "episodes.parquet"))
    outcomes = episodes[episodes["obstacle_height_m"] > 0]["outcome"].to_numpy()
    scores.setdefault(ppo, []).append(metrics.clean_last(outcomes, TUNING_LAST))
  return {k: float(np.mean(v)) for k, v in scores.items()}


def _train(spec, output_dir):
  ppo_train.train(spec, output_dir, resume=True)
  return output_dir


def run_trainings(trainings, workers):
  """The PPO training runs, `workers` at a time (each in its own process)."""
  if workers == 1:
    for spec, output_dir in trainings:
      _train(spec, output_dir)
    return
  with concurrent.futures.ProcessPoolExecutor(workers) as pool:
    futures = [pool.submit(_train, spec, d) for spec, d in trainings]
    try:
      for future in concurrent.futures.as_completed(futures):
        future.result()
    except KeyboardInterrupt:
      for future in futures:
        future.cancel()
      raise


def run(plan, workers=2, log=sys.stderr):
  """Every run of `plan` (resumed where it stopped)."""
  start = time.time()
  batch_lib.run_batches(plan.batches(), resume=True, workers=workers)
  print(f"[baselines] cpg, oracle, learning: {(time.time() - start) / 60:.1f} min",
        file=log, flush=True)
  run_trainings(plan.trainings(), workers)
  print(f"[baselines] PPO trained: {(time.time() - start) / 60:.1f} min", file=log,
        flush=True)
  batch_lib.run_batches(plan.evaluations(), resume=True, workers=workers)
  print(f"[baselines] all runs: {(time.time() - start) / 60:.1f} min", file=log,
        flush=True)


_KEEP = ("trials.parquet", "run.json", "episodes.parquet", "final.zip",
         "final.obs_norm.npz")


def training_wall(train_dir):
  """A training run's wall time, s: from its run.json to its last checkpoint (the
  files' modification times; a resumed run counts its pauses too)."""
  ckpts = os.path.join(train_dir, "checkpoints")
  times = [os.path.getmtime(os.path.join(ckpts, n)) for n in os.listdir(ckpts)
           if n.endswith(".zip")]
  return max(times) - os.path.getmtime(os.path.join(train_dir, "run.json"))


def publish(output_dir, write_to):
  """Copies the tables (and the final policies) of a comparison to `write_to`, with
  each training run's wall time (`train/timing.json`)."""
  for root, _, names in os.walk(output_dir):
    if os.path.basename(root) in ("parts", "checkpoints"):
      continue
    rel = os.path.relpath(root, output_dir)
    dest = os.path.join(write_to, rel)
    tuning = rel.split(os.sep)[0] == "tuning"   # its tables, not its policies
    for name in names:
      if name in _KEEP and not (tuning and name.startswith("final.")):
        os.makedirs(dest, exist_ok=True)
        shutil.copyfile(os.path.join(root, name), os.path.join(dest, name))
    if "episodes.parquet" in names:
      files.write_json(os.path.join(dest, "timing.json"),
                       {"wall_s": round(training_wall(root), 1)})


def preamble(plan):
  """BASELINES.md's account of what ran."""
  seeds = spec_lib.repeat_seeds(plan.seed, plan.repeats)
  return "\n".join([
      "Made by `python -m stepover_suite.baselines --output_dir=runs/baselines` on the "
      "shared 2-core machine (two runs at a time).",
      "",
      f"- **Tasks**: {', '.join(plan.tasks)}, trials from "
      f"{reproduce.default_base_distance()} m + psl · stride (the reproduce's start).",
      f"- **Seeds**: root {plan.seed}, which no earlier experiment used (repeat seeds "
      f"{', '.join(map(str, seeds))}); PPO's held-out schedules: task seeds "
      f"{plan.eval_seed}–{plan.eval_seed + plan.repeats - 1}. PPO's hyperparameters were "
      f"chosen on root {TUNING_SEED} (docs/decisions.md, \"PPO on the drive\").",
      f"- **cpg, oracle**: the first {FIXED_TRIALS['random_psl_n10000']} obstacle trials "
      f"of each schedule ({FIXED_TRIALS['single_ap']} for single_ap); **learning**: "
      f"{TRIALS['random_psl_n10000']} ({TRIALS['single_ap']}); gait_change and "
      "size_change split 1:2:2 over their blocks.",
      f"- **PPO**: stable-baselines3 PPO on the drive id, {plan.budget:,} environment "
      f"steps per seed (one decision per CPG phase), SB3's defaults but "
      f"{plan.ppo or 'none'}, observations normalised (`VecNormalize`), one "
      "environment per run, cycling the learner's schedule. Its curve is its training "
      "trials (a stochastic policy); its final clean rate is its final policy, "
      f"deterministic, on {EVAL_TRIALS['random_psl_n10000']} trials "
      f"({EVAL_TRIALS['single_ap']} for single_ap) of a held-out schedule.",
      "- **Wall time per trial**: this machine, two jobs sharing its two cores; for "
      "PPO the training run's wall time (updates included) over its trials.",
  ])


def define_flags():
  from absl import flags  # pylint: disable=g-import-not-at-top
  flags.DEFINE_string("output_dir", None, "Where the runs go.")
  flags.DEFINE_integer("workers", os.cpu_count() or 1, "Parallel runs.", lower_bound=1)
  flags.DEFINE_integer("repeats", 5, "Repeats (PPO: training seeds).", lower_bound=1)
  flags.DEFINE_integer("seed", SEED, "Root seed.", lower_bound=0)
  flags.DEFINE_integer("eval_seed", EVAL_SEED, "Root seed of PPO's held-out schedules "
                       "(+ the repeat).", lower_bound=0)
  flags.DEFINE_integer("budget", PPO_BUDGET, "PPO environment steps per run (a "
                       "multiple of 16384).", lower_bound=16384)
  flags.DEFINE_bool("tune", False, "Run PPO's hyperparameter search (tuning seeds) "
                    "and print its scores, instead of the comparison.")
  flags.DEFINE_string("write_to", "docs/results/baselines", "Where the tables, figures "
                      "and BASELINES.md go (empty: nowhere).")


def main(argv):
  from absl import app  # pylint: disable=g-import-not-at-top
  from absl import flags  # pylint: disable=g-import-not-at-top
  f = flags.FLAGS
  if len(argv) > 1:
    raise app.UsageError(f"Unexpected arguments: {argv[1:]}")
  if f.output_dir is None:
    raise app.UsageError("--output_dir is required.")
  if f.tune:
    for ppo, score in tune(f.output_dir, f.workers).items():
      print(f"[baselines] PPO {ppo or 'SB3 defaults'}: clean {100 * score:.1f}% of the "
            f"last {TUNING_LAST} training trials")
    return
  try:
    plan = Plan(f.output_dir, repeats=f.repeats, seed=f.seed, eval_seed=f.eval_seed,
                budget=f.budget)
    plan.trainings()   # refusals now
    run(plan, f.workers)
  except ImportError as e:
    sys.exit(f"baselines: {e} (pip install 'stepover_suite[rl]').")
  except ValueError as e:
    raise app.UsageError(str(e)) from None
  if f.write_to:
    publish(f.output_dir, f.write_to)
    path = analysis.write(f.write_to, preamble=preamble(plan))
    print(f"[baselines] {path}")
