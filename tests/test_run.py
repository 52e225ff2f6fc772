"""Batch runs: tables, determinism, kill-and-resume, refusals."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from stepover_suite import controllers
from stepover_suite.runner import experiment
from stepover_suite.runner import batch as run
from stepover_suite.runner import spec as spec_lib
from stepover_suite.runner import store
from stepover_suite.runner import worker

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
  assert meta["flags"] == dict(FLAGS, video_trials=None, params=None, task_options=None,
                              policy=None)
  assert len(meta["repeat_seeds"]) == 3
  assert list(trials.groupby("repeat")["seed"].first()) == meta["repeat_seeds"]
  assert {"mujoco", "dm_control", "numpy", "pandas"} <= set(meta["versions"])
  assert meta["versions"]["dm_control"] != "unknown"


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
  assert store.done_repeats(out) == {0, 2}
  run.run_batch(dict(FLAGS), out, resume=True, workers=1)
  for a, b in zip(_rows(reference[0]), _rows(out)):
    pd.testing.assert_frame_equal(a, b)


def _cli(out, repeats, workers=1):
  return [sys.executable, "-m", "stepover_suite.run", "--task=single_ap",
          "--controller=learning", f"--repeats={repeats}", "--trials=1", "--seed=7",
          "--base_distance=0.3", f"--workers={workers}", f"--output_dir={out}"]


def _default_sigint():
  # A shell without job control starts background commands with SIGINT ignored, and
  # Python then never raises KeyboardInterrupt: give the CLI a terminal's default.
  signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(args, stderr=subprocess.DEVNULL):
  """The CLI in its own session (so that its process group can be found)."""
  return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=stderr,
                          start_new_session=True, preexec_fn=_default_sigint)


def _wait_for(condition, timeout=120.0):
  deadline = time.time() + timeout
  while not condition():
    assert time.time() < deadline, "timed out"
    time.sleep(0.02)


def _session_processes(sid):
  """PIDs of the live (not zombie) processes of session `sid`."""
  out = subprocess.run(["ps", "-e", "-o", "pid=,sid=,stat="], capture_output=True,
                       text=True, check=True).stdout
  return [int(p) for p, s_, stat in (line.split() for line in out.splitlines())
          if int(s_) == sid and not stat.startswith("Z")]


def _no_process_left(sid, timeout=10.0):
  _wait_for(lambda: not _session_processes(sid), timeout)


def _running(out):
  parts = os.path.join(out, "parts")
  return os.path.isdir(parts) and any(n.endswith(".progress") for n in os.listdir(parts))


def test_killed_main_process_leaves_no_worker_and_resumes(reference, tmp_path):
  """kill -9 of the run's process alone (not its group): its pool workers end by
  themselves; --resume then gives exactly the uninterrupted rows."""
  out = str(tmp_path / "killed")
  args = _cli(out, repeats=3, workers=2)
  proc = _start(args)
  _wait_for(lambda: _running(out))   # workers are inside a repeat
  os.kill(proc.pid, signal.SIGKILL)
  proc.wait()
  _no_process_left(proc.pid)
  subprocess.run(args + ["--resume"], check=True, stdout=subprocess.DEVNULL,
                 stderr=subprocess.DEVNULL)
  for a, b in zip(_rows(reference[0]), _rows(out)):
    pd.testing.assert_frame_equal(a, b)


@pytest.fixture(scope="module")
def reference4(tmp_path_factory):
  out = str(tmp_path_factory.mktemp("ref4") / "ref")
  run.run_batch(dict(FLAGS, repeats=4), out, workers=2)
  return out


@pytest.mark.slow
def test_chaos_sigkill_at_random_moments_then_resume_gives_the_same_rows(
    reference4, tmp_path):
  """Five SIGKILLs of the run's process at random moments (seeded), a --resume after
  each: no process is ever left behind, and the end is the uninterrupted run's rows."""
  out = str(tmp_path / "chaos")
  args = _cli(out, repeats=4, workers=2)
  rng = np.random.default_rng(11)
  for attempt in range(5):
    proc = _start(args + (["--resume"] if attempt else []))
    time.sleep(float(rng.uniform(0.0, 5.0)))   # start-up ≈ 2 s, then ≈ 2 s of repeats
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    _no_process_left(proc.pid)
  subprocess.run(args + ["--resume"], check=True, stdout=subprocess.DEVNULL,
                 stderr=subprocess.DEVNULL)
  for a, b in zip(_rows(reference4), _rows(out)):
    pd.testing.assert_frame_equal(a, b)


