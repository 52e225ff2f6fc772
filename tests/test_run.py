"""Batch runs: tables, determinism, kill-and-resume, refusals."""

import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
from absl import app

from stepover_suite import experiment
from stepover_suite import batch as run

FLAGS = {"task": "single_ap", "controller": "learning", "repeats": 3, "trials": 1,
         "seed": 7, "trace_cell": None, "base_distance": 0.3}


def _batch(tmp_path, name, **overrides):
  out = str(tmp_path / name)
  return out, run.run_batch(dict(FLAGS, **overrides), out, workers=2)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
  tmp = tmp_path_factory.mktemp("ref")
  out, trials = _batch(tmp, "ref")
  return out, trials


def _rows(out):
  trials = pd.read_parquet(os.path.join(out, "trials.parquet"))
  strides = pd.read_parquet(os.path.join(out, "strides.parquet"))
  return (trials.drop(columns="wall_time_s").sort_values(["repeat", "trial"])
          .reset_index(drop=True), strides.sort_values(["repeat", "trial", "stride"])
          .reset_index(drop=True))


def test_tables_have_the_spec_columns_and_types(reference):
  out, trials = reference
  assert list(trials.columns) == list(experiment.TRIAL_COLUMNS)
  strides = pd.read_parquet(os.path.join(out, "strides.parquet"))
  assert list(strides.columns) == list(experiment.STRIDE_COLUMNS)
  assert sorted(trials["repeat"].unique()) == [0, 1, 2]
  assert len(trials) == 3 * 2   # the opening walk + one obstacle trial, per repeat
  assert pd.api.types.is_string_dtype(trials["outcome"]) and trials["delta"].dtype.kind == "i"
  assert strides["in_approach"].dtype == bool
  meta = json.load(open(os.path.join(out, "run.json")))
  assert meta["flags"] == dict(FLAGS, video_trials=None) and len(meta["repeat_seeds"]) == 3
  assert list(trials.groupby("repeat")["seed"].first()) == meta["repeat_seeds"]
  assert {"mujoco", "dm_control", "numpy", "pandas"} <= set(meta["versions"])


def test_same_flags_same_tables(reference, tmp_path):
  out, _ = _batch(tmp_path, "again")
  for a, b in zip(_rows(reference[0]), _rows(out)):
    pd.testing.assert_frame_equal(a, b)


def test_lost_repeat_is_rerun_on_resume_with_the_same_rows(reference, tmp_path):
  out, _ = _batch(tmp_path, "partial")
  # As if killed while repeat 1 ran: its parts and the merged tables never written.
  for kind in ("trials", "strides"):
    os.remove(os.path.join(out, "parts", f"repeat_00001.{kind}.parquet"))
    os.remove(os.path.join(out, f"{kind}.parquet"))
  assert run.done_repeats(out) == {0, 2}
  run.run_batch(dict(FLAGS), out, resume=True, workers=1)
  for a, b in zip(_rows(reference[0]), _rows(out)):
    pd.testing.assert_frame_equal(a, b)


def _start_run(out, repeats, stderr=subprocess.DEVNULL):
  """The CLI as its own process group, returned once its first repeat is written."""
  args = [sys.executable, "-m", "stepover_suite.run", "--task=single_ap",
          "--controller=learning", f"--repeats={repeats}", "--trials=1", "--seed=7",
          "--base_distance=0.3", "--workers=1", f"--output_dir={out}"]
  proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=stderr,
                          start_new_session=True)
  deadline = time.time() + 120
  while not run.done_repeats(out) and time.time() < deadline:
    time.sleep(0.05)
  return args, proc


def test_killed_process_resumes_to_the_uninterrupted_rows(reference, tmp_path):
  out = str(tmp_path / "killed")
  args, proc = _start_run(out, repeats=3)
  os.killpg(proc.pid, signal.SIGKILL)
  proc.wait()
  assert 1 <= len(run.done_repeats(out)) < 3
  subprocess.run(args + ["--resume"], check=True, stdout=subprocess.DEVNULL,
                 stderr=subprocess.DEVNULL)
  for a, b in zip(_rows(reference[0]), _rows(out)):
    pd.testing.assert_frame_equal(a, b)


def test_ctrl_c_stops_the_run_and_keeps_finished_repeats(reference, tmp_path):
  out = str(tmp_path / "interrupted")
  args, proc = _start_run(out, repeats=8, stderr=subprocess.PIPE)
  os.killpg(proc.pid, signal.SIGINT)   # what a terminal's Ctrl-C sends
  _, err = proc.communicate(timeout=60)
  assert proc.returncode != 0
  assert b"--resume" in err
  assert 1 <= len(run.done_repeats(out)) <= 2
  # The last repeats were still queued: they never started (a repeat writes its
  # progress file first), where shutdown used to run every queued repeat for nothing.
  # (The pool's feeder may already have handed the next one or two to the worker.)
  assert not os.path.exists(run._progress_path(out, 7))  # pylint: disable=protected-access
  subprocess.run(args + ["--resume"], check=True, stdout=subprocess.DEVNULL,
                 stderr=subprocess.DEVNULL)
  assert run.done_repeats(out) == set(range(8))
  ref_trials, _ = _rows(reference[0])
  trials, _ = _rows(out)
  pd.testing.assert_frame_equal(ref_trials, trials[trials.repeat < 3]
                                .reset_index(drop=True))


