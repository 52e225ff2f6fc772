"""The benchmark scripts of the checkout run on every task they accept."""

import os
import subprocess
import sys

import pytest

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_LEARNING = os.path.join(_ROOT, "benchmarks", "learning.py")

pytestmark = pytest.mark.skipif(not os.path.exists(_LEARNING),
                                reason="needs the checkout's benchmarks/")


def test_learning_benchmark_summarises_a_random_psl_task(tmp_path):
  result = subprocess.run(
      [sys.executable, _LEARNING, "--tasks=random_psl_n6", "--seeds=1", "--workers=1",
       "--num_trials=3", f"--output_dir={tmp_path}"], capture_output=True, text=True,
      timeout=300)
  assert result.returncode == 0, result.stderr[-2000:]
  assert "random_psl_n6 (learning)" in result.stdout and "seed 0:" in result.stdout
  assert (tmp_path / "random_psl_n6.csv").exists()


def test_learning_benchmark_refuses_an_unknown_task(tmp_path):
  result = subprocess.run([sys.executable, _LEARNING, "--tasks=hop",
                           f"--output_dir={tmp_path}"], capture_output=True, text=True)
  assert result.returncode != 0 and "--tasks must name tasks" in result.stderr


def test_perception_benchmark_sees_the_bar_after_one_walk():
  script = os.path.join(_ROOT, "benchmarks", "perception.py")
  result = subprocess.run(
      [sys.executable, script, "--gaits=default", "--heights=0.0085", "--approaches=2",
       "--warmup_walks=1", "--flat_walks=1", "--workers=1"], capture_output=True,
      text=True, timeout=300)
  assert result.returncode == 0, result.stdout + result.stderr[-2000:]
  row = [l for l in result.stdout.splitlines() if l.startswith("default")][0]
  assert row.endswith("ok") and "PASS" in result.stdout


def _script(name, *args, timeout=300):
  result = subprocess.run([sys.executable, os.path.join(_ROOT, "benchmarks", name),
                           *args], capture_output=True, text=True, timeout=timeout)
  assert result.returncode == 0, result.stdout + result.stderr[-2000:]
  return result.stdout


def test_high_swing_benchmark_finds_a_clean_window_for_a_hind_leg():
  out = _script("high_swing.py", "--legs=LH", "--mus=625", "--knees=3", "--holds=0",
                "--step=0.01", "--max_gap=0.05")
  row = [l for l in out.splitlines() if l.startswith("LH")][0]
  assert "o" in row.split()[-3] and "window none" not in row


def test_odometry_benchmark_reads_the_trunk_travel_within_two_percent():
  out = _script("odometry.py", "--seeds=60", "--distance=0.6")
  gained = [float(l.split()[3]) for l in out.splitlines()
            if l.split() and l.split()[0] in ("default", "fast", "slow")]
  assert len(gained) == 3 and all(abs(g - 1) < 0.02 for g in gained)


@pytest.mark.slow
def test_crossing_cost_benchmark_prints_a_ratio_per_four_leg_task():
  out = _script("crossing_cost.py", "--trials=1", "--rounds=1", "--replays=2",
                "--breakdown", "--physics", "--split",
                timeout=600)
  for task in ("cross_random_psl_n6", "course", "memory_removed"):
    # The ratio, the parts, the physics replayed and the split.
    assert sum(l.startswith(task) for l in out.splitlines()) == 4
  assert "worst four-leg ratio" in out
  # The same passes by whole trials, and the same chunks in longer blocks: a
  # block's fastest pass costs at least the sum of its chunks' fastest passes.
  whole = out.split("each whole trial its fastest pass instead, median ratios: ")[1]
  assert len(whole.splitlines()[0].split(", ")) == 4
  blocks = out.split("over chunk by chunk: ")[1].splitlines()[0]
  excess = [float(v.rstrip("%")) for part in blocks.split(", ")
            for v in part.split()[1::2]]   # "task +a% / +b%"
  assert len(excess) == 4 and min(excess) >= 0.0
  assert "task.after_step" in out and "the physics step alone" in out
  rows = [l.split() for l in out.split("the physics step alone")[1]
          .split("\n\n")[0].splitlines()[1:] if l.split()]
  physics = [float(row[1]) for row in rows]
  assert len(physics) == 5 and all(5.0 < p < 500.0 for p in physics)   # µs per step
  # Each state replays with the bars as they were: the course's are placed anew in
  # each trial and pruned in it.
  configurations = {row[0]: int(row[-3]) for row in rows}
  assert configurations["course"] > 2 and min(configurations.values()) >= 1
  # The split ran (the replays ended in their trials' states, or the script fails):
  # µs per step of the whole step and of the environment (which is larger is the
  # machine's to say in a run this short).
  split = [l.replace("(", " ").replace(")", " ").split()
           for l in out.split("split (each")[1].splitlines()[2:] if l.split()]
  assert len(split) == 5
  for row in split:
    whole, env = float(row[1]), float(row[3])
    assert 5.0 < env < 500.0 and 5.0 < whole < 500.0


