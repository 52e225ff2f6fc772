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

The per-step work is the compiled `steer` on the keeper's state array (`Heading.array`),
which the four-leg controller composes with its other parts' kernels in one call.

State: ψ (`state_dict()` / `load_state_dict()`, saved by the controller as `.npz`).
"""

import math

import numba
import numpy as np

# `Heading`'s state array: ψ (rad), the c last given (NaN: none yet), the gain (per
# rad), the most |c| and the control step (s).
_PSI, _C, _GAIN, _MAX, _DT = range(5)


@numba.njit(cache=True)
def side_c(state, crossing):
  """The c of the hips' gains for the next step (0 while `crossing`, else
  clip(gain · ψ, ±max)); NaN if it is the c last given, else it becomes that."""
  if crossing:
    c = 0.0
  else:
    c = state[_GAIN] * state[_PSI]
    if c > state[_MAX]:
      c = state[_MAX]
    elif c < -state[_MAX]:
      c = -state[_MAX]
  if c == state[_C]:
    return math.nan
  state[_C] = c
  return c


@numba.njit(cache=True)
def sense_step(state, gyro):
  """ψ += the yaw rate `gyro[2]` (rad/s) × the control step."""
  state[_PSI] += gyro[2] * state[_DT]


@numba.njit(cache=True)
def psi_of(state):
  """ψ (rad) from the heading keeper's state array (`Heading.array`)."""
  return state[_PSI]


@numba.njit(cache=True)
def steer(state, gyro, crossing):
  """One control step: `sense_step(state, gyro)`; then, if steering (gain > 0),
  `side_c(state, crossing)`; NaN when there is nothing to write."""
  sense_step(state, gyro)
  if state[_GAIN] > 0.0:
    return side_c(state, crossing)
  return math.nan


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
    self._state = np.array([0.0, math.nan, gain, max_gain, control_timestep],
                           dtype=float)

  @property
  def array(self):
    """The state array `steer` works on (the part's own: for composed kernels)."""
    return self._state

  @property
  def psi(self):
    """ψ, rad."""
    return float(self._state[_PSI])

  @psi.setter
  def psi(self, value):
    self._state[_PSI] = value

  def begin_trial(self):
    """ψ = 0: the robot faces the corridor at every reset."""
    self._state[_PSI] = 0.0
    self._state[_C] = math.nan

  def sense(self, gyro):
    """Adds one control step of the gyro's yaw rate (`gyro`: the trunk-frame angular
    velocity, rad/s) to ψ."""
    sense_step(self._state, np.asarray(gyro, dtype=float))

  def side_gains(self, crossing):
    """The left and the right hips' gains for the next step, (1 + c, 1 − c)
    (`crossing`: a bar is being crossed, no steering: c = 0); None if they are the
    last call's."""
    c = side_c(self._state, crossing)
    return None if math.isnan(c) else (1.0 + c, 1.0 - c)

  def state_dict(self):
    return {"heading_psi": np.array(self.psi)}

  def load_state_dict(self, state):
    self._state[_PSI] = float(state.get("heading_psi", 0.0))
    self._state[_C] = math.nan