@pytest.mark.slow
def test_ctrl_c_stops_the_run_and_keeps_finished_repeats(reference, tmp_path):
  out = str(tmp_path / "interrupted")
  args = _cli(out, repeats=8)
  proc = _start(args, stderr=subprocess.PIPE)
  _wait_for(lambda: store.done_repeats(out))   # a state, not a time window
  os.killpg(proc.pid, signal.SIGINT)   # what a terminal's Ctrl-C sends
  _, err = proc.communicate(timeout=60)
  assert proc.returncode == 130 and b"--resume" in err
  assert b"Traceback" not in err   # one line (after the progress lines), no traceback
  assert err.decode().strip().splitlines()[-1].startswith("run: interrupted"), err
  _no_process_left(proc.pid)
  # Queued repeats are cancelled, not run for nobody: the run stopped short of 8.
  assert len(store.done_repeats(out)) < 8
  subprocess.run(args + ["--resume"], check=True, stdout=subprocess.DEVNULL,
                 stderr=subprocess.DEVNULL)
  assert store.done_repeats(out) == set(range(8))
  ref_trials, _ = _rows(reference[0])
  trials, _ = _rows(out)
  pd.testing.assert_frame_equal(ref_trials, trials[trials.repeat < 3]
                                .reset_index(drop=True))


def test_sigint_to_the_run_alone_stops_its_workers_and_keeps_finished_repeats(tmp_path):
  """kill -INT of the run's process only (its workers get nothing): it stops them,
  says so in one line, exits 130 and leaves no process behind."""
  out = str(tmp_path / "sigint")
  args = _cli(out, repeats=4, workers=2)
  proc = _start(args, stderr=subprocess.PIPE)
  _wait_for(lambda: _running(out))   # workers are inside a repeat
  start = time.time()
  os.kill(proc.pid, signal.SIGINT)
  _, err = proc.communicate(timeout=60)
  assert time.time() - start < 10.0   # not the rest of a repeat
  assert proc.returncode == 130 and b"--resume" in err and b"Traceback" not in err
  assert err.decode().strip().splitlines()[-1].startswith("run: interrupted"), err
  _no_process_left(proc.pid)


def test_existing_directory_and_changed_flags_are_refused(reference):
  out, _ = reference
  with pytest.raises(ValueError, match="exists and is not empty.*--resume"):
    run.run_batch(dict(FLAGS), out)
  with pytest.raises(ValueError, match="other flags.*seed"):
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
  out = tmp_path / "z"
  result = subprocess.run(
      [sys.executable, "-m", "stepover_suite.run", "--task=single_ap",
       f"--initial_state={tmp_path / 'none'}", f"--output_dir={out}"],
      capture_output=True, text=True)
  error = result.stderr.strip().splitlines()[-1]
  assert result.returncode == 2 and "has no learner state for repeat 0" in error
  assert not out.exists()


def test_trace_table_for_a_cell(tmp_path):
  out, _ = _batch(tmp_path, "traced", repeats=1, trace_cell="9,11")
  traces = pd.read_parquet(os.path.join(out, "traces.parquet"))
  assert set(traces["cell_i"]) == {9} and set(traces["cell_j"]) == {11}
  assert {"r", "h", "d", "o", "g", "x", "w", "bl", "mu", "delta"} <= set(traces.columns)


def test_seeds_are_stable_in_the_number_of_repeats():
  assert spec_lib.repeat_seeds(0, 5)[:3] == spec_lib.repeat_seeds(0, 3)


