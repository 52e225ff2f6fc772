"""The first command of the README: a robot learning to step over, trial by trial."""

import os
import subprocess
import sys

import pandas as pd
import pytest


@pytest.mark.slow
def test_the_demo_prints_each_trial_and_says_where_its_results_are(tmp_path):
  out = tmp_path / "demo"
  result = subprocess.run([sys.executable, "-m", "stepover_suite.demo", "--trials=3",
                           f"--output_dir={out}"], capture_output=True, text=True,
                          check=True, timeout=120)
  lines = result.stdout.splitlines()
  trial_lines = [l for l in lines if l.startswith("trial ")]
  assert len(trial_lines) == 4 and "opening walk" in trial_lines[0]
  assert all("gap at the reflex" in l and "delta" in l for l in trial_lines[1:])
  trials = pd.read_parquet(out / "trials.parquet")
  assert len(trials) == 4 and (out / "strides.parquet").exists()
  assert any(str(out / "trials.parquet") in l for l in lines)
  # Run again into the same directory: an earlier demo's is replaced ...
  subprocess.run([sys.executable, "-m", "stepover_suite.demo", "--trials=1",
                  f"--output_dir={out}"], capture_output=True, check=True, timeout=120)
  assert len(pd.read_parquet(out / "trials.parquet")) == 2
  # ... anything else is not.
  other = tmp_path / "other"
  other.mkdir()
  (other / "notes.txt").write_text("mine")
  result = subprocess.run([sys.executable, "-m", "stepover_suite.demo", "--trials=1",
                           f"--output_dir={other}"], capture_output=True, text=True)
  assert result.returncode != 0 and "was not written by the demo" in result.stderr


def test_the_demo_draws_its_figure_with_matplotlib(tmp_path):
  pytest.importorskip("matplotlib")
  out = tmp_path / "demo"
  result = subprocess.run([sys.executable, "-m", "stepover_suite.demo", "--trials=1",
                           f"--output_dir={out}"], capture_output=True, text=True,
                          check=True, timeout=120)
  assert os.path.getsize(out / "figures" / "trials.png") > 1000
  assert "figure: " in result.stdout
