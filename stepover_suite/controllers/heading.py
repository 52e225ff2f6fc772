"""The four-leg controller's heading keeper: the trunk's yaw from the gyro, and the
hips' swing gains that turn it back (docs/decisions.md, "The course: keeping the
heading").

Each control step `sense` adds the gyro's yaw rate (the trunk-frame z rate, rad/s;
the trunk stays within a degree or two of level) times the control step to the
heading ψ, 0 at the trial's start: the corridor's direction, which the robot faces
at every reset. `side_gains` then gives the gains that scale the commanded swing of
each hip about its offset (`CPG.set_side_gains`): the left legs' 1 + c and the right
legs' 1 − c, c = clip(`steer_gain` · ψ, ±`steer_max`). Turned left (ψ > 0), the left
legs stride longer and the robot turns right. It steers only between bars: while
RF's reflex is armed or under way, or a trailing leg is still to cross a bar, every
gain is 1 (those legs' steps are planned from their measured travels).

State: ψ (`state_dict()` / `load_state_dict()`, saved by the controller as `.npz`).
"""

import math

import numpy as np


class Heading:
  """ψ from the yaw rate, and the hips' gains that steer it to 0."""

  def __init__(self, gain, max_gain, control_timestep):
    """Args:
      gain: c per radian of heading (0: no steering).
      max_gain: the most |c|, a fraction of the swing.
      control_timestep: s between `sense` calls.
    """
    if not (math.isfinite(gain) and gain >= 0):
      raise ValueError(f"steer_gain must be a number >= 0 (per rad), got {gain!r}.")
    if not (math.isfinite(max_gain) and 0 <= max_gain < 1):
      raise ValueError(f"steer_max must be a fraction in [0, 1), got {max_gain!r}.")
    self._gain, self._max = float(gain), float(max_gain)
    self._dt = float(control_timestep)
    self.psi = 0.0
    self._c = None   # the c last given (None: to be written)

  @property
  def steering(self):
    return self._gain > 0.0

  def begin_trial(self):
    """ψ = 0: the robot faces the corridor at every reset."""
    self.psi = 0.0
    self._c = None

  def sense(self, gyro):
    """Adds one control step of the gyro's yaw rate (`gyro`: the trunk-frame angular
    velocity, rad/s) to ψ."""
    self.psi += float(gyro[2]) * self._dt

  def side_gains(self, crossing):
    """The left and the right hips' gains for the next step, (1 + c, 1 − c)
    (`crossing`: a bar is being crossed, no steering: c = 0); None if they are the
    last call's."""
    if crossing:
      c = 0.0
    else:
      c = self._gain * self.psi
      if c > self._max:
        c = self._max
      elif c < -self._max:
        c = -self._max
    if c == self._c:
      return None
    self._c = c
    return 1.0 + c, 1.0 - c

  def state_dict(self):
    return {"heading_psi": np.array(self.psi)}

  def load_state_dict(self, state):
    self.psi = float(state.get("heading_psi", 0.0))
    self._c = None
