"""Whether this machine has a display, and dm_control's GL backend set quietly.

dm_control picks its OpenGL backend when it is first imported: with `MUJOCO_GL` unset
it tries GLFW first, which on a machine without a display prints a `GLFWError` warning
at import, whether or not anything is rendered. `import stepover_suite` calls
`quiet_default()` before anything imports dm_control, so the library and its command
lines are quiet there; `suite.rendering.ensure_offscreen()` loads EGL or OSMesa when a
frame is first rendered.
"""

import os

DISPLAY_VARS = ("DISPLAY", "WAYLAND_DISPLAY")


def headless(environ=os.environ):
  """Whether no display is named in `environ`."""
  return not any(environ.get(v) for v in DISPLAY_VARS)


def quiet_default(environ=os.environ):
  """Sets `MUJOCO_GL=disable` if it is unset and there is no display (before dm_control
  is imported). Returns the value it set, or None."""
  if environ.get("MUJOCO_GL") is None and headless(environ):
    environ["MUJOCO_GL"] = "disable"
    return "disable"
  return None
