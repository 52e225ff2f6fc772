"""Files written whole or not at all."""

import json
import os

import pytest

from stepover_suite.common import files


def test_a_file_is_replaced_whole(tmp_path):
  path = str(tmp_path / "a.json")
  files.write_json(path, {"x": 1})
  files.write_json(path, {"x": 2})
  assert json.load(open(path)) == {"x": 2}
  assert os.listdir(tmp_path) == ["a.json"]   # no temporary file left


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
  path = str(tmp_path / "t.txt")
  files.write_text(path, "old")
  with pytest.raises(RuntimeError):
    with files.atomic_path(path) as tmp:
      open(tmp, "w").write("half")
      raise RuntimeError("killed half way")
  assert open(path).read() == "old" and os.listdir(tmp_path) == ["t.txt"]
