"""The chest IR range array (composer Entity; MJCF in `xml/ir_array.xml`).

Ten rangefinders whose beams hit the floor on a line along the walking direction in
front of the right foreleg, sensor 1 nearest, sensor 10 farthest (the paper's Fig. 4).

Observable:
  ir_ranges (10): distance along each beam to the first surface, m. A beam that hits
    nothing (MuJoCo's −1) or hits beyond `max_range` reads `max_range`. This is the only
    place where the no-hit reading is mapped (`map_ranges`).
"""

import math

import numba
import numpy as np
from dm_control import composer
from dm_control import mjcf


from stepover_suite.entities import assets
from stepover_suite.common import constants as names
from stepover_suite.common import libm
from stepover_suite.entities import observables as observables_lib

# Sharp GP2Y0A21-class IR rangers read 10–80 cm; a beam reads at most this.
DEFAULT_MAX_RANGE = 0.8
# Height of the bracket above the floor in the standing pose, m (trunk centre 15.5 cm
# + the mount's 2 cm): the height the default beam pitches were computed for.
STANDING_MOUNT_HEIGHT = 0.175


def map_ranges(raw, max_range):
  """Maps raw rangefinder values to readings: no hit (< 0) or too far → `max_range`.

  In the environment MuJoCo already clamps hits beyond `max_range` (the sensors'
  `cutoff`), so only the no-hit value −1 is left to map; this function maps both.
  """
  raw = np.asarray(raw, dtype=float)
  return np.where((raw < 0.0) | (raw > max_range), max_range, raw)


def beam_axes(hit_distances, mount_height=STANDING_MOUNT_HEIGHT):
  """Beam directions (site z axes) whose floor hits lie `hit_distances` ahead, m.

  Args:
    hit_distances: horizontal distances from the bracket to each beam's floor hit, m.
    mount_height: the bracket's height above the floor, m.

  Returns:
    An (n, 3) array of unit vectors in the bracket frame (x forward, z up).
  """
  d = np.asarray(hit_distances, dtype=float).reshape(-1)
  if np.any(~np.isfinite(d)) or np.any(d <= 0):
    raise ValueError(f"hit_distances must be positive finite metres, got {d!r}.")
  pitch = libm.arctan2(mount_height, d)
  return np.stack([np.cos(pitch), np.zeros_like(pitch), -np.sin(pitch)], axis=1)


def bar_shortening(origins, directions, lo, hi):
  """How much a box shortens each beam against the floor z = 0, m (0 where it does not).

  The geometry behind the oracle detector (`StepOver(oracle=True)`): noise-free and
  exact, for an axis-aligned box.

  Args:
    origins: (n, 3) beam origins, m.
    directions: (n, 3) unit beam directions.
    lo, hi: the box's lower and upper corners, m.

  Returns:
    (n,) floor distance minus box distance along each beam where the beam enters the box
    before it meets the floor, else 0.
  """
  return _bar_shortening(np.asarray(origins, dtype=float),
                         np.asarray(directions, dtype=float),
                         np.asarray(lo, dtype=float), np.asarray(hi, dtype=float))


@numba.njit(cache=True, error_model="numpy")
def _bar_shortening(o, d, lo, hi):
  """`bar_shortening`'s slab test, beam by beam (a division by a zero direction
  component gives ±inf, and 0 · inf counts as outside the slab on neither side)."""
  n = o.shape[0]
  out = np.zeros(n)
  for i in range(n):
    t_near, t_far = -np.inf, np.inf
    for k in range(3):
      inv = 1.0 / d[i, k]
      t1, t2 = (lo[k] - o[i, k]) * inv, (hi[k] - o[i, k]) * inv
      if np.isnan(t1):
        t1 = -np.inf
      if np.isnan(t2):
        t2 = np.inf
      t_near = max(t_near, min(t1, t2))
      t_far = min(t_far, max(t1, t2))
    if d[i, 2] >= 0:
      continue
    t_floor = -o[i, 2] / d[i, 2]
    start = max(t_near, 0.0)
    if t_far >= start and t_near < t_floor:
      out[i] = t_floor - start
  return out


