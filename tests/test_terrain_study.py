"""The terrain study: its runs, the false-detection count, TERRAIN.md at a tiny scale."""

import os
import subprocess
import sys

import pandas as pd
import pytest

pytest.importorskip("matplotlib")

from stepover_suite.studies import terrain  # pylint: disable=g-import-not-at-top


def test_the_experiments_cover_every_sweep_level_and_controller():
  exps = terrain.experiments(3, 2722)
  names = {e.name for e in exps}
  for r in terrain.ROUGHNESS:
    for label in ("learning", "cpg"):
      assert f"rough_{1000 * r:g}mm__{label}" in names
    assert (f"rough_{1000 * r:g}mm__adaptive" in names) == (
        r <= terrain.ADAPTIVE_MAX_ROUGHNESS)
  for s in terrain.SLOPES:
    for label in ("learning", "cpg", "adaptive"):
      assert f"slope_{s:+g}deg__{label}" in names
  assert {"flat__learning", "flat__cpg", "varied_bars__learning",
          "cross_rough_1mm__crossing", "cross_rough_0mm__crossing"} <= names
  specs = {e.name: e.spec for e in exps}
  assert specs["rough_3mm__learning"].task_options == (
      "terrain.roughness_m=0.003,time_limit=60")
  assert specs["rough_2mm__adaptive"].params == terrain.ADAPTIVE
  assert specs["rough_1mm__posture"].params == terrain.POSTURE
  assert "rough_3mm__posture" not in specs and "slope_+2deg__posture" not in specs
  assert specs["faults_gain10__learning"].task_options == (
      "sensor_faults.gain_sd=0.1,time_limit=60")
  assert specs["slope_-5deg__cpg"].trials == terrain.BASELINE_TRIALS
  assert all(s.trials == terrain.TRIALS and s.repeats == 3 for n, s in specs.items()
             if not n.endswith("__cpg"))


def test_false_strides_count_strides_with_a_detection_and_no_bar_in_reach():
  trials = pd.DataFrame({"repeat": [0, 0], "trial": [0, 1],
                         "obstacle_height_m": [0.0, 0.0085]})
  strides = pd.DataFrame({
      "repeat": 0, "trial": [0, 0, 0, 0, 1, 1, 1],
      "stride": [0, 1, 2, 3, 0, 1, 2],
      "in_approach": [False, False, False, False, False, False, True],
      "n_detections": [9, 0, 2, 0, 5, 1, 4]})
  out = terrain.false_strides(trials, strides).iloc[0]
  # The opening walk's second half (strides 2, 3; stride 0, the start, left out).
  assert out["walk"] == pytest.approx(50.0)
  assert out["between"] == pytest.approx(100.0)  # the approach stride left out
  strides["n_detections"] = float("nan")   # a controller without attention
  assert pd.isna(terrain.false_strides(trials, strides).iloc[0]["walk"])


def test_the_first_level_past_a_threshold_and_below_the_baseline():
  t = pd.DataFrame({"level": [0, 1, 2, 3], "between": [0.5, 2.0, 4.0, 9.0]})
  assert terrain.crossing(t, 3.0) == 2
  assert terrain.crossing(t, 50.0) is None
  both = pd.DataFrame({"level": [0, 0, 2, 2], "controller": ["learning", "cpg"] * 2,
                       "clean": [0.9, 0.3, 0.1, 0.2]})
  assert terrain.below_baseline(both) == 2
  assert terrain.below_baseline(both, "adaptive") is None   # not run


def test_only_selects_the_named_runs_in_the_studys_order():
  exps = terrain.experiments(3, 2722)
  picked = terrain.select(exps, ["cross_rough_1mm__crossing", "flat__cpg"])
  assert [e.name for e in picked] == ["flat__cpg", "cross_rough_1mm__crossing"]
  with pytest.raises(ValueError, match=r"unknown runs \['flat__ppo'\]; allowed: "
                     r"flat__learning, flat__cpg"):
    terrain.select(exps, ["flat__cpg", "flat__ppo"])


def test_an_unknown_only_run_is_a_one_line_error_and_runs_nothing(tmp_path):
  out = tmp_path / "terrain"
  done = subprocess.run(
      [sys.executable, "-m", "stepover_suite.terrain", f"--output_dir={out}",
       "--only=cross_rough_2mm__crossing"],
      capture_output=True, text=True, timeout=120, check=False)
  assert done.returncode != 0
  message = [line for line in done.stderr.splitlines() if "--only" in line]
  assert len(message) == 1 and "unknown runs ['cross_rough_2mm__crossing']" in message[0]
  assert not out.exists()


@pytest.mark.slow
def test_a_tiny_run_writes_the_report_and_figures(tmp_path):
  out = str(tmp_path / "terrain")
  done = subprocess.run(
      [sys.executable, "-m", "stepover_suite.terrain", f"--output_dir={out}",
       "--workers=2", "--repeats=1", "--scale=0.01"],
      capture_output=True, text=True, timeout=900, check=False)
  assert done.returncode == 0, done.stderr[-2000:]
  report = open(os.path.join(out, "TERRAIN.md")).read()
  for name in ("flat", "rough_5mm", "slope_-5deg", "faults_drift10mm", "varied_bars",
               "cross_rough_1mm"):
    assert f"| {name} |" in report
  for png in ("terrain_roughness.png", "terrain_slope.png"):
    assert os.path.getsize(os.path.join(out, "figures", png)) > 1000
