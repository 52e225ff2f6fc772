"""Videos of chosen trials: the mp4 is written and filming changes no result."""

import os
import subprocess
import sys

import pandas as pd
import pytest

from stepover_suite.runner import video

imageio = pytest.importorskip("imageio")

_ENV = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "MUJOCO_GL")}
_PROBE = ("from stepover_suite.suite import rendering; "
          "from stepover_suite import suite; "
          "env = suite.load('stepover', 'walk', task_kwargs={'distance': 0.1}); "
          "env.reset(); rendering.ensure_offscreen(); env.physics.render(16, 16)")


@pytest.fixture(scope="module")
def egl():
  probe = subprocess.run([sys.executable, "-c", _PROBE], env=_ENV, capture_output=True,
                         text=True, check=False)
  if probe.returncode != 0:
    pytest.skip("no EGL rendering on this machine: " + probe.stderr.strip()[-200:])


def test_parse_trials():
  assert video.parse_trials("3,10") == {3, 10}
  assert video.parse_trials(None) == frozenset()
  for bad in ("a", "1,-2", "1.5"):
    with pytest.raises(ValueError, match="trial"):
      video.parse_trials(bad)


def _run(out, extra=()):
  subprocess.run([sys.executable, "-m", "stepover_suite.run", "--task=single_ap",
                  "--repeats=1", "--trials=2", "--seed=3", "--workers=1",
                  "--base_distance=0.3", f"--output_dir={out}", *extra],
                 env=_ENV, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
  return pd.read_parquet(os.path.join(out, "trials.parquet")).drop(columns="wall_time_s")


@pytest.mark.slow
def test_video_of_a_trial_is_written_and_changes_nothing(egl, tmp_path):
  filmed = _run(tmp_path / "filmed", ["--video_trials=1"])
  plain = _run(tmp_path / "plain")
  pd.testing.assert_frame_equal(filmed, plain)
  path = tmp_path / "filmed" / "videos" / "repeat00000_trial00001.mp4"
  frames = imageio.mimread(str(path), memtest=False)
  sim_time = filmed.loc[filmed["trial"] == 1, "sim_time_s"].item()
  # The default frame rate (rounded to whole 8 ms control steps), of the default size,
  # not blank.
  rate = 1.0 / (max(1, round(1.0 / (video.DEFAULT_FPS * 0.008))) * 0.008)
  assert abs(len(frames) - rate * sim_time) <= 2
  assert frames[0].shape[:2] == video.DEFAULT_SIZE
  assert frames[-1].std() > 5
  # The tracking camera looks down at the robot: the top third of a frame is floor
  # and robot, not the black beyond the floor.
  top = frames[len(frames) // 2][:frames[0].shape[0] // 3]
  assert (top.max(axis=2) < 10).mean() < 0.5
  assert not (tmp_path / "filmed" / "videos" / "repeat00000_trial00000.mp4").exists()
