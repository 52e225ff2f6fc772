"""A batch run's directory: refused in one line when it cannot be used."""

import os

import pytest

from stepover_suite.runner import store


def test_an_output_directory_that_cannot_be_made_is_refused(tmp_path):
  blocker = tmp_path / "file"
  blocker.write_text("x")
  with pytest.raises(store.RunDirError, match="is a file, not a directory"):
    store.check_writable(str(blocker))
  with pytest.raises(store.RunDirError, match="cannot be made: .* is a file"):
    store.check_writable(str(blocker / "sub" / "run"))
  store.check_writable(str(tmp_path / "new" / "run"))   # to be made: fine
  assert not os.path.exists(tmp_path / "new")


def test_resume_only_into_a_run_with_the_same_flags(tmp_path):
  out = str(tmp_path / "run")
  assert store.prepare_output(out, {"seed": 1, "repeats": 1}, resume=False)
  with pytest.raises(store.RunDirError, match="exists and is not empty"):
    store.prepare_output(out, {"seed": 1, "repeats": 1}, resume=False)
  with pytest.raises(store.RunDirError, match="seed: was 1, now 2"):
    store.prepare_output(out, {"seed": 2, "repeats": 1}, resume=True)
  assert store.prepare_output(out, {"seed": 1, "repeats": 1}, resume=True) is False
  assert isinstance(store.RunDirError("x"), ValueError)


def test_a_run_counts_as_started_once_its_run_json_is_written(tmp_path):
  out = str(tmp_path / "run")
  assert not store.started(out)
  store.prepare_output(out, {"seed": 1, "repeats": 2}, resume=False)
  assert store.started(out) and store.done_repeats(out) == set()   # none merged yet
