"""What a reproduce runs: every experiment, the baseline and the ablations."""

import os

from stepover_suite.studies import reproduce
from stepover_suite import suite
from stepover_suite.analysis import tables


def test_the_plan_covers_every_experiment_its_baseline_and_the_ablations(tmp_path):
  plan = reproduce.batches(str(tmp_path), repeats=5, scale=1.0, seed=0)
  runs = {os.path.relpath(d, tmp_path): spec for spec, d in plan}
  for task, n in reproduce.EXPERIMENTS.items():
    assert task in suite.TASKS
    assert runs[task].controller == "learning" and runs[task].repeats == 5
    assert runs[task].trials == n
    base = runs[os.path.join(tables.BASELINE_DIR, task)]
    assert base.controller == "cpg" and base.repeats == 1
    assert base.trials == min(n, reproduce.BASELINE_TRIALS) or n < 100
  for name, ablation in reproduce.ABLATIONS.items():
    for task in reproduce.ABLATION_TASKS:
      spec = runs[os.path.join(tables.ABLATION_PREFIX + name, task)]
      assert spec.params == ablation.params and spec.repeats == 3
  assert set(tables.TASKS) == set(reproduce.EXPERIMENTS) | set(
      reproduce.EXTENDED_EXPERIMENTS)
  sizes = [(s.trials or 0) * s.repeats for s, _ in plan]
  assert sizes == sorted(sizes, reverse=True)   # the long ones first


def test_the_plan_without_extras_is_the_paper_s_experiments(tmp_path):
  plan = reproduce.batches(str(tmp_path), 2, 0.1, 0, baseline=False, ablations=False)
  assert sorted(os.path.basename(d) for _, d in plan) == sorted(reproduce.EXPERIMENTS)
  assert all(s.trials == 50 for s, _ in plan if reproduce.EXPERIMENTS[s.task] == 500)


def test_the_extended_plan_has_the_grid_the_new_experiments_and_the_2m_start(tmp_path):
  plan = reproduce.extended_batches(str(tmp_path), repeats=5, scale=1.0, seed=7,
                                    base_distance=1.0)
  runs = {os.path.relpath(d, tmp_path): spec for spec, d in plan}
  grid = [s for d, s in runs.items() if d.startswith(reproduce.interference.DIR)]
  n = len(reproduce.GRID_PSLS)
  assert len(grid) == n * n * len(reproduce.INTERFERENCE_ARMS)
  assert all(s.task == "paired_interfering" and s.repeats == reproduce.GRID_REPEATS
             and s.trace_cell == "auto" and s.seed == 7 for s in grid)
  pair = runs[reproduce.interference.grid_dir("start_detects", 0.15, 0.6)]
  assert pair.task_kwargs() == {"psl_a": 0.15, "psl_b": 0.6}
  assert pair.params == "start_strides=0"
  for task, trials in reproduce.EXTENDED_EXPERIMENTS.items():
    assert runs[task].trials == trials and runs[task].repeats == 5
    assert runs[os.path.join(tables.BASELINE_DIR, task)].controller == "cpg"
  for task in reproduce.START_2M_TASKS:
    spec = runs[os.path.join(reproduce.START_2M_DIR, task)]
    assert spec.base_distance == 2.0 and spec.trials == reproduce.START_2M_TRIALS
