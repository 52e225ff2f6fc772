"""The memory of a bar the fore legs stepped over, carried by the body's own movement.

The IR array cannot see under the trunk, so the trailing legs step over from a memory
(docs/model.md, "Four legs"; docs/decisions.md, "Memory of the bar"):

- `Odometry`: the trunk's travel, integrated from the stance paws' backward motion in
  the trunk frame, from the hip and knee angle readings (proprioception;
  `body_schema`), never from the simulator.
- `Sightings`: where the IR beams last saw a bar, and how high it was. A beam's
  reading jumps back up to the floor's once the bar's far top edge passes under the
  beam (the ray then misses the bar's back); the jump is the bar's height over the
  beam's sine, which gives the height and, with the beam's pitch, the edge's place
  ahead of the bracket; the odometry carries it. Sightings are dropped after
  `lifetime` s (a perception buffer, not the memory).
- `BarMemory`: each remembered bar's near face in that odometric frame, its height,
  and how it entered: *seen* (sightings agreeing on a bar; its strength decays with
  the time since it was last seen, `CrossingParams.seen_tau`) or *stepped* (RF's
  reflex swing began over it; decays with `stepped_tau`, none by default). A seen bar
  guides the trailing legs only once RF has passed it without a reflex (the bar was
  removed, McVea & Pearson's control), or at once the legs given as `early` (LF with
  `CrossingParams.fore_plans_seen`); a stepped one from its commit.
"""

import dataclasses
import math

import numba
import numpy as np

from stepover_suite.common import body_schema
from stepover_suite.common import constants
from stepover_suite.common import libm

NUM_LEGS = body_schema.NUM_LEGS
_RF = constants.RIGHT_FORE_INDEX
_paw_x_into = body_schema.paw_x_into


# Rows of `Odometry`'s state array (each NUM_LEGS wide).
_TOE, _SOLE_X, _NEW_SOLE, _STANCE, _SCALARS, _FRAME = range(6)
_X, _FRESH, _GAIN, _TH = range(4)   # in the row _SCALARS
_COS, _SIN, _HEADING = range(3)     # in the row _FRAME: the frame's cos ψ and sin ψ,
                                    # and whether it turns with ψ
_HIP_Y = body_schema.HIP_Y
_MOUNT_Y = body_schema.IR_MOUNT_Y


@numba.njit(cache=True)
def _odometry_step(hip, knee, sole, state, psi):
  """One control step of `Odometry` on its state array: each paw's place
  (`body_schema.paw_x_into`), and x̂ moved back by the stance paws' mean backward
  motion since the last step (none if no paw stood in both, or the first step), times
  cos ψ (ψ the heading, rad) in the heading's frame."""
  _paw_x_into(hip, knee, state[_TOE], state[_NEW_SOLE])
  scalars, frame = state[_SCALARS], state[_FRAME]
  if frame[_HEADING] != 0.0:
    frame[_COS], frame[_SIN] = math.cos(psi), math.sin(psi)
  fresh = scalars[_FRESH] != 0.0
  total, count = 0.0, 0
  for i in range(4):
    now = sole[i] > scalars[_TH]
    if not fresh and now and state[_STANCE, i] != 0.0:
      total += state[_NEW_SOLE, i] - state[_SOLE_X, i]
      count += 1
    state[_SOLE_X, i] = state[_NEW_SOLE, i]
    state[_STANCE, i] = 1.0 if now else 0.0
  moved = total / count if count else 0.0
  scalars[_X] -= scalars[_GAIN] * moved * frame[_COS]
  scalars[_FRESH] = 0.0


