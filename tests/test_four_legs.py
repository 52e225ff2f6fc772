"""The four-leg experiments runner: its runs, FOUR_LEGS.md and figures at a tiny scale."""

import json
import os
import subprocess
import sys

import pytest

pytest.importorskip("matplotlib")

from stepover_suite.studies import four_legs  # pylint: disable=g-import-not-at-top


def test_the_experiments_cover_every_task_and_memory_condition():
  names = [e.name for e in four_legs.experiments(3, 70)]
  assert {"cross_random_psl_n6", "cross_random_psl_n10000", "course"} <= set(names)
  assert set(four_legs.MEMORY_CONDITIONS) <= set(names)
  specs = {e.name: e.spec for e in four_legs.experiments(3, 70)}
  assert specs["cross_random_psl_n6"].trials == 200
  assert specs["memory_stepped_pause600"].task_options == (
      "lower=after_fore,pause=600,pause_from=1")
  assert specs["memory_stepped_pause600"].trials == four_legs.LONG_PAUSE_TRIALS
  assert specs["memory_seen_pause5"].task_options == (
      "lower=before_fore,pause=5,pause_from=1")
  # The heights and the memory start from trained learners, whose runs come first.
  order = [e.name for e in four_legs.experiments(3, 70)]
  for e in four_legs.experiments(3, 70):
    expected = {"height": four_legs.HEIGHT_SOURCE,
                "memory": four_legs.MEMORY_SOURCE}.get(e.name.split("_")[0])
    assert e.start_from == expected
    if expected:
      assert order.index(expected) < order.index(e.name)
  assert specs["height_15mm_fixed"].crossing_params == "height_ref=0"
  # A fixed-knee control only where the scaling changes the knees.
  assert {n for n in names if n.endswith("_fixed")} == {
      four_legs.height_name(h, fixed=True) for h in four_legs.FIXED_HEIGHTS}
  assert "height_8.5mm_fixed" not in names
  assert specs["height_15mm"].task_options == "obstacle_height=0.015"
  # The no-memory baseline: the memory run's task, repeats and trials, without it.
  baseline, memory_run = specs[four_legs.BASELINE], specs["cross_random_psl_n6"]
  assert baseline.controller == "learning"
  assert (baseline.task, baseline.repeats, baseline.trials, baseline.seed) == (
      memory_run.task, memory_run.repeats, memory_run.trials, memory_run.seed)
  assert baseline.repeats == 3
  assert all(s.controller == "crossing" for n, s in specs.items()
             if not n.startswith("baseline"))


def test_the_course_by_bar_splits_the_trailing_legs_losses_by_rf_s_outcome(tmp_path):
  # Four courses of one bar: RF clean in three, of which a trailing leg touched the
  # bar in one; RF touched it in the fourth, where LH did too.
  import pandas as pd  # pylint: disable=g-import-not-at-top
  run = tmp_path / "course"
  run.mkdir()
  pd.DataFrame({"repeat": 0, "trial": range(1, 5), "obstacle_height_m": 0.01,
                "outcome": "collision"}).to_parquet(run / "trials.parquet")
  touched = {(2, "LF"), (4, "RF"), (4, "LH")}
  pd.DataFrame([{"repeat": 0, "trial": t, "bar": 0, "leg": leg,
                 "outcome": "collision" if (t, leg) in touched else "clean",
                 "contact": "sole" if (t, leg) in touched else "none"}
                for t in range(1, 5) for leg in ("LF", "RF", "LH", "RH")]
               ).to_parquet(run / "legs.parquet")
  row = four_legs.course_by_bar(str(run)).iloc[0]
  assert row.all_four == 0.5 and row.RF == 0.75 and row.LF == 0.75
  assert row.trailing_lost_rf_clean == pytest.approx(1 / 3)
  assert row.trailing_lost_rf_lost == 1.0
  assert row.rf_contacts == {"sole": 1}


@pytest.mark.slow
def test_a_tiny_run_writes_the_report_and_figures(tmp_path):
  out = str(tmp_path / "fl")
  done = subprocess.run(
      [sys.executable, "-m", "stepover_suite.four_legs", f"--output_dir={out}",
       "--workers=2", "--repeats=1", "--scale=0.01", "--media=false"],
      capture_output=True, text=True, timeout=600, check=False)
  assert done.returncode == 0, done.stderr[-2000:]
  report = open(os.path.join(out, "FOUR_LEGS.md")).read()
  for name in ("cross_random_psl_n6", "course", "memory_stepped_pause10",
               "memory_seen_pause2"):
    assert f"| {name} |" in report
  for png in ("four_legs_learning.png", "four_legs_memory.png",
              "four_legs_height.png"):
    assert os.path.getsize(os.path.join(out, "figures", png)) > 1000
  flags = json.load(open(os.path.join(out, "memory_seen_pause2", "run.json")))["flags"]
  assert flags["initial_state"] == os.path.join(out, four_legs.MEMORY_SOURCE)
  assert "every trial, each repeat's learner starting from" in report