def test_course_failures_benchmark_reports_every_bar():
  out = _script("course_failures.py", "--seeds=60", "--trials=1", "--last=1")
  lines = out.splitlines()
  gap_table = next(k for k, l in enumerate(lines)
                   if l.startswith("RF's gap at the reflex"))
  rows = [l for l in lines[:gap_table] if l[:1].isdigit()]
  assert [r.split(" | ")[0] for r in rows] == ["0", "1", "2", "3", "4"]
  assert "courses all four clean at every bar" in out
  assert "the trunk in a course" in out and "|yaw|" in out
  # The gap bins, the far-cell bins and the approach-length bins each hold all five
  # approaches.
  far_table = next(k for k, l in enumerate(lines) if l.startswith("far cells in"))
  length_table = next(k for k, l in enumerate(lines) if l.startswith("RF's toe to the"))
  sole = next(k for k, l in enumerate(lines) if l.startswith("RF's sole landings"))
  for table in (lines[gap_table + 1:far_table], lines[far_table + 1:length_table],
                lines[length_table + 1:sole]):
    shares = [float(l.split(" | ")[1].rstrip("%")) for l in table if " | " in l]
    assert shares and sum(shares) == pytest.approx(100, abs=len(shares))
  # The trailing legs: each leg's losses split by RF's outcome at the bar (the five
  # bars between them), and its high swings at RF's clean bars, binned by the gap its
  # planner used: no more than those bars.
  losses = next(k for k, l in enumerate(lines) if l.startswith("trailing leg | bars lost"))
  split = [l.split(" | ") for l in lines[losses + 1:losses + 4]]
  assert [r[0] for r in split] == ["LF", "LH", "RH"]
  clean_bars = {int(r[1].split(" of ")[1].split()[0]) for r in split}
  lost_bars = {int(r[2].split(" of ")[1]) for r in split}
  assert len(clean_bars) == len(lost_bars) == 1
  assert clean_bars.pop() + lost_bars.pop() == 5
  swings = [l.split(" | ") for l in lines[losses + 5:]]
  for leg in ("LF", "LH", "RH"):
    assert sum(int(r[2]) for r in swings if r[0] == leg) <= 5


def test_seen_decay_benchmark_refuses_a_bad_time_constant(tmp_path):
  result = subprocess.run(
      [sys.executable, os.path.join(_ROOT, "benchmarks", "seen_decay.py"),
       f"--output_dir={tmp_path}", "--taus=2,0"], capture_output=True, text=True)
  assert result.returncode != 0
  assert "--taus takes times in s > 0 (inf: no decay), got '0'" in result.stderr
  assert not any(tmp_path.iterdir())   # nothing run


@pytest.mark.slow
def test_terrain_cost_benchmark_prints_a_ratio_per_condition_it_runs():
  names = ("rough_1mm", "slope_-5deg", "faults_drift10mm", "cross_rough_0.5mm")
  out = _script("terrain_cost.py", "--trials=1", "--rounds=1",
                "--only=" + ",".join(names), timeout=900)
  assert "rough_3mm " not in out   # not asked for
  for name in names:
    row = [l for l in out.splitlines() if l.startswith(name + " ")]
    assert len(row) == 1 and "rounds" in row[0], out
  assert "worst heightfield ratio" in out


def test_course_failures_benchmark_refuses_an_unknown_override():
  result = subprocess.run(
      [sys.executable, os.path.join(_ROOT, "benchmarks", "course_failures.py"),
       "--cpg_param=foo=1"], capture_output=True, text=True)
  assert result.returncode != 0 and "Traceback" not in result.stderr
  assert ("--cpg_param wants name=value with a CPGParams field, got 'foo=1'"
          in result.stderr)


def test_memory_error_benchmark_prints_the_bar_s_error_per_height():
  script = os.path.join(_ROOT, "benchmarks", "memory_error.py")
  result = subprocess.run([sys.executable, script, "--heights=0.01", "--trials=2"],
                          capture_output=True, text=True, check=True)
  lines = result.stdout.strip().splitlines()
  starts = [i + 2 for i, line in enumerate(lines) if line.startswith("At ")]
  at_commit, at_hind = lines[starts[0]].split(), lines[starts[1]].split()
  at_stance = [lines[starts[2] + k].split() for k in range(3)]
  assert at_commit[:2] == ["1", "cm"] and int(at_commit[2]) == 2   # both committed
  assert abs(float(at_commit[7])) < 10.0   # the sighting places the bar within 1 cm
  # Both trials' hind legs neared the bar, and the heading keeper's psi follows the
  # trunk's yaw (medians) within a degree.
  assert at_hind[:2] == ["1", "cm"] and int(at_hind[2]) == 2
  yaw, psi = float(at_hind[15]), float(at_hind[19])
  assert abs(yaw - psi) < 1.0 and at_hind[-1].endswith("%")
  # Where each trailing leg's planner measures its gap over the 1 cm bar, the memory
  # places the bar within 1 cm (the windows are 2.8-7.5 cm wide).
  for row, leg in zip(at_stance, ("LF", "LH", "RH")):
    assert row[:3] == ["1", "cm", leg] and 1 <= int(row[3]) <= 2
    assert abs(float(row[4])) < 10.0
  bad = subprocess.run([sys.executable, script, "--heights=-0.01"],
                       capture_output=True, text=True)
  assert bad.returncode != 0 and "--heights takes bar heights in m > 0" in bad.stderr
  bad = subprocess.run([sys.executable, script, "--crossing_params=heading=1"],
                       capture_output=True, text=True)
  assert bad.returncode != 0 and "heading" in bad.stderr.strip().splitlines()[-1]
