"""Ground and sensor conditions off the flat lab floor: their levels, as dataclasses.

Shared below tasks and entities, as `noise.Noise` is: the suite's options carry a
`Terrain` and a `SensorFaults`, the arena builds and draws the ground from the first,
and the task installs the second as the IR readings' corruptor (`noise.FaultyGauge`).
Every draw comes from the environment's `random_state`, so a seed fixes the ground of
every episode and the faults of a run. Why the ground and the faults are modelled as
they are: docs/decisions.md, "Off flat ground".
"""

import dataclasses
import enum
import math

from stepover_suite.common import overrides

MAX_ROUGHNESS = 0.02      # m RMS: beyond it the 15.5 cm-tall robot cannot stand
MAX_SLOPE_DEG = 20.0
DEFAULT_CORRELATION = 0.04   # m: about half a stride, so each step lands elsewhere


class GroundContact(str, enum.Enum):
  """How the paws meet a rough floor."""
  PADS = "pads"                # each paw on the floor's tangent plane under it (fast)
  HEIGHTFIELD = "heightfield"  # MuJoCo's own heightfield contacts, every geom (3-4×
                               # the step's cost: the check of the pads)


class BarShape(str, enum.Enum):
  """The bar's cross-section across the walking direction."""
  BOX = "box"     # the paper's: `depth` along x, `height` up
  POLE = "pole"   # a round pole lying across the track: diameter = height


def _number(name, value, lo, hi, lo_open=False):
  if isinstance(value, bool) or not (isinstance(value, (int, float))
                                     and math.isfinite(value)):
    raise ValueError(f"{name} must be a finite number, got {value!r}.")
  if value < lo or value > hi or (lo_open and value == lo):
    bound = "(" if lo_open else "["
    raise ValueError(f"{name} must be in {bound}{lo:g}, {hi:g}], got {value!r}.")
  return float(value)


@dataclasses.dataclass(frozen=True)
class Terrain:
  """The ground an episode is walked on.

  Attributes:
    roughness_m: RMS height of a smooth random heightfield, m (0: the flat plane).
    correlation_m: its correlation length (the Gaussian kernel's e-folding distance),
      m.
    slope_deg: the ground's incline along the walking direction, degrees; > 0 uphill.
      The whole floor is inclined (the world is the slope's frame, gravity tilted).
    contact: a `GroundContact`: how the paws meet a rough floor.
  """
  roughness_m: float = 0.0
  correlation_m: float = DEFAULT_CORRELATION
  slope_deg: float = 0.0
  contact: GroundContact = GroundContact.PADS

  def __post_init__(self):
    _number("Terrain.roughness_m", self.roughness_m, 0.0, MAX_ROUGHNESS)
    _number("Terrain.correlation_m", self.correlation_m, 0.0, 0.5, lo_open=True)
    _number("Terrain.slope_deg", self.slope_deg, -MAX_SLOPE_DEG, MAX_SLOPE_DEG)
    try:
      object.__setattr__(self, "contact", GroundContact(self.contact))
    except ValueError:
      raise ValueError(f"Terrain.contact must be one of "
                       f"{[c.value for c in GroundContact]}, got {self.contact!r}."
                       ) from None

  @property
  def rough(self):
    """Whether the floor is a heightfield."""
    return self.roughness_m > 0

  @property
  def flat(self):
    return not self.rough and self.slope_deg == 0


FLAT = Terrain()


@dataclasses.dataclass(frozen=True)
class SensorFaults:
  """Miscalibration of the IR array, fixed per run and per beam (drawn once).

  A beam's reading r becomes g·r + o + k·d, where g ~ N(1, gain_sd), o ~ N(0,
  offset_m) and d ~ N(0, drift_m / 100) are drawn per beam at the run's first
  episode and k counts the episodes since (the drift over a run).

  Attributes:
    gain_sd: SD of the per-beam gain about 1.
    offset_m: SD of the per-beam offset, m.
    drift_m: SD of the per-beam offset accumulated over 100 episodes, m.
  """
  gain_sd: float = 0.0
  offset_m: float = 0.0
  drift_m: float = 0.0

  def __post_init__(self):
    _number("SensorFaults.gain_sd", self.gain_sd, 0.0, 0.5)
    _number("SensorFaults.offset_m", self.offset_m, 0.0, 0.1)
    _number("SensorFaults.drift_m", self.drift_m, 0.0, 0.1)

  @property
  def any(self):
    return self.gain_sd > 0 or self.offset_m > 0 or self.drift_m > 0


NO_FAULTS = SensorFaults()


def make_terrain(terrain):
  """A `Terrain` from None (flat), a dict of its fields or a `Terrain`."""
  return FLAT if terrain is None else overrides.dataclass_from(Terrain, terrain,
                                                                "terrain")


def make_faults(faults):
  """A `SensorFaults` from None (none), a dict of its fields or a `SensorFaults`."""
  return NO_FAULTS if faults is None else overrides.dataclass_from(
      SensorFaults, faults, "sensor_faults")


def check_shape(shape):
  """`shape` as a `BarShape`; ValueError naming the shapes otherwise."""
  try:
    return BarShape(shape)
  except ValueError:
    raise ValueError(f"bar shape must be one of {[s.value for s in BarShape]}, got "
                     f"{shape!r}.") from None
