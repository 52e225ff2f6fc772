"""A paw's lift-offs and touchdowns, and where a contact lies on it: the rule every
task judges its paws by, one leg (`PawTracker`) or four (`legs.LegJudge`).

A standing paw lifts off when it leaves the floor (no sole load, its lowest corner
above `AIR_HEIGHT`) and then, before touching down again, rises above `LIFT_HEIGHT`
or travels `SWING_TRAVEL` forward: the rigid trunk rocks standing paws off the floor
by up to 2.4 mm and 0.7 cm, for up to 0.22 s (docs/decisions.md, "Strides and the
reflex swing"; benchmarks/paw_clearance.py). The lift-off's time and place are those
of the moment the paw left the floor. It touches down at its next sole load; leaving
the floor again within `MIN_STANCE` is a bounce, not a new lift-off.
"""

import enum

import numba
import numpy as np

from stepover_suite.common import records

# A paw is off the floor when its sole reads no load and its lowest corner is above
# this height, m (0: no contact with the floor).
AIR_HEIGHT = 0.0
# An airborne paw has lifted off (a swing, not the trunk rocking it off the floor for a
# moment) once it rises this high, m, or travels this far forward, m.
LIFT_HEIGHT = 0.003
SWING_TRAVEL = 0.01
# A paw that touched down less than this long before leaving again bounced, s: its
# swing goes on (the robot settling onto its paws at the start, a paw glancing off).
MIN_STANCE = 0.1
# A sole reading above this is a loaded (standing) paw, N.
TOUCH_THRESHOLD = 0.05
_SIDE_X = 0.0085    # m: |x| beyond this (paw frame) is a fore or back contact
_SOLE_Z = -0.0085   # m: z below this (paw frame) is a sole contact


class PawEvent(enum.IntEnum):
  """What a paw did in a control step, seen from its sole load and height."""
  NONE = 0
  LIFTOFF = 1     # it was standing; now its sole reads no load and it is up
  TOUCHDOWN = 2   # it was lifted; now its sole reads a load
  BOUNCE = 3      # it left the floor again less than `MIN_STANCE` after touching down


# A paw's state, one row: standing (1/0), has left the floor (1/0), the time (s) and
# toe x (m) when it left, its last touchdown's time (s).
STANDING, HAS_AIR, AIR_T, AIR_TOE, TOUCHDOWN = range(5)
STATE_SIZE = 5
_NONE, _LIFTOFF, _TOUCHDOWN, _BOUNCE = (int(PawEvent.NONE), int(PawEvent.LIFTOFF),
                                        int(PawEvent.TOUCHDOWN), int(PawEvent.BOUNCE))


@numba.njit(cache=True)
def paw_event(paw, loaded, height, toe, time):
  """The lift-off rule on one paw's state row `paw` (updated in place): the
  `PawEvent` (an int) of a step in which its sole is `loaded`, its lowest corner at
  `height` (m) and its toe at x = `toe` (m), at `time` (s). `height` and `toe` are
  read only while the paw stands unloaded."""
  if paw[STANDING] == 0.0:
    if loaded:
      paw[STANDING] = 1.0
      paw[TOUCHDOWN] = time
      return _TOUCHDOWN
    return _NONE
  if loaded or height <= AIR_HEIGHT:
    paw[HAS_AIR] = 0.0
    return _NONE
  if paw[HAS_AIR] == 0.0:
    paw[HAS_AIR] = 1.0
    paw[AIR_T], paw[AIR_TOE] = time, toe
  if height > LIFT_HEIGHT or toe - paw[AIR_TOE] >= SWING_TRAVEL:
    paw[STANDING] = 0.0
    if paw[AIR_T] - paw[TOUCHDOWN] < MIN_STANCE - 1e-9:
      return _BOUNCE
    return _LIFTOFF
  return _NONE


@numba.njit(cache=True)
def reset_state(paw, standing, time, toe):
  """Sets a state row: standing, or in the air since `time` (s) with its toe at `toe`
  (m); no touchdown yet."""
  paw[STANDING] = 1.0 if standing else 0.0
  paw[HAS_AIR] = 0.0 if standing else 1.0
  paw[AIR_T], paw[AIR_TOE] = time, toe
  paw[TOUCHDOWN] = -np.inf


