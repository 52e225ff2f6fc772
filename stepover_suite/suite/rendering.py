"""Offscreen rendering, set up only when something is filmed.

`import stepover_suite` leaves dm_control without a renderer on a machine without a
display (`common.display.quiet_default`). `ensure_offscreen()`, called before the
first frame is rendered: if dm_control has no renderer (or GLFW without a display) it
loads EGL, or else OSMesa, into dm_control; when neither starts it raises
`RenderingError` with one line saying what to install and set.
"""

import os

from stepover_suite.common import display
_HINT = ("install Debian's libegl1 (EGL; with Mesa it renders in software) or "
         "libosmesa6 (OSMesa), then set MUJOCO_GL=egl or MUJOCO_GL=osmesa")


class RenderingError(RuntimeError):
  """No offscreen OpenGL backend could be started."""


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
  headless = display.headless()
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