class Odometry:
  """Trunk travel x̂ (m) from the stance paws, and each toe's place in that frame.

  In the trunk's frame (the default) the travel and the toes' places are along the
  trunk's axis; with `heading_frame` along the trial's first heading: the trunk's
  travel times cos ψ, a toe's place relative to the trunk rotated by ψ (its hip's
  `body_schema.HIP_Y` across the trunk), ψ the heading passed to `update`.
  """

  def __init__(self, gain=body_schema.ODOMETRY_GAIN, touch_threshold=0.05,
               heading_frame=False):
    self.gain = float(gain)
    self._state = np.zeros((6, NUM_LEGS))
    self._state[_SCALARS, _GAIN] = self.gain
    self._state[_SCALARS, _TH] = float(touch_threshold)
    self._state[_FRAME, _HEADING] = float(bool(heading_frame))
    self.toe = self._state[_TOE]   # toe x in the trunk frame, m (a view)
    self._scalars = self._state[_SCALARS]
    self._frame = self._state[_FRAME]
    self.reset()

  @property
  def x(self):
    """x̂, m."""
    return float(self._scalars[_X])

  def reset(self):
    self._state[:_SCALARS] = 0.0
    self._state[_SCALARS, _X] = 0.0
    self._state[_SCALARS, _FRESH] = 1.0
    self._frame[_COS], self._frame[_SIN] = 1.0, 0.0

  def update(self, hip, knee, sole, psi=0.0):
    """One control step: hip and knee readings (rad), sole loads (N), heading ψ (rad;
    read only in the heading's frame)."""
    _odometry_step(np.asarray(hip, dtype=float), np.asarray(knee, dtype=float),
                   np.asarray(sole, dtype=float), self._state, float(psi))

  @property
  def array(self):
    """The state array `sense_step` works on (the part's own: for composed kernels)."""
    return self._state

  @property
  def frame(self):
    """(cos ψ, sin ψ) of the trunk's heading in the odometric frame at the last
    update ((1, 0) in the trunk's frame)."""
    return float(self._frame[_COS]), float(self._frame[_SIN])

  def toe_world(self, leg):
    """Toe `leg`'s x in the odometric frame, m."""
    frame = self._frame
    return float(self._scalars[_X] + self.toe[leg] * frame[_COS]
                 - _HIP_Y[leg] * frame[_SIN])

  def state_dict(self):
    st = self._state
    return {"odometry": np.concatenate([[st[_SCALARS, _X], st[_SCALARS, _FRESH]],
                                        st[_TOE], st[_SOLE_X], st[_STANCE]])}

  def load_state_dict(self, state):
    v = np.asarray(state["odometry"], dtype=float)
    n, st = NUM_LEGS, self._state
    st[_SCALARS, _X], st[_SCALARS, _FRESH] = v[0], float(bool(v[1]))
    st[_TOE], st[_SOLE_X] = v[2:2 + n], v[2 + n:2 + 2 * n]
    st[_STANCE] = v[2 + 2 * n:2 + 3 * n] > 0.5


@dataclasses.dataclass(frozen=True)
class SeenBar:
  """A bar the sightings agree on: near face (odometric frame) and height, m; the
  time it was last seen, s."""
  near_face: float
  height: float
  time: float


# `Sightings`' one flat array (few arguments on the per-step path): its meta fields,
# then its beam table (rows below, one column per beam), then its sightings (rows of
# time s, near face x m, beam, bar height m).
_JUMP, _MAX_JUMP, _DEPTH, _LIFETIME, _MOST, _COUNT, _HAS_LAST, _BEAMS = range(8)
_META = 8
_AHEAD, _SIN, _TAN, _LAST, _BEAM = range(5)
_COLUMNS = 4   # a sighting's: time, near face, beam, height


@numba.njit(cache=True)
def _sightings_step(ranges, buf, x, cos, time):
  """One control step of `Sightings` on its flat array: `x` the odometric x of the
  beams' bracket (m), `cos` the cosine of the beams' heading in that frame."""
  meta = buf[:_META]
  beams, most = int(meta[_BEAMS]), int(meta[_MOST])
  table = buf[_META:_META + 5 * beams].reshape((5, beams))
  seen = buf[_META + 5 * beams:].reshape((most + beams, _COLUMNS))
  n = int(meta[_COUNT])
  fresh = meta[_HAS_LAST] == 0.0
  for k in range(table.shape[1]):
    now = ranges[int(table[_BEAM, k])]
    if not fresh:
      rise = now - table[_LAST, k]
      if meta[_JUMP] <= rise <= meta[_MAX_JUMP]:
        far = table[_AHEAD, k] - rise * table[_SIN, k] / table[_TAN, k]
        seen[n, 0], seen[n, 2] = time, table[_BEAM, k]
        seen[n, 1] = x + far * cos - meta[_DEPTH]
        seen[n, 3] = rise * table[_SIN, k]
        n += 1
    table[_LAST, k] = now
  meta[_HAS_LAST] = 1.0
  lifetime = meta[_LIFETIME]
  if n and (time - seen[0, 0] > lifetime or n > most):
    kept = 0
    for i in range(max(0, n - most), n):   # the newest `most`, not older than lifetime
      if time - seen[i, 0] <= lifetime:
        for c in range(_COLUMNS):
          seen[kept, c] = seen[i, c]
        kept += 1
    n = kept
  meta[_COUNT] = n


