"""The baselines' table and BASELINES.md, from synthetic tables of the comparison."""

import os

import pandas as pd
import pytest

from stepover_suite.analysis import baselines
from stepover_suite.studies import baselines as study


def _trials(outcomes_by_repeat, task="random_psl_n10000", gaits=None):
  rows = []
  for repeat, outcomes in enumerate(outcomes_by_repeat):
    rows.append({"task": task, "repeat": repeat, "trial": 0, "obstacle_height_m": 0.0,
                 "outcome": "none", "sim_time_s": 30.0, "wall_time_s": 0.5,
                 "gait": "default"})
    for i, outcome in enumerate(outcomes):
      rows.append({"task": task, "repeat": repeat, "trial": i + 1,
                   "obstacle_height_m": 0.0085, "outcome": outcome, "sim_time_s": 12.0,
                   "wall_time_s": 0.2,
                   "gait": gaits[i] if gaits else "default"})
  return pd.DataFrame(rows)


def test_the_table_counts_trials_to_ninety_percent_and_the_final_rate(tmp_path):
  d = str(tmp_path)
  learner = ["collision"] * 5 + ["clean"] * 95            # 90% of 50 at trial 50
  late = ["collision"] * 30 + ["clean"] * 70              # at trial 75
  os.makedirs(os.path.join(d, "learning", "random_psl_n10000"))
  _trials([learner, late]).to_parquet(
      os.path.join(d, "learning", "random_psl_n10000", "trials.parquet"))
  os.makedirs(os.path.join(d, "cpg", "random_psl_n10000"))
  _trials([["collision", "clean"] * 50]).to_parquet(
      os.path.join(d, "cpg", "random_psl_n10000", "trials.parquet"))
  table = baselines.summary(d).set_index("controller")
  row = table.loc[baselines.LABELS["learning"]]
  assert row["trials to 90%"] == "62 [50–75]"   # median [lowest–highest]
  assert row["final clean %"] == "100 [100–100]"
  assert row["failed before first clean"] == "18 [5–30]"
  assert row["sim. min to 90%"] == "12.5 [10.0–15.0]"   # 50 and 75 trials of 12 s
  cpg = table.loc[baselines.LABELS["cpg"]]
  assert cpg["trials to 90%"] == "— (1 never)" and cpg["final clean %"] == "50"
  path = baselines.write(d, preamble="Setup.")
  text = open(path).read()
  assert "| random_psl_n10000 | paper's learner | 2 |" in text and "Setup." in text
  assert os.path.exists(os.path.join(d, "figures", "curves_random_psl_n10000.png"))


def test_recovery_after_a_change_is_counted_within_the_new_block():
  gaits = ["default"] * 30 + ["fast"] * 40
  outcomes = ["clean"] * 30 + ["collision"] * 4 + ["clean"] * 36
  stream = _trials([outcomes], "gait_change", gaits)
  stream = stream[stream["obstacle_height_m"] > 0]
  # 20-trial windows of the fast block: the 18th of the first 20 fails the rate ...
  assert baselines.recoveries(stream, "gait_change") == [22]
  assert baselines.recoveries(stream, "single_ap") == []


def test_the_plan_runs_every_controller_on_every_task_with_fresh_seeds(tmp_path):
  plan = study.Plan(str(tmp_path))
  batches = plan.batches()
  assert {(s.task, s.controller) for s, _ in batches} == {
      (t, c) for t in study.TASKS for c in study.BATCH_CONTROLLERS}
  assert all(s.seed == study.SEED and s.repeats == 5 for s, _ in batches)
  trainings = plan.trainings()
  assert len(trainings) == 5 * len(study.TASKS)
  assert len({s.seed for s, _ in trainings}) == 5
  assert all(s.options().learning_rate == 1e-3 for s, _ in trainings)   # the search's
  for _, d in trainings:   # the policies the evaluations need
    os.makedirs(d)
    open(os.path.join(d, "final.zip"), "w").close()
  evaluations = plan.evaluations()
  assert {s.seed for s, _ in evaluations}.isdisjoint({s.seed for s, _ in trainings})
  assert all(s.policy.endswith(os.path.join("train", "final.zip")) for s, _ in evaluations)
  assert study.TUNING_SEED != study.SEED
  with pytest.raises(ValueError, match="whole number of checkpoints"):
    study.Plan(str(tmp_path), budget=1000).trainings()
