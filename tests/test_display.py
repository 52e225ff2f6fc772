"""The library is quiet without a display: dm_control's GL backend is chosen only when
something renders."""

import os
import subprocess
import sys

from stepover_suite.common import display


def test_quiet_default_only_without_a_display_and_a_choice():
  assert display.quiet_default({}) == "disable"
  assert display.quiet_default({"DISPLAY": ":0"}) is None
  assert display.quiet_default({"MUJOCO_GL": "egl"}) is None
  assert display.headless({}) and not display.headless({"WAYLAND_DISPLAY": "w"})


def test_importing_the_suite_without_a_display_prints_nothing():
  env = {k: v for k, v in os.environ.items()
         if k not in ("DISPLAY", "WAYLAND_DISPLAY", "MUJOCO_GL", "PYOPENGL_PLATFORM")}
  result = subprocess.run(
      [sys.executable, "-c", "from stepover_suite import suite, controllers\n"
       "suite.load('stepover', 'walk', task_kwargs={'distance': 0.05}).reset()"],
      env=env, capture_output=True, text=True, check=True)
  assert result.stderr == "", result.stderr
