"""The arena's ground off the flat plane: a seeded rough heightfield and its lookup.

`rough_field` draws a smooth Gaussian random surface (white noise filtered by a
Gaussian kernel, in Fourier space) of an asked RMS height and correlation length. The
start of the floor is kept flat (`START_PAD`) and blends into the rough part over
`BLEND`, so that the robot is placed on level ground. `Ground` holds one drawn field
as world heights on a regular grid and answers the height under any point
(`height_at`, bilinear; `grid()` for compiled code).

The paws do not collide with the heightfield itself: each stands on its own pad, a
plane that `place_pads` moves, every physics step, to the ground's tangent plane under
the paw (docs/decisions.md, "Off flat ground": MuJoCo's prism-by-prism heightfield
contacts cost 3-4 times the whole flat step). The heightfield is what the IR beams
and the camera see.
"""

import functools

import numba
import numpy as np

from stepover_suite.common import libm

# The heightfield's extent and resolution, m: the floor plane's 8 m along x, the
# walking strip across y, 5 mm cells (an eighth of the default correlation length).
X_RANGE = (-1.5, 6.5)
HALF_WIDTH = 0.3
CELL = 0.005
START_PAD = 0.25   # m: x below this is flat (the start pose's paws reach 0.12 m)
BLEND = 0.25       # m: over which the roughness rises from 0 to full
# The heightfield's geom spans heights of ±SPAN_SIGMAS RMS heights around z = 0: as
# thin as the ground is rough (MuJoCo tests every geom inside that slab against the
# cells under it).
SPAN_SIGMAS = 6.0
BASE = 0.01        # m: the heightfield's solid thickness below its lowest point


def z_span(rms):
  """The heightfield's height range for an RMS height `rms`, m."""
  return 2.0 * SPAN_SIGMAS * rms


def grid_shape():
  """(rows along y, columns along x) of the heightfield."""
  nx = int(round((X_RANGE[1] - X_RANGE[0]) / CELL)) + 1
  ny = int(round(2 * HALF_WIDTH / CELL)) + 1
  return ny, nx


def grid_axes():
  """(x of each column, y of each row), m."""
  ny, nx = grid_shape()
  return (np.linspace(X_RANGE[0], X_RANGE[1], nx),
          np.linspace(-HALF_WIDTH, HALF_WIDTH, ny))


@functools.lru_cache(maxsize=8)
def _filter(correlation):
  """`rough_field`'s spectral filter for correlation length `correlation` (m), on the
  grid's real FFT (read-only: every episode of a terrain reuses it)."""
  ny, nx = grid_shape()
  # A kernel exp(−r²/(2s²)) gives the covariance exp(−r²/(4s²)): s = ℓ/2.
  s = correlation / 2.0
  kx = 2 * np.pi * np.fft.rfftfreq(nx, CELL)
  ky = 2 * np.pi * np.fft.fftfreq(ny, CELL)
  gain = libm.exp(-0.5 * s * s * (ky[:, None] ** 2 + kx[None, :] ** 2))
  gain.flags.writeable = False
  return gain


def rough_field(rms, correlation, random_state):
  """A smooth random heightfield, m, on `grid_shape()`.

  Args:
    rms: RMS height over the rough part (x ≥ START_PAD + BLEND), m.
    correlation: correlation length ℓ, m: the heights' covariance is
      rms² · exp(−r²/ℓ²).
    random_state: `np.random.RandomState` for the white noise.

  Returns:
    (rows, columns) heights with mean 0 and RMS `rms` over the rough part, flat (0)
    for x < START_PAD.
  """
  ny, nx = grid_shape()
  white = random_state.normal(0.0, 1.0, (ny, nx))
  field = np.fft.irfft2(np.fft.rfft2(white) * _filter(float(correlation)), s=(ny, nx))
  x, _ = grid_axes()
  rough = x >= START_PAD + BLEND
  field -= field[:, rough].mean()
  field *= rms / np.sqrt(np.mean(field[:, rough] ** 2))
  t = np.clip((x - START_PAD) / BLEND, 0.0, 1.0)
  return field * (t * t * (3 - 2 * t))[None, :]   # smoothstep