def test_dask_executor_gives_the_rows_of_the_process_executor(reference, tmp_path):
  pytest.importorskip("dask.distributed")
  out = str(tmp_path / "dask")
  run.run_batch(dict(FLAGS), out, workers=2, executor="dask")
  for a, b in zip(_rows(reference[0]), _rows(out)):
    pd.testing.assert_frame_equal(a, b)


def test_batches_on_one_pool_give_each_batch_its_own_rows(reference, tmp_path):
  other = dict(FLAGS, task="paired_disjoint", repeats=1)
  tables = run.run_batches([(FLAGS, str(tmp_path / "a")), (other, str(tmp_path / "b"))],
                           workers=2)
  assert [set(t["task"]) for t in tables] == [{"single_ap"}, {"paired_disjoint"}]
  ref_trials, ref_strides = _rows(reference[0])
  trials, strides = _rows(str(tmp_path / "a"))
  pd.testing.assert_frame_equal(trials, ref_trials)
  pd.testing.assert_frame_equal(strides, ref_strides)


def test_a_batch_started_from_another_s_learners_continues_them(reference, tmp_path):
  source, _ = reference
  for r in range(3):   # every learner batch saves its learners
    with np.load(store.state_path(source, r), allow_pickle=False) as data:
      assert "w" in data.files
  out = str(tmp_path / "from")
  fresh = str(tmp_path / "fresh")
  flags = dict(FLAGS, task="random_psl_n6", repeats=2, trials=2)
  run.run_batches([(dict(flags, initial_state=source), out), (flags, fresh)],
                  workers=2)
  trials = pd.read_parquet(os.path.join(out, "trials.parquet"))
  # Repeat 1 by hand: a fresh learner loaded with the source's repeat 1.
  job = spec_lib.RepeatJob("random_psl_n6", "learning", 1,
                           spec_lib.repeat_seeds(7, 2)[1], 2, 0.3)
  env = worker.environment(job)
  ctrl = controllers.make("learning", env)
  rows, _ = experiment.run_trials(
      env, ctrl, on_fresh_learner=lambda c: c.load(store.state_path(source, 1)))
  mine = pd.DataFrame(rows)
  theirs = trials[trials["repeat"] == 1].reset_index(drop=True)
  for column in ("outcome", "n_detections", "approach_mu", "delta"):
    assert list(mine[column]) == list(theirs[column])
  # ... and not what a fresh learner does (its forward model flags the opening walk).
  fresh_trials = pd.read_parquet(os.path.join(fresh, "trials.parquet"))
  assert list(fresh_trials["n_detections"]) != list(trials["n_detections"])


def test_a_batch_chained_in_one_call_waits_for_its_source(tmp_path):
  source, out = str(tmp_path / "src"), str(tmp_path / "dep")
  flags = dict(FLAGS, repeats=2)
  # A source must come before the batches that start from it.
  with pytest.raises(ValueError, match="has no learner state for repeats 0, 1"):
    run.run_batches([(dict(flags, initial_state=source), out), (flags, source)],
                    workers=2)
  assert not os.path.exists(out) and not os.path.exists(source)
  run.run_batches([(flags, source), (dict(flags, initial_state=source), out)],
                  workers=2)
  assert store.done_repeats(out) == {0, 1}
  # Killed between a source repeat's state and its trials part: that state is not
  # used until the repeat is run again.
  os.remove(store.part_path(source, 1, "trials"))
  os.remove(store.part_path(out, 1, "trials"))
  with pytest.raises(ValueError, match="has no learner state for repeat 1 of"):
    run.run_batches([(dict(flags, initial_state=source), out)], resume=True)
  run.run_batches([(flags, source), (dict(flags, initial_state=source), out)],
                  resume=True, workers=2)
  assert store.done_repeats(out) == {0, 1} == store.done_repeats(source)