class PawTracker:
  """Lift-offs and touchdowns of one paw (`paw_event`), from its sole touch and
  position only."""

  def __init__(self, walker, leg, arena=None):
    """A tracker of paw `leg` of `walker`; `arena`: the ground the paw's height is
    measured from (None: z = 0)."""
    self._walker, self._leg, self._arena = walker, int(leg), arena
    self._paw = np.zeros(STATE_SIZE)
    reset_state(self._paw, True, 0.0, 0.0)
    self._air_trunk = 0.0   # trunk x when the paw left the floor, m
    self._physics = self._sensordata = self._mjdata = self._xpos = None
    self._sole = self._trunk = None

  @property
  def leg(self):
    return self._leg

  @property
  def state(self):
    """The paw's state row (`paw_event`'s): a compiled judge that tracks the paw by
    the same rule updates it in place (`legs.LegJudge`), then calls `left_floor_at`."""
    return self._paw

  def left_floor_at(self, trunk_x):
    """The paw left the floor now, the trunk at x = `trunk_x` (m): `air_start`'s."""
    self._air_trunk = float(trunk_x)

  @property
  def standing(self):
    return bool(self._paw[STANDING])

  @property
  def air_start(self):
    """(time s, toe x m, trunk x m) when the paw left the floor; None while it stands
    on it."""
    paw = self._paw
    if not paw[HAS_AIR]:
      return None
    return (float(paw[AIR_T]), float(paw[AIR_TOE]), self._air_trunk)

  def reset(self, physics, standing=True):
    """Starts standing or not, on `physics`; None: from the paw's height there."""
    views = self._walker.indices(physics)
    self._physics, self._sensordata, self._xpos = physics, views.sensordata, views.xpos
    self._mjdata = physics.data.ptr
    self._sole, self._trunk = int(views.sole_adr[self._leg]), views.trunk_body
    if standing is None:
      standing = self._height() <= AIR_HEIGHT
    reset_state(self._paw, bool(standing), float(self._mjdata.time),
                self._walker.toe_x(physics, self._leg))
    self._air_trunk = float(self._xpos[self._trunk, 0])

  def _height(self):
    """The paw's lowest corner above the ground under the paw, m."""
    h = self._walker.paw_height(self._physics, self._leg)
    arena = self._arena
    if arena is not None and arena.ground is not None:
      x, y = self._walker.paw_xy(self._physics, self._leg)
      h -= arena.ground_height(x, y)
    return h

  def update(self):
    """The `PawEvent` of the physics state now (of the physics given to `reset`), as
    an int equal to it."""
    paw = self._paw
    loaded = self._sensordata[self._sole] > TOUCH_THRESHOLD
    height = toe = 0.0
    if paw[STANDING] and not loaded:   # the rule reads them only then
      height = self._height()
      toe = self._walker.toe_x(self._physics, self._leg)
    had_air = paw[HAS_AIR]
    event = paw_event(paw, loaded, height, toe, float(self._mjdata.time))
    if paw[HAS_AIR] and not had_air:
      self._air_trunk = float(self._xpos[self._trunk, 0])
    return event


def leg_outcome(touched, past):
  """A leg's outcome at a bar, a `records.Outcome`: a collision if it touched the bar,
  else clean if its paw stands past the bar's far face, else short."""
  if touched:
    return records.Outcome.COLLISION
  return records.Outcome.CLEAN if past else records.Outcome.SHORT


def contact_region(physics, paw_geom, pos):
  """Where a contact at world point `pos` lies on paw geom `paw_geom`, a
  `records.Contact`: from the point in the paw body's frame (the touch sites' frame)."""
  body = physics.model.geom_bodyid[paw_geom]
  local = physics.data.xmat[body].reshape(3, 3).T @ (pos - physics.data.xpos[body])
  if local[2] < _SOLE_Z:
    return records.Contact.SOLE
  if local[0] > _SIDE_X:
    return records.Contact.FORE
  if local[0] < -_SIDE_X:
    return records.Contact.BACK
  return records.Contact.SOLE