@numba.njit(cache=True)
def ground_at(heights, x0, y0, inv_cell, x, y):
  """Bilinear height of the grid `heights` (rows along y from `y0`, columns along x
  from `x0`, `1 / inv_cell` m apart) at (x, y), m; the edge value outside."""
  ny, nx = heights.shape
  fx = min(max((x - x0) * inv_cell, 0.0), nx - 1.000001)
  fy = min(max((y - y0) * inv_cell, 0.0), ny - 1.000001)
  i, j = int(fx), int(fy)
  ax, ay = fx - i, fy - j
  return ((1 - ay) * ((1 - ax) * heights[j, i] + ax * heights[j, i + 1])
          + ay * ((1 - ax) * heights[j + 1, i] + ax * heights[j + 1, i + 1]))


# The flat ground as a grid: one cell of zeros.
FLAT_GRID = (np.zeros((2, 2)), 0.0, 0.0, 1.0)


class Ground:
  """One drawn heightfield as world heights, m."""

  def __init__(self, heights, span):
    """`heights`: world heights on `grid_shape()`, m, clipped to ±`span` / 2."""
    self._span = float(span)
    self._heights = np.clip(np.ascontiguousarray(heights, dtype=float), -span / 2,
                            span / 2)
    self._grid = (self._heights, X_RANGE[0], -HALF_WIDTH, 1.0 / CELL)

  @property
  def heights(self):
    return self._heights

  def grid(self):
    """(heights, x0, y0, 1 / cell) for `ground_at` in compiled code."""
    return self._grid

  def height_at(self, x, y):
    """Ground height under (x, y), m."""
    return float(ground_at(*self._grid, float(x), float(y)))

  def under_box(self, x0, x1, y0, y1):
    """(mean, min) ground height over the rectangle [x0, x1] × [y0, y1], m."""
    xs = np.linspace(x0, x1, max(2, int(np.ceil((x1 - x0) / CELL)) + 1))
    ys = np.linspace(y0, y1, max(2, int(np.ceil((y1 - y0) / CELL)) + 1))
    h = np.array([[ground_at(*self._grid, x, y) for x in xs] for y in ys])
    return float(h.mean()), float(h.min())

  def hfield_data(self):
    """The heights as MuJoCo's normalised hfield data (row-major, rows along y)."""
    return ((self._heights + self._span / 2) / self._span).astype(np.float32).ravel()


@numba.njit(cache=True)
def place_pads(geom_xpos, paw_geoms, heights, x0, y0, inv_cell, body_pos, body_quat,
               pad_bodies):
  """Moves each paw's pad (a plane body, rows `pad_bodies` of MuJoCo's body_pos and
  body_quat) to the ground's tangent plane under the paw's centre (`paw_geoms`' rows
  of geom_xpos)."""
  step = 1.0 / inv_cell
  for k in range(paw_geoms.shape[0]):
    g, b = paw_geoms[k], pad_bodies[k]
    x, y = geom_xpos[g, 0], geom_xpos[g, 1]
    h = ground_at(heights, x0, y0, inv_cell, x, y)
    hx = (ground_at(heights, x0, y0, inv_cell, x + step, y)
          - ground_at(heights, x0, y0, inv_cell, x - step, y)) / (2 * step)
    hy = (ground_at(heights, x0, y0, inv_cell, x, y + step)
          - ground_at(heights, x0, y0, inv_cell, x, y - step)) / (2 * step)
    body_pos[b, 0], body_pos[b, 1], body_pos[b, 2] = x, y, h
    # The rotation taking z to the normal (−hx, −hy, 1) / |·|.
    norm = np.sqrt(hx * hx + hy * hy + 1.0)
    nx, ny, nz = -hx / norm, -hy / norm, 1.0 / norm
    w, qx, qy = 1.0 + nz, -ny, nx
    q = np.sqrt(w * w + qx * qx + qy * qy)
    body_quat[b, 0], body_quat[b, 1], body_quat[b, 2], body_quat[b, 3] = (
        w / q, qx / q, qy / q, 0.0)