class IRArray(composer.Entity):
  """Ten downward-pitched rangefinders on a bracket."""

  def _build(self, name=names.IR_MODEL, max_range=DEFAULT_MAX_RANGE,
             hit_distances=None, mount_height=STANDING_MOUNT_HEIGHT):
    """Builds the array.

    Args:
      name: model name (the prefix of its MJCF names).
      max_range: reading of a beam that hits nothing, m.
      hit_distances: optional 10 distances ahead of the bracket at which the beams
        should hit the floor in the standing pose, m; default: the MJCF's beams
        (8 to 30 cm ahead, evenly spaced).
      mount_height: bracket height the `hit_distances` refer to, m.
    """
    if not (math.isfinite(max_range) and max_range > 0):
      raise ValueError(f"max_range must be a positive number of metres, got {max_range!r}")
    self._max_range = float(max_range)
    self._mjcf_root = mjcf.from_path(assets.xml_path("ir_array.xml"))
    self._mjcf_root.model = name
    self._sites = tuple(self._mjcf_root.find("site", n) for n in names.IR_SITES)
    self._sensors = tuple(self._mjcf_root.find("sensor", n) for n in names.IR_SENSORS)
    for sensor in self._sensors:
      sensor.cutoff = self._max_range   # MuJoCo clamps hits beyond the range
    if hit_distances is not None:
      axes = beam_axes(hit_distances, mount_height)
      if axes.shape[0] != names.NUM_IR_SENSORS:
        raise ValueError(f"hit_distances needs {names.NUM_IR_SENSORS} values, got "
                         f"{axes.shape[0]}.")
      for site, axis in zip(self._sites, axes):
        site.zaxis = axis
    self._slice = None
    self._sensordata = (None, None)   # (physics, a view of its sensordata)

  def _build_observables(self):
    return IRArrayObservables(self)

  @property
  def mjcf_model(self):
    return self._mjcf_root

  @property
  def max_range(self):
    """Reading of a beam that hits nothing, m."""
    return self._max_range

  @property
  def sites(self):
    return self._sites

  @property
  def sensors(self):
    return self._sensors

  def after_compile(self, physics, random_state):
    del random_state
    self._slice = self._resolve_slice(physics)
    self._sensordata = (physics, physics.data.sensordata)

  def _resolve_slice(self, physics):
    adr = np.asarray(physics.bind(self._sensors).adr, dtype=int)
    if not np.array_equal(adr, adr[0] + np.arange(adr.size)):
      raise ValueError(f"IR sensors expected to be consecutive, got adr={adr}")
    return slice(int(adr[0]), int(adr[0]) + adr.size)

  def sensor_slice(self, physics):
    """Slice of `physics.data.sensordata` holding the 10 raw ranges."""
    if self._slice is None:   # `after_compile` sets it in an environment
      self._slice = self._resolve_slice(physics)
    return self._slice

  def beams(self, physics):
    """(origins (10, 3) m, unit directions (10, 3)) of the beams in the world frame."""
    sites = physics.bind(self._sites)
    return np.array(sites.xpos), np.array(sites.xmat)[:, [2, 5, 8]]

  def ranges(self, physics):
    """The 10 mapped readings, m (see `map_ranges`)."""
    seen, sensordata = self._sensordata
    if physics is not seen:
      sensordata = physics.data.sensordata
    # A miss (−1) reads max_range; a hit beyond it is clamped by `cutoff`.
    return _misses_at(sensordata[self._slice or self.sensor_slice(physics)],
                      self._max_range)


@numba.njit(cache=True)
def _misses_at(raw, max_range):
  """`np.where(raw < 0, max_range, raw)`, a new array, in one compiled call (the
  per-step path: a quarter of numpy's cost on 10 readings)."""
  out = np.empty(raw.shape[0])
  for i in range(raw.shape[0]):
    v = raw[i]
    out[i] = max_range if v < 0.0 else v
  return out


class IRArrayObservables(composer.Observables):

  @composer.observable
  def ir_ranges(self):
    return observables_lib.FreshGeneric(self._entity.ranges)
