"""Rendering is set up only when filming; without a display nothing warns; a missing
backend is one line that says what to install and set."""

import os
import subprocess
import sys



def _env(**overrides):
  env = {k: v for k, v in os.environ.items()
         if k not in ("DISPLAY", "WAYLAND_DISPLAY", "MUJOCO_GL", "PYOPENGL_PLATFORM")}
  env.update(overrides)
  return env


def test_a_command_without_a_display_prints_no_rendering_warning(tmp_path):
  result = subprocess.run(
      [sys.executable, "-m", "stepover_suite.demo", "--trials=1",
       f"--output_dir={tmp_path / 'demo'}"], env=_env(), capture_output=True, text=True,
      check=True)
  for word in ("GLFW", "DISPLAY", "EGL", "OpenGL"):
    assert word not in result.stderr, result.stderr


def test_no_backend_is_one_line_naming_the_fix():
  code = ("from stepover_suite.suite import rendering\n"
          "try:\n"
          "  rendering.ensure_offscreen()\n"
          "except rendering.RenderingError as e:\n"
          "  print(e)\n")
  # A PyOpenGL platform that is neither EGL nor OSMesa: both backends are refused.
  result = subprocess.run([sys.executable, "-c", code],
                          env=_env(MUJOCO_GL="disable", PYOPENGL_PLATFORM="glx"),
                          capture_output=True, text=True, check=True)
  lines = result.stdout.strip().splitlines()
  assert len(lines) == 1 and lines[0].startswith("Cannot render offscreen")
  assert "MUJOCO_GL=egl" in lines[0] and "libosmesa6" in lines[0]
  assert "Traceback" not in result.stderr