class Sightings:
  """Bar edges seen by the IR beams, in the odometric frame (m), with their times (s).

  Args:
    beams: 0-based indices of the beams used (their rays pass well ahead of the
      swinging fore paws).
    jump: a reading rising by at least this much in one control step is a bar edge
      leaving the beam, m (at most `max_jump`: more is no bar of the suite's sizes).
    depth: the bar depth assumed from the far edge to the near face, m.
    lifetime: a sighting is forgotten after this long, s.
  """

  MAX = 64

  def __init__(self, beams=(3, 4, 5, 6, 7), jump=0.005, max_jump=0.03, depth=0.003,
               lifetime=3.0):
    self.beams = np.asarray(beams, dtype=int)
    self.jump, self.max_jump = float(jump), float(max_jump)
    self.depth, self.lifetime = float(depth), float(lifetime)
    pitch = body_schema.IR_PITCH[self.beams]
    ahead = body_schema.IR_MOUNT_X + body_schema.IR_HIT_DISTANCES[self.beams]
    k = self.beams.size
    # The sightings have room for one step's new ones past MAX.
    self._buf = np.zeros(_META + 5 * k + _COLUMNS * (self.MAX + k))
    self._meta = self._buf[:_META]
    self._meta[:] = (self.jump, self.max_jump, self.depth, self.lifetime, self.MAX,
                     0.0, 0.0, k)
    self._table = self._buf[_META:_META + 5 * k].reshape(5, k)
    self._table[:] = np.stack([ahead, np.sin(pitch), libm.tan(pitch), np.zeros(k),
                               self.beams.astype(float)])
    self._seen = self._buf[_META + 5 * k:].reshape(self.MAX + k, _COLUMNS)

  def reset(self):
    self._meta[_COUNT] = self._meta[_HAS_LAST] = 0.0

  @property
  def count(self):
    """Sightings kept."""
    return int(self._meta[_COUNT])

  @property
  def seen(self):
    """The sightings kept, oldest first: (time s, near face x m, beam, height m)."""
    n = int(self._meta[_COUNT])
    return [(float(t), float(x), int(b), float(h)) for t, x, b, h in self._seen[:n]]

  @property
  def array(self):
    """The flat array `sense_step` works on (the part's own: for composed kernels)."""
    return self._buf

  def update(self, ranges, x, time, cos=1.0):
    """One control step: the IR readings (m), the odometric x of the bracket's
    origin across the trunk (m; the trunk's in its own frame), time (s), and the
    cosine of the beams' heading in the odometric frame."""
    _sightings_step(ranges, self._buf, float(x), float(cos), float(time))

  def bar_between(self, low, high, min_beams=2, spread=0.015):
    """The near face (m) of a bar seen between `low` and `high` by at least
    `min_beams` beams agreeing within `spread`, the nearest such; else None."""
    bar = self.bar_seen(low, high, min_beams, spread)
    return None if bar is None else bar.near_face

  def bar_seen(self, low, high, min_beams=2, spread=0.015):
    """As `bar_between`, the whole `SeenBar` (near face, height, last seen), or
    None."""
    rows = sorted((v[1], v[2], v[3], v[0]) for v in self.seen if low <= v[1] <= high)
    for i, (x0, _, _, _) in enumerate(rows):
      group = [r for r in rows[i:] if r[0] - x0 <= spread]
      if len({r[1] for r in group}) >= min_beams:
        return SeenBar(near_face=float(np.median([r[0] for r in group])),
                       height=float(np.median([r[2] for r in group])),
                       time=max(r[3] for r in group))
    return None

  def state_dict(self):
    seen = np.full((self.MAX, _COLUMNS), np.nan)
    n = int(self._meta[_COUNT])
    seen[:n] = self._seen[:n]
    last = (self._table[_LAST].copy() if self._meta[_HAS_LAST]
            else np.full(self.beams.size, np.nan))
    return {"sightings": seen, "sightings_last": last}

  def load_state_dict(self, state):
    seen = np.asarray(state["sightings"], dtype=float)
    seen = seen[np.isfinite(seen[:, 0])][-self.MAX:]
    self._seen[:len(seen)] = seen
    last = np.asarray(state["sightings_last"], dtype=float)
    has_last = bool(np.all(np.isfinite(last)))
    if has_last:
      self._table[_LAST] = last
    self._meta[_COUNT], self._meta[_HAS_LAST] = len(seen), float(has_last)