def test_a_four_leg_batch_writes_the_legs_table(tmp_path):
  out = str(tmp_path / "cross")
  run.run_batch({"task": "cross_single_ap", "controller": "crossing", "repeats": 2,
                 "trials": 1, "seed": 7, "base_distance": 0.4}, out, workers=2)
  legs = pd.read_parquet(os.path.join(out, "legs.parquet"))
  assert list(legs.columns) == list(experiment.LEG_COLUMNS)
  # Two repeats, one obstacle trial each (the opening walk has no bar), four legs.
  assert len(legs) == 2 * 4 and set(legs["trial"]) == {1}
  assert set(legs["outcome"]) <= {"clean", "collision", "short"}
  one_leg = str(tmp_path / "one")
  run.run_batch(dict(FLAGS, repeats=1), one_leg, workers=1)
  assert not os.path.exists(os.path.join(one_leg, "legs.parquet"))


def test_params_and_task_options_reach_the_controller_and_the_task(tmp_path):
  out, trials = _batch(tmp_path, "ablation", repeats=1, params="th=0.04",
                       task_options="start_jitter=0")
  meta = json.load(open(os.path.join(out, "run.json")))
  assert meta["flags"]["params"] == "th=0.04"
  assert meta["flags"]["task_options"] == "start_jitter=0"
  # th 4 cm: the 0.85 cm bar is never seen.
  assert trials.loc[trials["trial"] > 0, "n_detections"].sum() == 0


def test_a_bad_scheduler_fails_fast_in_one_line_and_leaves_no_directory(tmp_path):
  pytest.importorskip("dask.distributed")
  out = tmp_path / "unreachable"
  start = time.time()
  result = subprocess.run(
      [sys.executable, "-m", "stepover_suite.run", "--task=single_ap", "--trials=1",
       "--executor=dask", "--scheduler=tcp://127.0.0.1:9", f"--output_dir={out}"],
      capture_output=True, text=True)
  assert result.returncode != 0 and time.time() - start < 30
  assert "Cannot reach the dask scheduler at 'tcp://127.0.0.1:9'" in result.stderr
  assert "Traceback" not in result.stderr
  assert not out.exists()   # a plain rerun is not refused


def test_scheduler_without_dask_is_refused(tmp_path):
  result = subprocess.run(
      [sys.executable, "-m", "stepover_suite.run", "--task=single_ap",
       "--scheduler=tcp://127.0.0.1:9", f"--output_dir={tmp_path / 'x'}"],
      capture_output=True, text=True)
  assert result.returncode != 0 and "--scheduler needs --executor=dask" in result.stderr
  with pytest.raises(ValueError, match="--scheduler needs --executor=dask"):
    run.run_batch(dict(FLAGS), str(tmp_path / "y"), scheduler="tcp://127.0.0.1:9")


def test_a_run_that_fails_before_its_first_repeat_leaves_no_directory(tmp_path,
                                                                      monkeypatch):
  out = tmp_path / "failed"

  def broken(job):
    raise RuntimeError("no environment")
  monkeypatch.setattr(worker, "environment", broken)
  with pytest.raises(RuntimeError, match="no environment"):
    run.run_batch(dict(FLAGS), str(out))
  assert not out.exists()


def test_the_console_script_help_lists_its_flags():
  script = os.path.join(os.path.dirname(sys.executable), "stepover-run")
  if not os.path.exists(script):
    pytest.skip("stepover-run is not installed beside this Python")
  result = subprocess.run([script, "--help"], capture_output=True, text=True)
  for flag in ("--task", "--repeats", "--output_dir", "--[no]resume", "--video_trials"):
    assert flag in result.stdout + result.stderr, flag


def test_dask_runs_print_no_info_logs(tmp_path):
  pytest.importorskip("dask.distributed")
  result = subprocess.run(
      [sys.executable, "-m", "stepover_suite.run", "--task=single_ap", "--trials=1",
       "--repeats=1", "--base_distance=0.3", "--executor=dask", "--workers=1",
       f"--output_dir={tmp_path / 'd'}"], capture_output=True, text=True, check=True)
  assert " - INFO - " not in result.stderr and "distributed." not in result.stderr
  assert "[stepover run]" in result.stderr
