"""Offscreen rendering, set up only when something is filmed.

dm_control picks its OpenGL backend when it is first imported: with `MUJOCO_GL` unset
it tries GLFW first, which on a machine without a display prints a `GLFWError` warning
for every command, whether or not anything is rendered; `MUJOCO_GL=egl` fails at import
where EGL cannot start, even for runs that never render.

- `quiet_default()`, called by the suite's command-line programs before dm_control is
  imported: with `MUJOCO_GL` unset and no display, it sets `MUJOCO_GL=disable`, so that
  nothing about rendering is tried or printed.
- `ensure_offscreen()`, called before the first frame is rendered: if dm_control has no
  renderer (or GLFW without a display) it loads EGL, or else OSMesa, into dm_control;
  when neither starts it raises `RenderingError` with one line saying what to install
  and set.
"""

import os

_DISPLAY_VARS = ("DISPLAY", "WAYLAND_DISPLAY")
_HINT = ("install Debian's libegl1 (EGL; with Mesa it renders in software) or "
         "libosmesa6 (OSMesa), then set MUJOCO_GL=egl or MUJOCO_GL=osmesa")


class RenderingError(RuntimeError):
  """No offscreen OpenGL backend could be started."""


def quiet_default(environ=os.environ):
  """Sets `MUJOCO_GL=disable` if it is unset and there is no display (before dm_control
  is imported). Returns the value it set, or None."""
  if environ.get("MUJOCO_GL") is None and not any(environ.get(v) for v in _DISPLAY_VARS):
    environ["MUJOCO_GL"] = "disable"
    return "disable"
  return None


def _load(backend):
  """The context class of `backend` ('egl' or 'osmesa'); raises on failure."""
  if backend == "egl":
    from dm_control._render.pyopengl import egl_renderer  # pylint: disable=g-import-not-at-top
    return egl_renderer.EGLContext
  from dm_control._render.pyopengl import osmesa_renderer  # pylint: disable=g-import-not-at-top
  return osmesa_renderer.OSMesaContext


def ensure_offscreen():
  """Makes sure dm_control can render; returns the backend's name.

  Raises:
    RenderingError: neither EGL nor OSMesa could be started.
  """
  from dm_control import _render  # pylint: disable=g-import-not-at-top
  from dm_control._render import constants  # pylint: disable=g-import-not-at-top
  headless = not any(os.environ.get(v) for v in _DISPLAY_VARS)
  usable = _render.BACKEND not in (None,) + constants.NO_RENDERER and not (
      headless and _render.BACKEND in constants.GLFW)   # GLFW needs a display
  if usable:
    return _render.BACKEND
  errors = []
  for backend in ("egl", "osmesa"):
    platform = os.environ.get("PYOPENGL_PLATFORM")
    if platform and platform != backend:
      errors.append(f"{backend}: PYOPENGL_PLATFORM is {platform!r}")
      continue
    try:
      context = _load(backend)
    except Exception as e:  # pylint: disable=broad-except
      errors.append(f"{backend}: {_first_line(e)}")
      if not platform:   # the failed import may have claimed PyOpenGL's platform
        os.environ.pop("PYOPENGL_PLATFORM", None)
      continue
    _render.Renderer, _render.BACKEND = context, backend
    _render.USING_GPU = backend == "egl"
    return backend
  raise RenderingError("Cannot render offscreen (" + "; ".join(errors) + "): " + _HINT +
                       ".")


def _first_line(error):
  text = str(error).strip()
  return f"{type(error).__name__}: {text.splitlines()[0]}" if text else type(error).__name__


def render_error(error):
  """A `RenderingError` with one line for an exception raised while rendering."""
  return RenderingError(f"Rendering failed ({_first_line(error)}): {_HINT}.")
