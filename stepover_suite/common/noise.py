"""Sensor and actuator noise: levels (`Noise`) and seeded Gaussian streams.

Shared below tasks and entities: a task chooses the levels and installs them as
observable corruptors (`corruptor`) and as the walker's actuator noise; the draws come
from the environment's `random_state`, so a seed fixes them. The default levels and
why they are what they are: docs/decisions.md, "Noise".
"""

import dataclasses
import itertools
import math

import numpy as np

from stepover_suite.common import overrides


@dataclasses.dataclass(frozen=True)
class Noise:
  """Sensor and actuator noise (standard deviations of zero-mean Gaussians).

  Attributes:
    ir_m: on each IR reading, m.
    hip_rad: on each hip angle reading, rad.
    actuator_rad: on each joint position target, per control step, rad.
    gyro_rad_s: on each gyro reading (the four-leg tasks' `gyro`), rad/s.
  """
  ir_m: float = 0.001
  hip_rad: float = math.radians(0.1)
  actuator_rad: float = math.radians(0.1)
  gyro_rad_s: float = 0.01

  def __post_init__(self):
    for field in dataclasses.fields(self):
      value = getattr(self, field.name)
      if not (isinstance(value, (int, float)) and not isinstance(value, bool)
              and math.isfinite(value) and value >= 0):
        raise ValueError(f"Noise.{field.name} must be a finite number >= 0, got {value!r}.")


NO_NOISE = Noise(0.0, 0.0, 0.0, 0.0)


def make_noise(noise):
  """A `Noise` from `True` (default levels), `False`/`None` (none), a dict or a Noise."""
  if noise is True:
    return Noise()
  if noise is False or noise is None:
    return NO_NOISE
  if isinstance(noise, (Noise, dict)):
    return overrides.dataclass_from(Noise, noise, "noise")
  raise ValueError(f"noise must be True, False, a dict or a Noise, got {noise!r}.")


class GaussianStream:
  """Zero-mean Gaussian noise of one size, drawn from a random state in blocks.

  One `random_state.normal` call per `block` readings instead of one per reading (the
  per-step path runs millions of times per experiment). Deterministic: the same random
  state, called in the same order, gives the same noise.
  """

  def __init__(self, sd, size, block=256):
    self._sd, self._size, self._block = float(sd), int(size), int(block)
    self._random_state = None
    self._next_row = None   # the rows of this random state's blocks, in turn

  @property
  def sd(self):
    return self._sd

  def _blocks(self, random_state):
    while True:
      rows = random_state.normal(0.0, self._sd, (self._block, self._size))
      rows.flags.writeable = False
      yield rows

  def draw(self, random_state):
    """The next `size` draws (a read-only row of the current block)."""
    if random_state is not self._random_state:
      self._random_state = random_state
      self._next_row = itertools.chain.from_iterable(
          self._blocks(random_state)).__next__
    return self._next_row()

  def corruptor(self):
    """An observable corruptor adding this stream's noise (composer's signature)."""
    return AddNoise(self)

  def noisy(self, view, random_state):
    """A zero-argument callable returning `view` (an array the reading is a copy of)
    plus the next draws from `random_state`, a new array: the corruptor applied to
    `view.copy()` in one call (the per-step path)."""
    add = np.add

    def read():
      if self._random_state is not random_state:
        return add(view, self.draw(random_state))
      return add(view, self._next_row())
    return read


class AddNoise:
  """`GaussianStream.corruptor()`: `corrupt(value, random_state)` adds the stream's
  next draws to `value`."""

  def __init__(self, stream):
    self.stream = stream
    self._draw = stream.draw

  def __call__(self, value, random_state):
    return value + self._draw(random_state)


class FaultyGauge:
  """A miscalibrated IR array (`terrain.SensorFaults`): per-beam gains, offsets and
  drift, drawn from the environment's random state at the run's first episode.

  `next_episode()` (the task calls it at each reset) advances the drift; `corrupt`
  maps true readings to faulty ones, and stays at or under the array's `max_range`
  (a reading past it is the sensor's no-hit value).
  """

  def __init__(self, faults, size, max_range):
    self._faults, self._size, self._max = faults, int(size), float(max_range)
    self._gain = self._offset = self._rate = None
    self._episodes = -1

  @property
  def faults(self):
    return self._faults

  def next_episode(self, random_state):
    """Draws the faults on the first call; then advances the drift one episode."""
    if self._gain is None:
      f, n = self._faults, self._size
      self._gain = 1.0 + random_state.normal(0.0, 1.0, n) * f.gain_sd
      self._offset = random_state.normal(0.0, 1.0, n) * f.offset_m
      self._rate = random_state.normal(0.0, 1.0, n) * (f.drift_m / 100.0)
    self._episodes += 1

  def offsets(self):
    """The per-beam offsets now (the drawn offset plus the drift so far), m."""
    return self._offset + self._rate * max(self._episodes, 0)

  @property
  def gains(self):
    return self._gain

  def state(self):
    """The gauge's state as arrays (gains, offsets, drift rates, episodes)."""
    return {"gain": self._gain, "offset": self._offset, "rate": self._rate,
            "episodes": np.array(self._episodes)}

  def corruptor(self, noise=None):
    """An observable corruptor: the faults, then `noise` (a `GaussianStream`) if
    given."""
    draw = noise.draw if noise is not None else None
    top = self._max

    def faulty(value, random_state):
      if self._gain is None:   # a reading before the first episode (the spec's)
        out = value
      else:
        out = self._gain * value + (self._offset + self._rate * self._episodes)
      if draw is not None:
        out = out + draw(random_state)
      return np.minimum(out, top)
    return faulty
