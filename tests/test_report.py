"""REPORT.md and the figures of a reproduce directory, from its tables only."""

import json
import os
import subprocess
import sys

import pytest

pytest.importorskip("matplotlib")

import synthetic  # pylint: disable=g-import-not-at-top
from stepover_suite.analysis import report  # pylint: disable=g-import-not-at-top
from stepover_suite.analysis import tables  # pylint: disable=g-import-not-at-top


def _write(root, task, table, flags=None):
  os.makedirs(root / task, exist_ok=True)
  table.to_parquet(root / task / "trials.parquet")
  (root / task / "run.json").write_text(json.dumps({"flags": flags or {}}))


def _reproduce_dir(root):
  sizes = {"size_change": (0.0085, 0.005, 0.01), "size_change_rising": (0.005, 0.0085, 0.01)}
  for task, table in (("single_ap", synthetic.trials(11, repeats=5)),
                      ("psl_sweep", synthetic.trials(psls=(0.1, 0.85))),
                      ("random_psl_n6", synthetic.trials(201)),
                      ("paired_disjoint", synthetic.trials(46, psls=(0.0, 0.7))),
                      ("paired_interfering", synthetic.trials(46, psls=(0.0, 0.4))),
                      ("gait_change", synthetic.trials(151, gaits=("default", "fast", "slow"))),
                      *((t, synthetic.trials(151, heights=h)) for t, h in sizes.items())):
    _write(root, task, table.assign(task=task))
    _write(root / tables.BASELINE_DIR, task, table.assign(task=task).query("repeat == 0"))
  synthetic.traces().to_parquet(root / "single_ap" / "traces.parquet")
  for task in ("single_ap", "paired_interfering", "random_psl_n6"):
    _write(root / "ablation_oracle_detector", task, synthetic.trials(201 if task == "random_psl_n6"
                                                            else 46, task=task),
           {"params": "detector=oracle", "task_options": "oracle=true"})


def test_report_has_every_section_with_intervals_baseline_ablations_and_targets(tmp_path):
  _reproduce_dir(tmp_path)
  made = report.make_figures(str(tmp_path))
  assert {"fig5_gap_at_reflex.png", "fig6_cell_trace.png", "fig10_signals_per_psl.png",
          "fig11_random_psl.png", "fig12_changes.png", "fig12b_orders.png"} <= {
              os.path.basename(p) for p in made}
  text = open(report.write_report(str(tmp_path))).read()
  assert "| Fig. 5 |" in text and "| Fig. 10 |" in text and "N = 6" in text
  assert "Repeats per task: 2/5." in text and "single_ap 10" in text
  assert "## Fig. 12: each block of trials" in text and "| size_change_rising | 0.5 cm |" in text
  assert "No learning: the `cpg` controller" in text
  assert "## Ablations" in text and "oracle_detector (`detector=oracle, oracle=true`)" in text
  assert "## Targets" in text and "size_change: the 1 cm bar gives" in text
  assert "| fails if |" in text and "digest" in text
  # Intervals: 'mean [low, high]' wherever the repeats differ.
  assert "[" in text.split("| Fig. 5 |")[1].split("\n")[0]
  assert report.write_report(str(tmp_path)) and open(
      os.path.join(tmp_path, "REPORT.md")).read() == text   # the same tables, the same text


def test_a_single_run_directory_gets_its_own_figures(tmp_path):
  synthetic.trials(11).assign(task="single_ap").to_parquet(tmp_path / "trials.parquet")
  (tmp_path / "run.json").write_text('{"flags": {}}')
  synthetic.traces().to_parquet(tmp_path / "traces.parquet")
  made = report.make_figures(str(tmp_path))
  assert sorted(os.path.basename(p) for p in made) == ["cell_trace.png", "trials.png"]
  assert all(os.path.getsize(p) > 1000 for p in made)


def test_make_figures_says_what_it_needs(tmp_path):
  with pytest.raises(FileNotFoundError, match="not a directory"):
    report.make_figures(str(tmp_path / "missing"))
  with pytest.raises(ValueError, match="expected a run directory"):
    report.make_figures(str(tmp_path))
  with pytest.raises(ValueError, match="no run directories"):
    report.write_report(str(tmp_path))
  script = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                        "analysis", "make_figures.py")
  if os.path.exists(script):   # the checkout's script (CI tests the installed package)
    result = subprocess.run([sys.executable, script, str(tmp_path)], capture_output=True,
                            text=True)
    assert result.returncode != 0
    assert result.stderr.strip().splitlines()[-1].startswith("make_figures: ")
    assert "Traceback" not in result.stderr


def test_the_extended_part_gets_its_sections(tmp_path):
  _reproduce_dir(tmp_path)
  mixed = synthetic.trials(301, repeats=5, heights=(0.005, 0.0085, 0.01))
  mixed["approach_mu"] = 100.0 + 10 * mixed["obstacle_height_m"] / 0.01
  _write(tmp_path, "size_interleaved", mixed.assign(task="size_interleaved"))
  _write(tmp_path / tables.BASELINE_DIR, "size_interleaved",
         mixed.assign(task="size_interleaved").query("repeat == 0"))
  _write(tmp_path / "start_2m", "random_psl_n6", synthetic.trials(201))
  text = open(report.write_report(str(tmp_path))).read()
  assert "## The bar heights interleaved trial by trial" in text
  assert "| 1 cm |" in text.split("interleaved trial by trial")[1]
  assert "## The paper's 2 m start" in text and "| random_psl_n6 | 2 m | 200 |" in text
  assert "size_interleaved: learning fails less often" in text