def test_existing_directory_and_changed_flags_are_refused(reference):
  out, _ = reference
  with pytest.raises(app.UsageError, match="exists and is not empty.*--resume"):
    run.run_batch(dict(FLAGS), out)
  with pytest.raises(app.UsageError, match="other flags.*seed"):
    run.run_batch(dict(FLAGS, seed=8), out, resume=True)


def test_bad_flags_exit_with_a_clear_message(tmp_path):
  result = subprocess.run(
      [sys.executable, "-m", "stepover_suite.run", "--task=single_ap", "--repeats=0",
       f"--output_dir={tmp_path / 'x'}"], capture_output=True, text=True)
  assert result.returncode != 0 and "repeats" in result.stderr
  result = subprocess.run(
      [sys.executable, "-m", "stepover_suite.run", "--task=single_ap",
       "--trace_cell=11,3", f"--output_dir={tmp_path / 'y'}"],
      capture_output=True, text=True)
  assert result.returncode != 0 and "trace_cell" in result.stderr


def test_trace_table_for_a_cell(tmp_path):
  out, _ = _batch(tmp_path, "traced", repeats=1, trace_cell="9,11")
  traces = pd.read_parquet(os.path.join(out, "traces.parquet"))
  assert set(traces["cell_i"]) == {9} and set(traces["cell_j"]) == {11}
  assert {"r", "h", "d", "o", "g", "x", "w", "bl", "mu", "delta"} <= set(traces.columns)


def test_seeds_are_stable_in_the_number_of_repeats():
  assert run.repeat_seeds(0, 5)[:3] == run.repeat_seeds(0, 3)


def test_dask_executor_gives_the_rows_of_the_process_executor(reference, tmp_path):
  pytest.importorskip("dask.distributed")
  out = str(tmp_path / "dask")
  run.run_batch(dict(FLAGS), out, workers=2, executor="dask")
  for a, b in zip(_rows(reference[0]), _rows(out)):
    pd.testing.assert_frame_equal(a, b)


def test_progress_counts_trials_of_running_and_finished_repeats(tmp_path, capsys):
  os.makedirs(tmp_path / "parts")
  with open(run._progress_path(str(tmp_path), 1), "w") as f:
    f.write('{"trial": 0, "outcome": "none"}\n{"trial": 1, "outcome": "clean"}\n'
            '{"trial": 2, "outcome": "collision"}\n{"trial": 3, "outc')   # cut mid-line
  progress = run._Progress({(str(tmp_path), 0): 4, (str(tmp_path), 1): 4})
  finished = pd.DataFrame({"obstacle_height_m": [0.0, 0.0085, 0.0085, 0.0085],
                           "outcome": ["none", "clean", "clean", "short"]})
  progress.finish((str(tmp_path), 0), finished)
  line = capsys.readouterr().err.strip().splitlines()[-1]
  # 4 finished + 3 running of 8; 3 clean of 5 obstacle trials.
  assert "7/8 trials" in line and "1/2 repeats written" in line
  assert "clean 60.0% of 5 obstacle trials" in line and "min left" in line


def test_batches_on_one_pool_give_each_batch_its_own_rows(reference, tmp_path):
  other = dict(FLAGS, task="paired_disjoint", repeats=1)
  tables = run.run_batches([(FLAGS, str(tmp_path / "a")), (other, str(tmp_path / "b"))],
                           workers=2)
  assert [set(t["task"]) for t in tables] == [{"single_ap"}, {"paired_disjoint"}]
  ref_trials, ref_strides = _rows(reference[0])
  trials, strides = _rows(str(tmp_path / "a"))
  pd.testing.assert_frame_equal(trials, ref_trials)
  pd.testing.assert_frame_equal(strides, ref_strides)


def test_batch_spec_parses_and_refuses_with_what_is_allowed():
  spec = run.BatchSpec("single_ap", trace_cell="9,11", video_trials="5,1")
  assert spec.trace_cell == (9, 11) and spec.video_trials == frozenset({1, 5})
  assert spec.as_flags()["trace_cell"] == "9,11" and spec.as_flags()["video_trials"] == "1,5"
  assert run.BatchSpec.from_flags(spec.as_flags()) == spec
  assert run.BatchSpec("single_ap", trace_cell="auto").trace_cell == "auto"
  for kwargs, message in (({"task": "hop"}, "Unknown task 'hop'; allowed"),
                          ({"controller": "rl"}, "Unknown controller 'rl'; allowed"),
                          ({"repeats": 0}, "repeats must be an integer >= 1"),
                          ({"trace_cell": "11,3"}, "1 <= i <= 10"),
                          ({"trace_cell": "x"}, "'auto' or 'i,j'"),
                          ({"base_distance": -1.0}, "base_distance must be positive"),
                          ({"video_trials": "a"}, "comma-separated")):
    with pytest.raises(ValueError, match=message):
      run.BatchSpec(**{"task": "single_ap", **kwargs})
  with pytest.raises(ValueError, match="Unknown batch fields"):
    run.BatchSpec.from_flags({"task": "single_ap", "speed": 2})
