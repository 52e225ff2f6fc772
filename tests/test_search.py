"""The parameter search: runs, resumes after SIGKILL to the same evaluations, is
seeded, gives the same rows on both executors, and refuses a bad --space."""

import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

pytest.importorskip("optuna")

from stepover_suite.studies import search  # pylint: disable=g-import-not-at-top,wrong-import-position

SPACE = ["alpha_stm:1e2:1e5:log", "gain_a:200:3000:log"]
WEIGHTS = "single_ap_failed=1,single_ap_unclean_after=10"


def _table(out):
  table = pd.read_parquet(os.path.join(out, "evaluations.parquet"))
  return table.drop(columns="wall_time_s").sort_values("number").reset_index(drop=True)


def _cli(out, evaluations=4, seed=0):
  return [sys.executable, "-m", "stepover_suite.search", f"--output_dir={out}",
          *[f"--space={s}" for s in SPACE], f"--weights={WEIGHTS}",
          f"--evaluations={evaluations}", "--seeds=1", "--workers=2", f"--seed={seed}",
          "--quick"]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
  out = str(tmp_path_factory.mktemp("search") / "a")
  subprocess.run(_cli(out), check=True, capture_output=True)
  return out


@pytest.mark.slow
def test_a_search_of_four_evaluations_writes_its_tables(uninterrupted):
  table = _table(uninterrupted)
  assert list(table["number"]) == [0, 1, 2, 3]
  assert {"alpha_stm", "gain_a", "single_ap_failed", "single_ap_unclean_after",
          "objective", "seeds"} <= set(table.columns)
  assert table["objective"].notna().all()
  assert os.path.exists(os.path.join(uninterrupted, "best.json"))


@pytest.mark.slow
def test_the_same_seed_gives_the_same_evaluations_another_seed_others(uninterrupted,
                                                                      tmp_path):
  again = str(tmp_path / "again")
  search.run_search(again, SPACE, WEIGHTS, 4, [1], seed=0, workers=2, quick=True)
  pd.testing.assert_frame_equal(_table(uninterrupted), _table(again))
  other = str(tmp_path / "other")
  search.run_search(other, SPACE, WEIGHTS, 4, [1], seed=1, workers=2, quick=True)
  assert not _table(other)["alpha_stm"].equals(_table(uninterrupted)["alpha_stm"])


@pytest.mark.slow
def test_sigkill_half_way_then_resume_gives_the_uninterrupted_evaluations(
    uninterrupted, tmp_path):
  out = str(tmp_path / "killed")
  proc = subprocess.Popen(_cli(out), stdout=subprocess.DEVNULL,
                          stderr=subprocess.DEVNULL, start_new_session=True)
  path = os.path.join(out, "evaluations.parquet")
  deadline = time.time() + 120
  while not (os.path.exists(path) and len(pd.read_parquet(path)) >= 2):
    assert time.time() < deadline and proc.poll() is None
    time.sleep(0.02)
  os.kill(proc.pid, signal.SIGKILL)   # during the second batch
  proc.wait()
  assert len(pd.read_parquet(path)) < 4
  resumed = subprocess.run(_cli(out) + ["--resume"], capture_output=True, text=True)
  assert resumed.returncode == 0, resumed.stderr[-3000:]   # the cause, if it fails
  pd.testing.assert_frame_equal(_table(uninterrupted), _table(out))


@pytest.mark.slow
def test_dask_and_process_executors_give_the_same_rows(uninterrupted, tmp_path):
  pytest.importorskip("dask.distributed")
  out = str(tmp_path / "dask")
  search.run_search(out, SPACE, WEIGHTS, 4, [1], seed=0, workers=2, executor="dask",
                    quick=True)
  pd.testing.assert_frame_equal(_table(uninterrupted), _table(out))


@pytest.mark.parametrize("space, message", [
    ("alpha_stm", "name:low:high"),
    ("alpha_stm:1:x", "low and high must be numbers"),
    ("alpha_stm:5:1", "finite low < high"),
    ("alpha_stm:0:10:log", "log range needs low > 0"),
    ("speed:1:2", "Unknown parameter 'speed'; allowed: .*alpha_stm"),
    ("alpha_stm:-1:10", "outside what alpha_stm allows.*positive number"),
    ("column_rule:cap|round", "column_rule takes cap\\|normalize"),
    ("gate_reflex:1:2", "takes choices"),
])
def test_a_bad_space_is_refused_with_what_is_allowed(space, message):
  with pytest.raises(ValueError, match=message):
    search.parse_space(space)


def test_the_command_line_refuses_a_bad_space_in_one_line(tmp_path):
  result = subprocess.run([sys.executable, "-m", "stepover_suite.search",
                           f"--output_dir={tmp_path / 'x'}", "--space=speed:1:2"],
                          capture_output=True, text=True)
  assert result.returncode != 0 and "Unknown parameter 'speed'" in result.stderr
  assert "Traceback" not in result.stderr


@pytest.mark.slow
def test_the_report_is_on_held_out_seeds_only(uninterrupted):
  with pytest.raises(ValueError, match="were tuning seeds"):
    search.report(uninterrupted, [1], quick=True)
  out = search.report(uninterrupted, [5], quick=True)
  assert out["report_seeds"] == [5] and out["tuning_seeds"] == [1]
  assert set(out["metrics"]) == {"best", "defaults"}
  assert "random_unclean_last" in out["metrics"]["best"]   # a condition not tuned on


@pytest.mark.slow
def test_an_existing_search_is_resumed_only_with_its_own_flags(uninterrupted):
  with pytest.raises(ValueError, match="exists and is not empty.*--resume"):
    search.run_search(uninterrupted, SPACE, WEIGHTS, 4, [1], quick=True)
  with pytest.raises(ValueError, match="other flags.*evaluations"):
    search.run_search(uninterrupted, SPACE, WEIGHTS, 6, [1], quick=True, resume=True)


def test_a_journal_cut_by_a_kill_is_repaired_on_resume(tmp_path):
  path = str(tmp_path / "study.journal")
  with open(path, "wb") as f:
    f.write(b'{"op_code":0}\n{"op_code":1}\n{"op_code":5,"tri')
  os.symlink(path, path + ".lock")
  done = search.repair_journal(path)
  assert open(path, "rb").read() == b'{"op_code":0}\n{"op_code":1}\n'
  assert not os.path.lexists(path + ".lock")
  assert len(done) == 2
  assert search.repair_journal(path) == []   # a whole journal is left alone


def test_a_trial_cut_between_its_ask_and_its_suggests_is_completed_as_drawn(tmp_path):
  dims = [search.parse_space(s) for s in SPACE]
  (tmp_path / "full").mkdir()
  (tmp_path / "cut").mkdir()
  full = search.Search(str(tmp_path / "full"), dims, {"single_ap_failed": 1.0}, 3, (20,))
  full._ask(0)   # pylint: disable=protected-access
  want = full._states()[0].params   # pylint: disable=protected-access
  cut = search.Search(str(tmp_path / "cut"), dims, {"single_ap_failed": 1.0}, 3, (20,))
  cut.study.sampler = search._sampler("cmaes", 0, 0, len(dims))   # pylint: disable=protected-access
  trial = cut.study.ask()
  search.suggest(trial, dims[0])   # killed here: the second parameter never written
  partial = cut._states()[0]   # pylint: disable=protected-access
  assert set(partial.params) == {dims[0].name}
  cut._complete(partial)   # pylint: disable=protected-access
  assert cut._states()[0].params == want   # pylint: disable=protected-access