@numba.njit(cache=True)
def sense_step(odometry, sightings, hip, knee, sole, ranges, time, see, psi):
  """The per-step sensing on `Odometry.array` and `Sightings.array`, one compiled
  call: `Odometry.update(hip, knee, sole, psi)`, then, if `see`,
  `Sightings.update(ranges, x, time, cos ψ)` with x the bracket's across the trunk
  in the odometric frame; returns x̂ (m). The readings are float arrays (rad, N, m);
  `time` s; `psi` the heading, rad."""
  _odometry_step(hip, knee, sole, odometry, psi)
  x = odometry[_SCALARS, _X]
  if see:
    frame = odometry[_FRAME]
    _sightings_step(ranges, sightings, x - _MOUNT_Y * frame[_SIN], frame[_COS], time)
  return x


class BarMemory:
  """Remembered bars (near face, odometric frame) and each leg's progress over them.

  A bar is *stepped* (RF's reflex began over it) or *seen* (only the sightings); a
  seen bar guides the trailing legs once RF has passed it (`pass_rf`), and the
  `early` legs from its sighting. Its strength is exp(−age / τ), age from the last
  sighting (seen) or the commit (stepped).

  Args:
    seen_tau, stepped_tau: the decay time constants, s (inf: no decay).
    early: legs (indices) that every remembered bar guides, seen ones too.

  Attributes:
    bars: remembered near faces, m, in the order met.
    heights: their heights, m.
    since: the times their strength decays from, s.
    stepped: whether RF stepped over each.
    next_bar: per leg, the index of the first bar it has not yet crossed.
    limit: per leg, the number of leading bars that guide it (`ready`, or every
      remembered bar for an `early` leg).
  """

  MAX_BARS = 32

  def __init__(self, seen_tau=math.inf, stepped_tau=math.inf, early=()):
    self.seen_tau, self.stepped_tau = float(seen_tau), float(stepped_tau)
    self.next_bar = np.zeros(NUM_LEGS, int)
    self.limit = np.zeros(NUM_LEGS, int)
    self._early = sorted(int(leg) for leg in early)
    self.forget()

  @property
  def ready(self):
    """The leading bars that guide the trailing legs (stepped, or passed by RF)."""
    return self._ready

  @ready.setter
  def ready(self, n):
    self._ready = int(n)
    self._set_limit()

  def _set_limit(self):
    self.limit[:] = self._ready
    self.limit[self._early] = len(self.bars)

  def forget(self):
    """A new trial: no bar remembered."""
    self.bars, self.heights, self.since, self.stepped = [], [], [], []
    self.ready = 0
    self.next_bar[:] = 0

  def remember(self, near_face, height=float("nan"), time=0.0, stepped=True):
    """A new bar (after those remembered); a stepped one is ready at once."""
    if len(self.bars) >= self.MAX_BARS:
      raise ValueError(f"BarMemory holds at most {self.MAX_BARS} bars per trial.")
    self.bars.append(float(near_face))
    self.heights.append(float(height))
    self.since.append(float(time))
    self.stepped.append(bool(stepped))
    if stepped:
      self.ready = len(self.bars)
    elif self._early:
      self._set_limit()

  def find(self, near_face, spread):
    """The index of the remembered bar within `spread` (m) of `near_face`, or None."""
    for k, x in enumerate(self.bars):
      if abs(x - near_face) <= spread:
        return k
    return None

  def step_over(self, k, near_face, height, time):
    """RF's reflex began over remembered bar `k`: it is stepped, at `near_face`."""
    self.bars[k], self.since[k], self.stepped[k] = float(near_face), float(time), True
    if math.isfinite(height):
      self.heights[k] = float(height)
    self.ready = max(self.ready, k + 1)

  def seen_again(self, k, near_face, height, time):
    """A seen bar `k` sighted again: its place, height and age are the new ones."""
    self.bars[k], self.heights[k], self.since[k] = (float(near_face), float(height),
                                                    float(time))

  def truncate(self, n):
    """Keeps the first `n` bars only (at least those that guide the legs)."""
    n = max(int(n), self.ready)
    del self.bars[n:], self.heights[n:], self.since[n:], self.stepped[n:]
    if self._early:   # an early leg may have crossed a seen bar now dropped
      np.minimum(self.next_bar, n, out=self.next_bar)
      self._set_limit()

  def pass_rf(self, toe):
    """RF's toe at `toe` (m): the seen bars behind it are ready (RF passed them
    without a reflex); returns whether any became so."""
    before = n = self._ready
    bars = self.bars
    while n < len(bars) and bars[n] <= toe:
      n += 1
    if n == before:   # the per-step case: nothing passed
      return False
    self.ready = n
    self.next_bar[_RF] = max(self.next_bar[_RF], n)
    return True

  def strength(self, k, time):
    """Bar `k`'s strength at `time` (s), in (0, 1]."""
    tau = self.stepped_tau if self.stepped[k] else self.seen_tau
    age = max(0.0, time - self.since[k])
    return 1.0 if math.isinf(tau) else math.exp(-age / tau)

  def gap(self, leg, toe):
    """Leg `leg`'s estimated gap to its next bar from toe x `toe` (m), or None."""
    k = self.next_bar[leg]
    if k >= self.limit[leg]:
      return None
    return self.bars[k] - toe

  @property
  def seen_ahead(self):
    """Whether a seen bar that RF has not yet passed is remembered."""
    return self._ready < len(self.bars)

  def pending(self, leg):
    """Whether a remembered bar that guides leg `leg` lies ahead of it."""
    return self.next_bar[leg] < self.limit[leg]

  def any_pending(self, legs, ready_only=False):
    """Whether such a bar lies ahead of any of `legs` (`ready_only`: a bar that
    guides every leg, stepped or passed by RF, not one that guides only the early
    legs)."""
    if self.bars:
      limit, next_bar, ready = self.limit, self.next_bar, self._ready
      for leg in legs:
        if next_bar[leg] < (ready if ready_only else limit[leg]):
          return True
    return False

  def crossed(self, leg):
    self.next_bar[leg] += 1

  def state_dict(self):
    table = np.full((self.MAX_BARS, 4), np.nan)
    n = len(self.bars)
    table[:n] = np.stack([self.bars, self.heights, self.since,
                          np.asarray(self.stepped, float)], axis=1) if n else table[:0]
    return {"memory_bars": table, "memory_next": self.next_bar.astype(float),
            "memory_ready": np.array(float(self.ready))}

  def load_state_dict(self, state):
    table = np.asarray(state["memory_bars"], dtype=float).reshape(-1, 4)
    table = table[np.isfinite(table[:, 0])]
    self.bars = [float(v) for v in table[:, 0]]
    self.heights = [float(v) for v in table[:, 1]]
    self.since = [float(v) for v in table[:, 2]]
    self.stepped = [bool(v > 0.5) for v in table[:, 3]]
    self.ready = int(state["memory_ready"])
    self.next_bar[:] = np.asarray(state["memory_next"]).astype(int)
