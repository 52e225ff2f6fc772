"""The progress line: trials of running and finished repeats, time left with filming."""

import io
import json

import pandas as pd

from stepover_suite.runner import progress


def test_progress_counts_trials_of_running_and_finished_repeats(tmp_path):
  running = tmp_path / "r1.progress"
  running.write_text('{"trial": 0, "outcome": "none", "wall_s": 1.0}\n'
                     '{"trial": 1, "outcome": "clean", "wall_s": 1.0}\n'
                     '{"trial": 2, "outcome": "collision", "wall_s": 1.0}\n'
                     '{"trial": 3, "outc')   # cut mid-line by a kill
  stream = io.StringIO()
  p = progress.Progress({0: (4, frozenset()), 1: (4, frozenset())},
                        progress_path=lambda key: str(tmp_path / f"r{key}.progress"),
                        stream=stream)
  finished = pd.DataFrame({"trial": range(4), "wall_time_s": 1.0,
                           "obstacle_height_m": [0.0, 0.0085, 0.0085, 0.0085],
                           "outcome": ["none", "clean", "clean", "short"]})
  p.finish(0, finished)
  line = stream.getvalue().strip().splitlines()[-1]
  # 4 finished + 3 running of 8; 3 clean of 5 obstacle trials.
  assert "7/8 trials" in line and "1/2 repeats written" in line
  assert "clean 60.0% of 5 obstacle trials" in line and "min left" in line


def test_time_left_weighs_the_filmed_trials_still_to_run(tmp_path):
  def line(done, filmed):
    p = progress.Progress({0: (10, frozenset(filmed))},
                          progress_path=lambda key: str(tmp_path / "none"))
    return p.line({0: done}, p._start + 100.0)  # pylint: disable=protected-access
  plain = [{"trial": k, "outcome": "clean", "wall_s": 1.0} for k in range(5)]
  # Five 1 s trials took 100 s of run time: five more plain ones take ≈ 100 s more.
  assert "~1.7 min left" in line(plain, filmed=())
  # Trial 1 was filmed and cost 9 s; two filmed trials (8, 9) and three plain remain.
  filmed = [dict(r, wall_s=9.0 if r["trial"] == 1 else 1.0) for r in plain]
  text = line(filmed, filmed=(1, 8, 9))
  # done work 13 s in 100 s; left 3 x 1 + 2 x 9 = 21 s of work: 161.5 s.
  assert "~2.7 min left (filming 2 trials)" in text
  assert "not yet timed" in line(plain, filmed=(8,))


def test_a_repeat_start_empties_its_progress_file(tmp_path):
  path = str(tmp_path / "p.progress")
  progress.note(path, {"trial": 0, "outcome": "none", "wall_s": 1.0})
  progress.note(path)
  assert progress.read(path) == []
  progress.note(path, {"trial": 0, "outcome": "clean", "wall_s": 2.0})
  assert [json.dumps(r) for r in progress.read(path)] == [
      '{"trial": 0, "outcome": "clean", "wall_s": 2.0}']
